"""Faults a hostile but realistic user meets: bad output paths, read-only and full disks,
edited cache files, numpy values in configs, settings that pass validation and then crash,
huge counts, signals, interrupted publication, wrong actions, a corrupted numba cache.

Read-only directories and full disks are real: a read-only (or tiny) tmpfs mounted for the
test when running as root (root ignores file permissions), a mode-0555 directory otherwise;
a test that needs root to mount skips cleanly without it. Signals are real signals sent to
subprocesses (or to this process where the test checks an in-process critical section).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from skillpaper import PaperConfig, Results, cached_protocol, cli, prepare_trial, run_protocol
from skillpaper.cache import cache_key
from skillpaper.scale import Scale
from skillpaper.sweep import sweep

ROOT = Path(__file__).resolve().parent.parent
TINY = ["--trials", "1", "--experiments", "1", "--episodes", "4", "--quiet"]
TINY_SCALE = Scale("custom", 2, 1, 6)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path / "cache"))


def one_line(err: str) -> str:
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def _mount_tmpfs(where: Path, options: str) -> bool:
    if os.geteuid() != 0:
        return False
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)], capture_output=True
    )
    return done.returncode == 0


@pytest.fixture
def readonly_dir(tmp_path):
    """A real read-only directory (a read-only tmpfs as root, mode 0555 otherwise)."""
    d = tmp_path / "readonly"
    d.mkdir()
    if os.geteuid() == 0:
        if not _mount_tmpfs(d, "ro,size=64k"):
            pytest.skip("running as root (which ignores permissions) without mount(8)")
        yield d
        subprocess.run(["umount", "-l", str(d)], check=False)
    else:
        d.chmod(0o555)
        yield d
        d.chmod(0o755)


@pytest.fixture
def full_dir(tmp_path):
    """A real full file system: a 256 KiB tmpfs filled up (needs root to mount)."""
    d = tmp_path / "full"
    d.mkdir()
    if not _mount_tmpfs(d, "size=256k"):
        pytest.skip("a full file system needs root to mount a tiny tmpfs")
    try:
        with open(d / "filler", "wb") as fh:
            while True:
                fh.write(b"\0" * 4096)
                fh.flush()
    except OSError:
        pass
    yield d
    subprocess.run(["umount", "-l", str(d)], check=False)


def _no_compute(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the command computed before checking its output path")

    monkeypatch.setattr(cli, "_protocol", refuse)


# --- 1. filesystem errors: checked before computing, one line, exit 2 or 1 -----------------
@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--out", "{f}/r.npz"],
        ["reproduce", "--out", "{f}"],
        ["reproduce", "--out", "{f}/sub"],
        ["figure", "9", "--out", "{f}/fig.png"],
    ],
    ids=["run", "reproduce-file", "reproduce-under-file", "figure"],
)
def test_output_under_a_file_fails_before_computing(argv, tmp_path, monkeypatch, capsys):
    f = tmp_path / "f"
    f.write_text("x")
    _no_compute(monkeypatch)
    assert cli.main([a.format(f=f) for a in argv] + ["--quiet"]) == 2
    err = one_line(capsys.readouterr().err)
    assert str(f) in err and "directory" in err
    assert f.read_text() == "x"


def test_readonly_output_dir_fails_before_computing(readonly_dir, monkeypatch, capsys):
    _no_compute(monkeypatch)
    assert cli.main(["run", "--out", str(readonly_dir / "sub" / "r.npz"), "--quiet"]) == 2
    err = one_line(capsys.readouterr().err)
    assert str(readonly_dir) in err
    assert "Read-only" in err or "Permission denied" in err
    assert cli.main(["reproduce", "--out", str(readonly_dir / "out"), "--quiet"]) == 2
    one_line(capsys.readouterr().err)


def test_full_disk_is_one_line_with_exit_1(full_dir, capsys):
    out = full_dir / "r.npz"
    assert cli.main(["run", *TINY, "--out", str(out)]) == 1
    err = one_line(capsys.readouterr().err)
    assert "No space left" in err and str(out) in err
    assert sorted(p.name for p in full_dir.iterdir()) == ["filler"]  # no partial file


# --- 2. a cache that cannot be written never loses the run -----------------------------------
@pytest.mark.parametrize("kind", ["under-a-file", "readonly"])
def test_unwritable_cache_warns_once_and_returns_the_run(kind, tmp_path, request):
    if kind == "under-a-file":
        (tmp_path / "f").write_text("x")
        directory = tmp_path / "f" / "cache"
    else:
        directory = request.getfixturevalue("readonly_dir") / "cache"
    cfg = PaperConfig()
    with pytest.warns(UserWarning, match="cannot be written") as record:
        res = cached_protocol(cfg, ("q_learning",), scale=TINY_SCALE, directory=directory)
    assert len([w for w in record if "cannot be written" in str(w.message)]) == 1
    assert res.steps.shape == (1, 2, 1, 6) and not res.meta["from_cache"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once: the second failure is silent
        again = cached_protocol(cfg, ("q_learning",), scale=TINY_SCALE, directory=directory)
    assert again.equals(res)


def test_unwritable_cache_on_the_command_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "f").write_text("x")
    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path / "f" / "c"))
    assert cli.main(["run", *TINY, "--method", "q_learning"]) == 0
    captured = capsys.readouterr()
    assert "q_learning" in captured.out
    assert one_line(captured.err).startswith("skillpaper: warning: the cache")


def test_full_cache_warns_and_returns_the_run(full_dir):
    with pytest.warns(UserWarning, match="No space left"):
        res = cached_protocol(None, ("q_learning",), scale=TINY_SCALE, directory=full_dir)
    assert res.steps.shape == (1, 2, 1, 6)
    assert sorted(p.name for p in full_dir.iterdir()) == ["filler"]


# --- 3. the cache and Results.load check the structure -------------------------------------
METHODS2 = ("q_learning", "proposed")


@pytest.fixture
def stored(tmp_path):
    """A cached tiny run and its file."""
    directory = tmp_path / "store"
    res = cached_protocol(None, METHODS2, scale=TINY_SCALE, directory=directory)
    (path,) = directory.glob("run-*.npz")
    return res, path, directory


def _rewrite(path: Path, header=None, arrays=None) -> None:
    """Edit a results file in place: ``header(dict) -> dict|object``, ``arrays(dict)``."""
    with np.load(path) as data:
        content = {k: data[k] for k in data.files}
    h = json.loads(str(content.pop("header")))
    if header is not None:
        h = header(h)
    if arrays is not None:
        arrays(content)
    with open(path, "wb") as fh:
        np.savez_compressed(fh, header=np.array(json.dumps(h)), **content)


def _cut_steps(a):
    a["steps"] = a["steps"][..., :5]


def _cut_all(a):
    for k in ("steps", "returns", "collisions", "intrinsic", "executions"):
        a[k] = a[k][..., :5]


EDITS = {
    "steps-cut-to-5-episodes": (None, _cut_steps),
    "every-metric-cut-to-5-episodes": (None, _cut_all),
    "meta-a-list": (lambda h: {**h, "meta": [1]}, None),
    "meta-trials-a-string": (lambda h: {**h, "meta": {**h["meta"], "trials": "2"}}, None),
    "meta-code-a-number": (lambda h: {**h, "meta": {**h["meta"], "code": 1}}, None),
    "header-a-list": (lambda h: [h], None),
    "header-without-config": (lambda h: {k: v for k, v in h.items() if k != "config"}, None),
    "config-a-list": (lambda h: {**h, "config": [1]}, None),
    "methods-a-string": (lambda h: {**h, "methods": "q_learning"}, None),
    "methods-unknown": (lambda h: {**h, "methods": ["q_learning", "sarsa"]}, None),
    "seed-a-string": (lambda h: {**h, "seed": "0"}, None),
    "missing-array": (None, lambda a: a.pop("returns")),
    "extra-array": (None, lambda a: a.update(extra=np.zeros(3))),
    "steps-float32": (None, lambda a: a.update(steps=a["steps"].astype(np.float32))),
    "steps-3d": (None, lambda a: a.update(steps=a["steps"][0])),
    "one-method-dropped": (None, lambda a: a.update(steps=a["steps"][:1])),
    "shortest-path-wrong-length": (None, lambda a: a.update(shortest_path=np.zeros(5, "i4"))),
    "skill-lengths-wrong-shape": (None, lambda a: a.update(skill_lengths=np.zeros((2, 1), "i4"))),
}


@pytest.mark.parametrize("edit", sorted(EDITS))
def test_an_edited_file_is_refused_and_recomputed(edit, stored):
    res, path, directory = stored
    _rewrite(path, *EDITS[edit])
    with pytest.raises(ValueError):
        Results.load(path)
    with pytest.warns(UserWarning, match="recomputing"):
        again = cached_protocol(None, METHODS2, scale=TINY_SCALE, directory=directory)
    assert not again.meta["from_cache"] and again.equals(res)
    assert Results.load(path).equals(res)  # the bad entry was overwritten


def test_a_header_that_is_not_json_is_a_value_error(stored):
    _, path, _ = stored
    with np.load(path) as data:
        content = {k: data[k] for k in data.files}
    content["header"] = np.array("{not json")
    np.savez_compressed(path, **content)
    with pytest.raises(ValueError, match="JSON"):
        Results.load(path)


def test_a_truncated_member_is_a_value_error(stored):
    _, path, _ = stored
    blob = path.read_bytes()
    path.write_bytes(blob[: len(blob) * 2 // 3])
    with pytest.raises(ValueError):
        Results.load(path)


def test_extra_meta_keys_are_kept(stored):
    """Provenance and other extra meta keys are allowed; the entry is still used."""
    res, path, directory = stored
    _rewrite(path, lambda h: {**h, "meta": {**h["meta"], "provenance": {"python": "3.x"}}})
    again = cached_protocol(None, METHODS2, scale=TINY_SCALE, directory=directory)
    assert again.meta["from_cache"] and again.meta["provenance"] == {"python": "3.x"}


# --- 4. PaperConfig normalises numpy values; beta=1 and beta=1.0 are one config ----------------
def test_numpy_values_become_python_values():
    c = PaperConfig(n_obstacles=np.int64(10), beta=np.float32(0.25), rho=np.int32(3))
    assert type(c.n_obstacles) is int and type(c.beta) is float and type(c.rho) is float
    assert c == PaperConfig(n_obstacles=10, beta=0.25, rho=3.0)
    json.dumps(c.to_dict())  # serialisable
    assert type(PaperConfig(options_share_rooms=np.bool_(False)).options_share_rooms) is bool


def test_an_int_in_a_real_field_is_one_config_and_one_cache_key():
    one, one_f = PaperConfig(beta=1), PaperConfig(beta=1.0)
    assert type(one.beta) is float and one == one_f
    assert cache_key(one, ("proposed",), 1, 1, 0) == cache_key(one_f, ("proposed",), 1, 1, 0)


@pytest.mark.parametrize("name", ["beta", "episodes", "alpha"])
def test_bool_is_refused_where_a_number_is_meant(name):
    for value in (True, np.bool_(False)):
        with pytest.raises(ValueError, match=f"{name}=.* must be of type"):
            PaperConfig(**{name: value})


def test_sweep_over_a_numpy_grid(tmp_path):
    res = sweep(
        grid={"n_obstacles": np.arange(10, 31, 20)},
        methods=("q_learning",),
        scale=TINY_SCALE,
        directory=tmp_path / "sweep",
        progress=False,
    )
    assert len(res) == 2
    assert [r.config.n_obstacles for r in res.results] == [10, 30]


# --- 5. settings that passed validation and then crashed ---------------------------------------
@pytest.mark.parametrize(
    "changes, field",
    [
        ({"max_steps": 10**20}, "max_steps"),
        ({"sensor_range": 2**63}, "sensor_range"),
        ({"episodes": 2**40}, "episodes"),
        ({"room_size": 10**6, "n_skills": 0}, "room_size"),
        ({"beta": 10**400}, "beta"),
        ({"tau_decay": 1.0, "episodes": 800}, "tau_decay"),
        ({"tau_decay": 1.0, "skill_episodes": 800}, "skill_episodes"),
        ({"max_steps": 7}, "max_steps"),  # an acquisition room needs 8 moves
    ],
    ids=lambda v: str(v) if isinstance(v, str) else None,
)
def test_bounds_the_engine_needs_are_checked(changes, field):
    with pytest.raises(ValueError, match=field):
        PaperConfig(**changes)


def test_huge_real_values_run_as_floats(paper_trial):
    cfg = PaperConfig(beta=2**63, rho=2**64, episodes=2)
    assert type(cfg.beta) is float and type(cfg.rho) is float
    from skillpaper import run_experiment

    out = run_experiment("proposed", cfg, paper_trial, seed=0, experiment=0)
    assert out["steps"].shape == (2,)


def test_an_acquisition_that_fails_is_a_value_error_naming_the_setting():
    with pytest.raises(ValueError, match="skill_episodes=1"):
        prepare_trial(PaperConfig(skill_episodes=1), seed=0, trial=0)


# --- 6. huge counts are refused before allocating ----------------------------------------------
def test_a_run_that_cannot_fit_is_refused_with_the_estimate():
    with pytest.raises(ValueError, match=r"needs about [\d.]+ GiB of memory"):
        run_protocol(PaperConfig(episodes=5), ("q_learning",), trials=10**9, experiments=1)
    with pytest.raises(ValueError, match="GiB"):
        run_protocol(PaperConfig(episodes=10**8, tau_decay=math.inf), trials=30, experiments=10)


def test_huge_trials_on_the_command_line(capsys):
    assert cli.main(["run", "--scale", "smoke", "--trials", "1000000000", "--quiet"]) == 2
    assert "GiB" in one_line(capsys.readouterr().err)


# --- 9. the Gymnasium env ----------------------------------------------------------------------
@pytest.mark.parametrize("action", [2.7, 1.0, "1", np.float64(2.0), None, 4, -1])
def test_env_refuses_actions_outside_its_action_space(action):
    from skillpaper.gym_env import SelectiveExplorationGridEnv

    env = SelectiveExplorationGridEnv(layout_seed=0)
    env.reset(seed=0)
    with pytest.raises(AssertionError, match="invalid"):
        env.step(action)
    with pytest.raises(ValueError):  # also a ValueError
        env.step(action)
    env.step(np.int64(1))  # numpy integers are in Discrete(4)


@pytest.mark.parametrize("size", [10**30, 10**6, 40_000])
def test_env_refuses_rooms_that_cannot_be_built(size):
    from skillpaper.gym_env import SelectiveExplorationGridEnv

    with pytest.raises(ValueError, match="room_size"):
        SelectiveExplorationGridEnv(room_size=size, n_obstacles=0)


# --- 11. a corrupted numba cache ----------------------------------------------------------------
def test_a_corrupted_numba_cache_is_recompiled(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    code = (
        "import numpy as np, skillpaper\n"
        "r = skillpaper.Room(size=5, obstacles=np.zeros((0, 2)))\n"
        "print(r.step(r.start_state, 1))\n"
    )
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    files = [p for p in (tmp_path / "numba").rglob("*") if p.suffix in (".nbi", ".nbc")]
    assert files
    for p in files:
        p.write_bytes(p.read_bytes()[:10])  # truncated
    again = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert again.returncode == 0 and again.stdout == first.stdout, again.stderr
    assert "numba cache file" in again.stderr and "Traceback" not in again.stderr
    third = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert third.returncode == 0 and "numba cache" not in third.stderr  # rewritten


# --- 7. SIGTERM is Ctrl-C; temporary files of dead processes are removed -------------------------
def _popen(args, env_extra, cwd):
    env = {**os.environ, **env_extra}
    return subprocess.Popen(
        [sys.executable, "-m", "skillpaper", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_sigterm_is_handled_like_ctrl_c(tmp_path):
    out = tmp_path / "out"
    cache = tmp_path / "cache"
    proc = _popen(
        ["run", "--scale", "paper", "--fresh", "--out", str(out / "r.npz")],
        {"SKILLPAPER_CACHE": str(cache)},
        tmp_path,
    )
    first = proc.stdout.readline()  # the status line: computing has started
    assert first.startswith("skillpaper run:"), first + proc.stderr.read()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("skillpaper: interrupted;") and "was not written" in last
    assert "Traceback" not in err
    assert not out.exists() or list(out.iterdir()) == []
    assert not cache.exists() or list(cache.iterdir()) == []


def _dead_pid() -> int:
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    return int(done.stdout)


def test_temporary_files_of_a_killed_process_are_removed(tmp_path):
    """A real SIGKILL in the middle of a write leaves a temporary file named by its pid; the
    next write into that directory removes it (and leaves a live process's files alone)."""
    code = (
        "import os, signal, sys\n"
        "from pathlib import Path\n"
        "from skillpaper.results import atomic_write\n"
        "with atomic_write(Path(sys.argv[1]) / 'r.npz') as tmp:\n"
        "    tmp.write_bytes(b'half written')\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    killed = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True)
    assert killed.returncode == -signal.SIGKILL
    (left,) = tmp_path.iterdir()
    assert left.name.startswith(".r.npz.tmp-")
    from skillpaper.files import temp_prefix

    mine = tmp_path / (temp_prefix("x.npz") + "busy")  # this process: still running
    mine.write_bytes(b"")
    legacy = tmp_path / "run-old.npz.a1b2c3d4.tmp"  # an older version's name, a day old
    legacy.write_bytes(b"")
    os.utime(legacy, (0, 0))
    res = cached_protocol(None, ("q_learning",), scale=TINY_SCALE, directory=tmp_path)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert left.name not in names and legacy.name not in names and mine.name in names
    assert any(n.startswith("run-") for n in names) and res.steps.shape == (1, 2, 1, 6)


def test_a_publication_killed_between_its_renames_is_restored(tmp_path):
    from skillpaper.files import remove_stale, temp_prefix

    pid = _dead_pid()
    backup = tmp_path / temp_prefix("out", "old").replace(f"-{os.getpid()}-", f"-{pid}-")
    (backup / "content").mkdir(parents=True)
    (backup / "content" / "results.npz").write_bytes(b"old")
    staging = tmp_path / temp_prefix("out").replace(f"-{os.getpid()}-", f"-{pid}-")
    staging.mkdir()
    (staging / "fig9.png").write_bytes(b"half")
    remove_stale(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert (tmp_path / "out" / "results.npz").read_bytes() == b"old"


# --- 8. an interrupted publication leaves the old output or the new, and says which -------------
def _snapshot(directory: Path) -> dict[str, bytes]:
    """Every file's bytes (for results.npz, its seed and steps: its meta records whether
    the run came from the cache)."""
    snap = {}
    for p in sorted(directory.iterdir()):
        if p.name == "results.npz":
            res = Results.load(p)
            snap[p.name] = bytes([res.seed]) + res.steps.tobytes()
        else:
            snap[p.name] = p.read_bytes()
    return snap


class _FileOperations:
    """Counts os.replace / os.rename calls; sends this process a real SIGINT right after
    call number ``at`` (delivered at once, or when a critical section unblocks it)."""

    def __init__(self, monkeypatch, at: int | None = None):
        self.n, self.at = 0, at
        for name in ("replace", "rename"):
            monkeypatch.setattr(os, name, self._wrap(getattr(os, name)))

    def _wrap(self, real):
        def counting(*args, **kwargs):
            result = real(*args, **kwargs)
            self.n += 1
            if self.n == self.at:
                os.kill(os.getpid(), signal.SIGINT)
            return result

        return counting


def _reproduce(out: Path, seed: int) -> int:
    return cli.main(
        ["reproduce", "--scale", "smoke", "--seed", str(seed), "--quiet", "--out", str(out)]
    )


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """Complete outputs of ``reproduce --scale smoke`` for seeds 1 (old) and 0 (new), and
    the number of file operations of a cached ``reproduce``."""
    base = tmp_path_factory.mktemp("reproduced")
    mp = pytest.MonkeyPatch()
    mp.setenv("SKILLPAPER_CACHE", str(base / "cache"))
    try:
        for seed in (1, 0):
            assert _reproduce(base / f"seed{seed}", seed) == 0
        ops = _FileOperations(mp)
        assert _reproduce(base / "counted", 0) == 0
    finally:
        mp.undo()
    snaps = {seed: _snapshot(base / f"seed{seed}") for seed in (1, 0)}
    return base, snaps, ops.n


def test_reproduce_refuses_a_directory_with_other_files(tmp_path, monkeypatch, capsys):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")
    _no_compute(monkeypatch)
    assert cli.main(["reproduce", "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert "notes.txt" in one_line(capsys.readouterr().err)


@pytest.mark.parametrize("at", [0.3, 0.8, 0.95, 1.0])
def test_sigint_during_publication_leaves_old_or_new(at, reproduced, tmp_path, monkeypatch, capsys):
    """A real SIGINT after a file operation (a fraction ``at`` of the way through them) of
    a ``reproduce`` into a directory holding an older run (seed 1): afterwards the directory
    holds the old run or the new one (seed 0), never a mixture, and the message says which."""
    base, snaps, total = reproduced
    monkeypatch.setenv("SKILLPAPER_CACHE", str(base / "cache"))  # the run is cached
    out = tmp_path / "out"
    shutil.copytree(base / "seed1", out)
    _FileOperations(monkeypatch, at=max(1, round(at * total)))
    status = _reproduce(out, 0)
    err = capsys.readouterr().err
    after = _snapshot(out)
    assert after in (snaps[1], snaps[0]), sorted(after)
    if status == 130:
        note = err.strip().splitlines()[-1]
        assert ("unchanged" in note) == (after == snaps[1]), note
        assert ("written completely" in note) == (after == snaps[0]), note
    else:
        assert status == 0 and after == snaps[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging left


# --- 10. Ctrl-C stops within about an episode; progress moves per episode ------------------------
def test_progress_moves_within_an_experiment():
    """One long experiment: the progress callback sees episodes completed while it runs (not
    only when it ends); raising in the callback (as Ctrl-C would) stops the run early."""
    cfg = PaperConfig(episodes=10**6, max_steps=20, tau_decay=math.inf, n_skills=0)
    seen = []

    def progress(done, total):
        seen.append((done, total))
        if 1 < done < total:  # inside the experiment: the trial drawn, some episodes run
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_protocol(cfg, ("q_learning",), trials=1, experiments=1, workers=1, progress=progress)
    done, total = seen[-1]
    assert total == 1 + cfg.episodes and 1 < done < total


def test_ctrl_c_stops_a_long_experiment_promptly(tmp_path):
    """SIGINT while two long experiments run (each several seconds): the command ends
    within a few seconds, not when the experiments end."""
    proc = _popen(
        [
            "run",
            "--fresh",
            "--method",
            "q_learning",
            "--trials",
            "1",
            "--experiments",
            "2",
            "--workers",
            "2",
            "--episodes",
            "400000",
            "--set",
            "max_steps=300",
            "--set",
            "tau_decay=inf",
            "--set",
            "tau0=5",
        ],  # fmt: skip
        {"SKILLPAPER_CACHE": str(tmp_path / "cache")},
        tmp_path,
    )
    first = proc.stdout.readline()
    assert first.startswith("skillpaper run:"), first + proc.stderr.read()
    import time

    time.sleep(1.5)  # the kernels are running
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    took = time.monotonic() - sent
    assert proc.returncode == 130, err
    assert took < 3.0, f"Ctrl-C took {took:.1f} s"
    assert err.strip().splitlines()[-1].startswith("skillpaper: interrupted;")
