"""Faults a hostile but realistic user meets: bad output paths, read-only and full disks,
edited cache files, numpy values in configs, settings that pass validation and then crash,
huge counts, signals, interrupted publication, wrong actions (a corrupted numba cache and
the temporary files of killed processes: test_numba_cache, test_files).

Read-only directories and full disks are real: a read-only (or tiny) tmpfs mounted for the
test when running as root (root ignores file permissions), a mode-0555 directory otherwise;
a test that needs root to mount skips cleanly without it. Signals are real signals sent to
subprocesses (or to this process where the test checks an in-process critical section).
"""

from __future__ import annotations

import functools
import importlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import warnings
from concurrent.futures import Executor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from skillpaper import PaperConfig, Results, cached_protocol, cli, prepare_trial, run_protocol
from skillpaper.runs.cache import cache_key
from skillpaper.runs.scale import Scale
from skillpaper.runs.sweep import sweep

ROOT = Path(__file__).resolve().parent.parent
sweep_module = importlib.import_module("skillpaper.runs.sweep")  # the module (the package exports
# the function under the same name)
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
    "format-1-without-visit-tables": (
        lambda h: {**h, "format": "skillpaper-results-1"},
        lambda a: [a.pop("visits"), a.pop("first_tried")],
    ),
    "visits-missing": (None, lambda a: a.pop("visits")),
    "first-tried-of-one-experiment": (
        None,
        lambda a: a.update(first_tried=a["first_tried"][:, :, 0]),
    ),  # fmt: skip
    "visits-int32": (None, lambda a: a.update(visits=a["visits"].astype(np.int32))),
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
            "4000000",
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
    # the run would take minutes (4,000,000 episodes); a stop within one episode's polling
    # ends it in well under a second on a quiet machine: the bound leaves room for load
    assert took < 20.0, f"Ctrl-C took {took:.1f} s"
    assert err.strip().splitlines()[-1].startswith("skillpaper: interrupted;")


# =================================================================================================
# Issue #21: the five classes of defects, one test each (every case a parameter)
# =================================================================================================
Q = ("q_learning",)


def _reference(config=None, seed=0) -> Results:
    """The run a request of the tiny scale must give (computed here, not cached)."""
    config = (config or PaperConfig()).replace(**TINY_SCALE.config_changes())
    return run_protocol(config, Q, trials=TINY_SCALE.trials, experiments=1, seed=seed, workers=1)


class _Tampering(Executor):
    """A real thread pool whose task results are replaced by ``tamper(fn, *args)``."""

    def __init__(self, tamper, max_workers=2):
        self._pool = ThreadPoolExecutor(max_workers=max_workers)
        self._tamper = tamper

    def submit(self, fn, /, *args, **kwargs):
        return self._pool.submit(self._tamper, fn, *args, **kwargs)

    def shutdown(self, wait=True, *, cancel_futures=False):
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


def _edited(change):
    def tamper(fn, *args):
        res = fn(*args)
        change(res)
        return res

    return tamper


def _cut_episode(res):
    for name in ("steps", "returns", "collisions", "intrinsic", "executions"):
        setattr(res, name, getattr(res, name)[..., :-1])


TAMPERED = {
    "another-config": lambda fn, cfg, *rest: fn({**cfg, "beta": 0.0}, *rest),
    "another-seed": lambda fn, cfg, m, t, x, seed, w: fn(cfg, m, t, x, seed + 1, w),
    "another-engine-code": _edited(lambda r: r.meta.update(code="0" * 16)),
    "another-version": _edited(lambda r: r.meta.update(version="0.0.0")),
    "none": lambda fn, *args: None,
    "not-results": lambda fn, *args: {"steps": [1, 2]},
    "wrong-shape": _edited(_cut_episode),
    "damaged": _edited(lambda r: r.steps.__setitem__((0, 0, 0, 0), -4)),
}


def _case_executor(kind, tmp_path):
    directory = tmp_path / "c"
    with _Tampering(TAMPERED[kind]) as pool, pytest.warns(UserWarning, match="refused") as rec:
        res = sweep(
            grid={"beta": [0.25]}, methods=Q, scale=TINY_SCALE, experiments=1,
            executor=pool, directory=directory, progress=False,
        )  # fmt: skip
    assert len([w for w in rec if "refused" in str(w.message)]) == 1
    want = _reference(PaperConfig(beta=0.25))
    assert res.results[0].equals(want) and res.frame["beta"].eq(0.25).all()
    (path,) = directory.glob("run-*.npz")
    assert Results.load(path).equals(want)  # what is cached is the variant's own run


def _case_grid_over_episodes(tmp_path):
    res = sweep(grid={"episodes": [4, 7]}, methods=Q, scale=TINY_SCALE, experiments=1,
                directory=tmp_path / "c", progress=False)  # fmt: skip
    assert [r.episodes for r in res.results] == [4, 7]
    assert [r.config.episodes for r in res.results] == [4, 7]
    assert sorted(res.frame["episodes"].unique()) == [4, 7]


BAD_ARGUMENTS = {
    "seed=1.5": {"seed": 1.5},
    "seed=True": {"seed": True},
    "seed='1'": {"seed": "1"},
    "trials=1.9": {"trials": 1.9},
    "experiments=1.5": {"experiments": 1.5},
    "workers=0": {"workers": 0},
    "workers=-3": {"workers": -3},
}


def _case_arguments_checked_on_a_hit(name, tmp_path):
    directory = tmp_path / "c"
    good = {"seed": 1, "trials": 1, "experiments": 1, "workers": 1}
    cached_protocol(None, Q, scale=TINY_SCALE, directory=directory, **good)
    sweep(methods=Q, scale=TINY_SCALE, directory=directory, progress=False, **good)
    bad = {**good, **BAD_ARGUMENTS[name]}
    field = name.split("=")[0]
    with pytest.raises(ValueError, match=f"{field}="):
        cached_protocol(None, Q, scale=TINY_SCALE, directory=directory, **bad)
    with pytest.raises(ValueError, match=f"{field}="):
        sweep(methods=Q, scale=TINY_SCALE, directory=directory, progress=False, **bad)


def _set(name, index, value):
    def edit(a):
        a[name][index] = value

    return edit


DAMAGE = {
    "negative-steps": _set("steps", (0, 0, 0, 0), -3),
    "steps-above-max_steps": _set("steps", (0, 1, 0, 2), 301),
    "zero-steps": _set("steps", (0, 0, 0, 1), 0),
    "nan-return": _set("returns", (0, 0, 0, 3), np.nan),
    "infinite-return": _set("returns", (0, 0, 0, 3), -np.inf),
    "return-does-not-add-up": lambda a: a["returns"].__setitem__((0, 1, 0, 0), 0.5),
    "collisions-above-steps": lambda a: a["collisions"].__setitem__((0, 0, 0, 0), 10**6),
    # state 18 is the start (1, 1) of the 17 x 17 room, state 0 a corner of the wall
    "visits-do-not-add-up": lambda a: a["visits"].__setitem__(
        (0, 0, 18, 1), a["visits"][0, 0, 18, 1] + 1
    ),
    "first-tried-beyond-the-run": _set("first_tried", (0, 0, 0, 18, 0), 10**6),
    "first-tried-where-nothing-was-counted": _set("first_tried", (0, 0, 0, 0, 0), 1),
}


def _case_damaged_cache(name, tmp_path):
    directory = tmp_path / "c"
    first = cached_protocol(None, Q, scale=TINY_SCALE, experiments=1, directory=directory)
    (path,) = directory.glob("run-*.npz")
    _rewrite(path, arrays=DAMAGE[name])
    with pytest.raises(ValueError) as raised:
        Results.load(path)
    assert str(path) in str(raised.value)
    with pytest.warns(UserWarning) as rec:
        again = cached_protocol(None, Q, scale=TINY_SCALE, experiments=1, directory=directory)
    assert len(rec) == 1 and "recomputing" in str(rec[0].message)
    assert not again.meta["from_cache"] and again.equals(first)
    assert Results.load(path).equals(first)  # overwritten
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sweep(methods=Q, scale=TINY_SCALE, experiments=1, directory=directory,
                     progress=False).computed == [False]  # fmt: skip


CLASS_1 = {
    **{f"executor-{k}": functools.partial(_case_executor, k) for k in TAMPERED},
    "grid-over-episodes": _case_grid_over_episodes,
    **{f"hit-{k}": functools.partial(_case_arguments_checked_on_a_hit, k) for k in BAD_ARGUMENTS},
    **{f"cache-{k}": functools.partial(_case_damaged_cache, k) for k in DAMAGE},
}


@pytest.mark.parametrize("case", list(CLASS_1))
def test_class_1_nothing_reaches_the_user_that_no_run_of_the_request_produced(case, tmp_path):
    """Results from an executor or the cache are of the request, whole and undamaged, or
    refused with one warning and recomputed; arguments are checked before any lookup."""
    CLASS_1[case](tmp_path)


# --- class 2: refusals name the right thing, at the right time ---------------------------------
def _case_cli_set_with_episodes(tmp_path, capsys, monkeypatch):
    argv = ["run", "--scale", "smoke", "--episodes", "60", "--trials", "1", "--experiments", "1",
            "--method", "q_learning", "--set", "n_skills=0", "--set", "tau_decay=0.1", "--quiet"]  # fmt: skip
    assert cli.main(argv) == 0, capsys.readouterr().err
    # and a setting that truly underflows within the episodes that run is refused, naming them
    argv[4] = "6000"
    assert cli.main(argv) == 2
    assert "episodes=6000" in one_line(capsys.readouterr().err)


def _case_scale_argument(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("SKILLPAPER_SCALE", raising=False)
    for call in (
        lambda: cached_protocol(scale="Smoke", directory=tmp_path),
        lambda: sweep(scale="Smoke", directory=tmp_path),
    ):
        with pytest.raises(ValueError, match=r"scale='Smoke' is not one of") as raised:
            call()
        assert "SKILLPAPER_SCALE" not in str(raised.value)


def _case_scale_env_not_needed(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("SKILLPAPER_SCALE", "bogus")
    out = tmp_path / "fig3.png"
    assert cli.main(["figure", "3", "--out", str(out), "--quiet"]) == 0, capsys.readouterr().err
    assert out.stat().st_size > 0


GRIDS = {
    "scalar": ({"beta": 0.25}, "'beta'"),
    "none": ({"beta": None}, "'beta'"),
    "string": ({"reward_rule": "exclusive"}, "'reward_rule'"),
    "string-grid": ("beta", "grid='beta'"),
    "list-of-strings": (["beta"], r"grid\[0\]"),
}


def _case_grid(name, tmp_path, capsys, monkeypatch):
    grid, names = GRIDS[name]
    monkeypatch.setattr(sweep_module, "run_protocol", _refuse_to_run)
    with pytest.raises(ValueError, match=names):
        sweep(grid=grid, methods=Q, scale=TINY_SCALE, directory=tmp_path, progress=False)


def _refuse_to_run(*args, **kwargs):
    raise AssertionError("computed before refusing its arguments")


def _case_load_bad_config(name, tmp_path, capsys, monkeypatch):
    directory = tmp_path / "c"
    cached_protocol(None, Q, scale=TINY_SCALE, experiments=1, directory=directory)
    (path,) = directory.glob("run-*.npz")
    change = {"warp": {"warp": 9}, "alpha": {"alpha": 7}}[name]
    _rewrite(path, header=lambda h: {**h, "config": {**h["config"], **change}})
    with pytest.raises(ValueError, match=name) as raised:
        Results.load(path)
    assert str(path) in str(raised.value)


def _provenance_files(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from skillpaper.runs.export import _CSV_BANNER

    banner_only = tmp_path / "banner.csv"
    banner_only.write_text(_CSV_BANNER + "\na,b\n1,2\n", encoding="utf-8")
    bad_json = tmp_path / "badjson.csv"
    bad_json.write_text(_CSV_BANNER + "\n# seed: {not json\na\n1\n", encoding="utf-8")
    latin = tmp_path / "latin.csv"
    latin.write_bytes(_CSV_BANNER.encode() + b'\n# cpu: "\xe9"\na\n1\n')
    table = pa.table({"a": [1]})
    as_list = tmp_path / "list.parquet"
    pq.write_table(
        table.replace_schema_metadata({b"skillpaper.runs.provenance": b"[1, 2]"}), as_list
    )
    broken = tmp_path / "broken.parquet"
    broken.write_bytes(b"PAR1 this is not parquet PAR1")
    bad_meta = tmp_path / "badmeta.parquet"
    pq.write_table(table.replace_schema_metadata({b"skillpaper.runs.provenance": b"{x"}), bad_meta)
    return {
        "banner-only-csv": banner_only,
        "json-error": bad_json,
        "unicode-error": latin,
        "parquet-list": as_list,
        "arrow-invalid": broken,
        "parquet-bad-json": bad_meta,
    }


def _case_read_provenance(name, tmp_path, capsys, monkeypatch):
    from skillpaper.runs.export import read_provenance

    path = _provenance_files(tmp_path)[name]
    with pytest.raises(ValueError) as raised:
        read_provenance(path)
    assert str(path) in str(raised.value)


CLASS_2 = {
    "cli-set-checked-with-the-episodes-that-run": _case_cli_set_with_episodes,
    "scale-argument-named": _case_scale_argument,
    "scale-variable-only-when-needed": _case_scale_env_not_needed,
    **{f"grid-{k}": functools.partial(_case_grid, k) for k in GRIDS},
    **{f"load-config-{k}": functools.partial(_case_load_bad_config, k) for k in ("warp", "alpha")},
    **{
        f"provenance-{k}": functools.partial(_case_read_provenance, k)
        for k in (
            "banner-only-csv", "json-error", "unicode-error", "parquet-list", "arrow-invalid",
            "parquet-bad-json",
        )
    },
}  # fmt: skip


@pytest.mark.parametrize("case", list(CLASS_2))
def test_class_2_refusals_name_the_right_thing_at_the_right_time(
    case, tmp_path, capsys, monkeypatch
):
    CLASS_2[case](tmp_path, capsys, monkeypatch)


# --- class 3: a cache that cannot be used never stops the run ----------------------------------
def _unreadable(where: Path, monkeypatch) -> None:
    """Make ``where`` a directory this process cannot search: mode 000; as root (whom
    permissions do not stop) every stat and open under it fails with EACCES instead."""
    where.mkdir()
    if os.geteuid() != 0:
        where.chmod(0)
        return
    import builtins
    import errno
    import pathlib

    def denied(path):
        return str(path).startswith(str(where) + os.sep)

    real_stat, real_open, real_mkdir = pathlib.Path.stat, builtins.open, os.mkdir

    def stat(self, *args, **kwargs):
        if denied(self):
            raise PermissionError(errno.EACCES, "Permission denied", str(self))
        return real_stat(self, *args, **kwargs)

    def opener(file, *args, **kwargs):
        if isinstance(file, str | Path) and denied(file):
            raise PermissionError(errno.EACCES, "Permission denied", str(file))
        return real_open(file, *args, **kwargs)

    def mkdir(path, *args, **kwargs):
        if denied(path):
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real_mkdir(path, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "stat", stat)
    monkeypatch.setattr(builtins, "open", opener)
    monkeypatch.setattr(os, "mkdir", mkdir)


@pytest.mark.parametrize("case", ["name-too-long", "unreadable-directory", "directory-in-place"])
@pytest.mark.parametrize("via", ["cached_protocol", "sweep", "command-line"])
def test_class_3_a_cache_that_cannot_be_used_warns_once_and_returns_the_run(
    case, via, tmp_path, monkeypatch, capsys
):
    if case == "name-too-long":
        directory = tmp_path / ("x" * 300)
    elif case == "unreadable-directory":
        _unreadable(tmp_path / "locked", monkeypatch)
        directory = tmp_path / "locked" / "cache"
    else:
        directory = tmp_path / "c"
        cfg = PaperConfig().replace(**TINY_SCALE.config_changes())
        key = cache_key(cfg, Q, TINY_SCALE.trials, 1, 0)
        (directory / f"run-{TINY_SCALE.name}-{key}.npz").mkdir(parents=True)
    monkeypatch.setenv("SKILLPAPER_CACHE", str(directory))
    try:
        if via == "command-line":
            argv = ["run", "--trials", "2", "--experiments", "1", "--episodes", "6",
                    "--method", "q_learning", "--quiet"]  # fmt: skip
            assert cli.main(argv) == 0
            err = capsys.readouterr().err
            assert err.count("warning") == 1 and "Traceback" not in err, err
            return
        with pytest.warns(UserWarning) as rec:
            if via == "sweep":
                res = sweep(methods=Q, scale=TINY_SCALE, experiments=1, progress=False).results[0]
            else:
                res = cached_protocol(None, Q, scale=TINY_SCALE, experiments=1)
        assert len(rec) == 1, [str(w.message) for w in rec]
        assert "cannot be" in str(rec[0].message)
        assert res.equals(_reference()) and not res.meta["from_cache"]
    finally:
        if case == "unreadable-directory" and os.geteuid() != 0:
            (tmp_path / "locked").chmod(0o755)


# --- class 4: no side effects on the user's own tools -----------------------------------------
def _run_cli(args, env_extra, cwd):
    env = {**os.environ, "SKILLPAPER_SCALE": "smoke", **env_extra}
    return subprocess.run(
        [sys.executable, "-m", "skillpaper", *args], env=env, cwd=cwd,
        capture_output=True, timeout=600,
    )  # fmt: skip


def _case_git_index_untouched(tmp_path):
    from skillpaper.runs.provenance import source_state

    repo = tmp_path / "repo"
    repo.mkdir()
    git = ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], check=True)
    (repo / "a.txt").write_text("a\n")
    subprocess.run([*git, "add", "a.txt"], check=True)
    subprocess.run([*git, "commit", "-qm", "a"], check=True)
    index = repo / ".git" / "index"
    before = index.read_bytes(), index.stat().st_mtime_ns
    future = index.stat().st_mtime_ns + 10**10
    os.utime(repo / "a.txt", ns=(future, future))  # stale stat data: git status would refresh
    state = source_state(repo)
    assert state["source"] == "git" and state["git_dirty"] is False
    assert (index.read_bytes(), index.stat().st_mtime_ns) == before  # the index is not written
    assert not (repo / ".git" / "index.lock").exists()


def _case_config_ascii(tmp_path):
    done = _run_cli(["config"], {"PYTHONIOENCODING": "ascii"}, tmp_path)
    assert done.returncode == 0 and b"Traceback" not in done.stderr, done.stderr.decode()
    assert b"\\xa7" in done.stdout  # the section sign, escaped


def _case_run_out_ascii(tmp_path):
    out = tmp_path / "ünï" / "r.csv"
    args = ["run", "--trials", "1", "--experiments", "1", "--episodes", "4",
            "--method", "q_learning", "--out", str(out)]  # fmt: skip
    done = _run_cli(args, {"PYTHONIOENCODING": "ascii"}, tmp_path)
    assert done.returncode == 0 and b"Traceback" not in done.stderr, done.stderr.decode()
    assert out.is_file() and b"wrote" in done.stdout


def _case_mplbackend(tmp_path):
    out = tmp_path / "fig3.png"
    done = _run_cli(
        ["figure", "3", "--out", str(out), "--quiet"], {"MPLBACKEND": "bogus"}, tmp_path
    )
    assert done.returncode == 0, done.stderr.decode()
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


CLASS_4 = {
    "git-read-only": _case_git_index_untouched,
    "config-on-an-ascii-stdout": _case_config_ascii,
    "run-out-non-ascii-on-an-ascii-stdout": _case_run_out_ascii,
    "figure-whatever-MPLBACKEND": _case_mplbackend,
}


@pytest.mark.parametrize("case", list(CLASS_4))
def test_class_4_no_side_effects_on_the_users_tools(case, tmp_path):
    CLASS_4[case](tmp_path)


# --- class 5: no work done twice, none lost ----------------------------------------------------
def _counting(monkeypatch) -> list:
    calls = []
    real = sweep_module.run_protocol

    def counted(config, *args, **kwargs):
        calls.append(config)
        return real(config, *args, **kwargs)

    monkeypatch.setattr(sweep_module, "run_protocol", counted)
    return calls


def _case_duplicates(grid, tmp_path, monkeypatch):
    calls = _counting(monkeypatch)
    res = sweep(grid=grid, methods=Q, scale=TINY_SCALE, experiments=1,
                directory=tmp_path / "c", progress=False)  # fmt: skip
    assert len(calls) == 1 and len(res) == 2 and res.results[0].equals(res.results[1])
    assert len(list((tmp_path / "c").glob("run-*.npz"))) == 1


def _case_negative_zero(tmp_path, monkeypatch):
    assert cache_key(PaperConfig(beta=0.0), Q, 2, 1, 0) == cache_key(
        PaperConfig(beta=-0.0), Q, 2, 1, 0
    )
    calls = _counting(monkeypatch)
    sweep(grid={"beta": [0.0, -0.0]}, methods=Q, scale=TINY_SCALE, experiments=1,
          directory=tmp_path / "c", progress=False)  # fmt: skip
    assert len(calls) == 1
    again = cached_protocol(PaperConfig(beta=-0.0), Q, scale=TINY_SCALE, experiments=1,
                            directory=tmp_path / "c")  # fmt: skip
    assert again.meta["from_cache"]


def _fail_beta_0(fn, cfg, *rest):
    if cfg["beta"] == 0.0:
        raise RuntimeError("this worker failed")
    return fn(cfg, *rest)


def _case_failed_task(tmp_path, monkeypatch):
    grid = {"beta": [0.0, 0.5, 1.0]}
    kwargs = dict(methods=Q, scale=TINY_SCALE, experiments=1, directory=tmp_path / "c",
                  progress=False)  # fmt: skip
    with _Tampering(_fail_beta_0, max_workers=1) as pool, pytest.raises(RuntimeError):
        sweep(grid=grid, executor=pool, **kwargs)
    calls = _counting(monkeypatch)
    again = sweep(grid=grid, **kwargs)
    assert again.computed == [True, False, False] and len(calls) == 1


CLASS_5 = {
    "repeated-value": functools.partial(_case_duplicates, {"beta": [0.25, 0.25]}),
    "int-and-float": functools.partial(_case_duplicates, {"beta": [1, 1.0]}),
    "negative-zero-one-key": _case_negative_zero,
    "finished-variants-cached-when-a-task-fails": _case_failed_task,
}


@pytest.mark.parametrize("case", list(CLASS_5))
def test_class_5_no_work_done_twice_or_lost(case, tmp_path, monkeypatch):
    CLASS_5[case](tmp_path, monkeypatch)


# --- leftovers: provenance of every file reproduce writes; figures' metadata --------------------
def test_every_file_of_reproduce_records_the_runs_provenance(reproduced):
    import pandas as pd

    from skillpaper.runs.export import read_provenance

    base, _, _ = reproduced
    out = base / "seed0"
    record = Results.load(out / "results.npz").meta["provenance"]
    for path in sorted(out.iterdir()):
        assert read_provenance(path) == record, path.name
    tests = pd.read_csv(out / "paired_tests.csv", comment="#")
    assert len(tests) >= 3 and "p" in "".join(tests.columns)


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_figure_command_records_provenance_in_every_format(suffix, tmp_path):
    from skillpaper.runs.export import read_provenance

    out = tmp_path / f"fig7{suffix}"
    assert cli.main(["figure", "7", "--seed", "2", "--out", str(out), "--quiet"]) == 0
    record = read_provenance(out)
    assert record["recorded"] == "figure" and record["seed"] == 2
    assert record["config_sha256"] is not None


def test_pages_carry_no_thebe_binder_configuration(tmp_path):
    """sphinx-thebe (loaded by every Jupyter Book v1) writes a Binder configuration of its
    default repository into every page; book/_ext/no_thebe.py, listed in _config.yml, keeps
    it and thebe's assets out."""
    import yaml

    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))
    assert config["sphinx"]["local_extensions"].get("no_thebe") == "book/_ext"
    assert not config["launch_buttons"].get("thebe", False)
    src = tmp_path / "src"
    src.mkdir()
    (src / "index.rst").write_text("Title\n=====\n\nText.\n", encoding="utf-8")
    pages = {}
    for name, extensions in (("plain", ["sphinx_thebe"]), ("book", ["sphinx_thebe", "no_thebe"])):
        (src / "conf.py").write_text(
            f"import sys\nsys.path.insert(0, {str(ROOT / 'book' / '_ext')!r})\n"
            f"extensions = {extensions!r}\n",
            encoding="utf-8",
        )
        done = subprocess.run(
            [sys.executable, "-m", "sphinx", "-q", "-E", "-b", "html", str(src),
             str(tmp_path / name)],
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        pages[name] = (tmp_path / name / "index.html").read_text(encoding="utf-8")
    assert "binderOptions" in pages["plain"]  # what sphinx-thebe alone writes
    assert "thebe" not in pages["book"].lower()


def test_genuine_runs_of_every_swept_variant_pass_the_damage_check():
    """The rule of damage (skillpaper.runs.validate.check_values) refuses only what no run
    produces: runs of every learner under every variant the book sweeps (every value of
    every [choice] that can change a result), a short step limit and both reward rules pass."""
    from skillpaper.book.sweep_grids import (
        BETA_GRID,
        INTRINSIC_GRID,
        SENSITIVITY_GRID,
        SKILLS_GRID,
    )
    from skillpaper.engine.protocol import LEARNERS
    from skillpaper.runs.validate import ARRAY_DTYPES, check_values

    variants = [*SENSITIVITY_GRID, *INTRINSIC_GRID, *SKILLS_GRID, *BETA_GRID[:2]]
    variants += [{"max_steps": 30}, {"max_steps": 30, "reward_rule": "exclusive"}]
    for changes in variants:
        config = PaperConfig(episodes=12, **changes)
        res = run_protocol(config, LEARNERS, trials=1, experiments=1, seed=5, workers=2)
        check_values(config, {n: getattr(res, n) for n in ARRAY_DTYPES}, str(changes))
