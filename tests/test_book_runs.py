"""The book's declared runs (:mod:`skillpaper.book.book_runs`): the list holds what the chapters'
settings define, the parallel sweep gives the bits of ``cached_protocol``, and strict mode
refuses a run the list does not hold or the sweep did not compute."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from skillpaper.analysis.stress import (
    GOAL_PLACEMENTS,
    LEARNERS4,
    ROOM_SIDES,
    size_config,
    size_scale,
)
from skillpaper.book import book_runs as br
from skillpaper.book.sweep_grids import SWEEPS
from skillpaper.config import PaperConfig
from skillpaper.engine.protocol import METHODS
from skillpaper.runs.cache import cached_protocol
from skillpaper.runs.protocol import run_protocol
from skillpaper.runs.scale import SCALES
from skillpaper.runs.sweep import expand_grid, sweep

SMOKE = SCALES["smoke"]


@pytest.fixture
def strict(monkeypatch):
    monkeypatch.setenv(br.STRICT_ENV, "1")


def _names(scale=SMOKE) -> set[str]:
    return {n for r in br.declared(scale) for n in r.names}


def test_every_sweep_variant_and_stress_run_is_declared():
    paths = br.declared_paths(SMOKE)
    base = PaperConfig().replace(**SMOKE.config_changes())
    for sw in SWEEPS.values():
        for changes in expand_grid(sw.grid):
            run = br.book_run("t", "t", base.replace(**changes), sw.methods, SMOKE)
            assert run.filename in paths, (sw.name, changes)
    for changes in GOAL_PLACEMENTS.values():
        methods = METHODS if not changes else LEARNERS4
        run = br.book_run("t", "t", base.replace(**changes), methods, SMOKE)
        assert run.filename in paths, changes
    for side in ROOM_SIDES:
        cfg = size_config(base, side)
        methods = METHODS if side == base.room_size else LEARNERS4
        run = br.book_run("t", "t", cfg, methods, size_scale(SMOKE, cfg))
        assert run.filename in paths, side


def test_each_run_once_and_the_shared_run_first():
    runs = br.declared(SMOKE)
    assert len({r.filename for r in runs}) == len(runs)
    assert runs[0].name == "main" and runs[0].methods == METHODS
    # the sensitivity sweep's base variant is the shared run: declared once, under both names
    assert "sensitivity: base" in runs[0].names
    assert {r.scale.name for r in runs} == {"smoke"}
    # one seed for the book, and the remedy's held-out test set at its own
    from skillpaper.analysis.remedy import TEST_SEED

    assert {r.seed for r in runs if not r.name.startswith("test set")} == {0}
    assert {r.seed for r in runs if r.name.startswith("test set")} <= {TEST_SEED}

    # the same list at every scale (the remedy's test set is declared once its development
    # runs are in the cache, which may hold them at one scale and not at the other)
    def fixed(scale):
        return [r for r in br.declared(scale) if not r.name.startswith("test set")]

    assert len(fixed(SMOKE)) == len(fixed(SCALES["paper"]))


def test_declared_run_is_the_request_of_cached_protocol(tmp_path):
    run = br.declared(SMOKE)[0]
    res = cached_protocol(scale=SMOKE, directory=tmp_path)
    assert [p.name for p in tmp_path.glob("*.npz")] == [run.filename]
    assert res.config == run.config and res.trials == run.trials


def test_strict_mode_refuses_an_undeclared_run(tmp_path, strict):
    with pytest.raises(br.UndeclaredRunError, match="does not hold.*beta"):
        cached_protocol(PaperConfig(beta=0.3), scale=SMOKE, directory=tmp_path)
    with pytest.raises(br.UndeclaredRunError, match="does not hold"):
        sweep(grid={"beta": [0.3, 0.5]}, methods=("proposed",), scale=SMOKE, directory=tmp_path)
    with pytest.raises(br.UndeclaredRunError, match="does not hold"):  # declared, other seed
        cached_protocol(scale=SMOKE, seed=1, directory=tmp_path)
    with pytest.raises(br.UndeclaredRunError, match="scale 'tiny'"):
        cached_protocol(scale=SMOKE.__class__("tiny", 1, 1, 5), directory=tmp_path)
    assert list(tmp_path.iterdir()) == []  # nothing computed


def test_strict_mode_refuses_a_declared_run_not_computed_before(tmp_path, strict):
    with pytest.raises(br.MissingRunError, match="python -m skillpaper.book"):
        cached_protocol(scale=SMOKE, directory=tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_strict_mode_value_is_checked(tmp_path, monkeypatch):
    monkeypatch.setenv(br.STRICT_ENV, "yes")
    with pytest.raises(ValueError, match="allowed are 1"):
        cached_protocol(scale=SMOKE, directory=tmp_path)
    monkeypatch.setenv(br.STRICT_ENV, "0")
    cached_protocol(PaperConfig(beta=0.3), ("q_learning",), SMOKE, trials=1, experiments=1,
                    directory=tmp_path)  # fmt: skip


def test_fill_gives_the_bits_of_cached_protocol_and_strict_pages_read_them(tmp_path, monkeypatch):
    runs = [r for r in br.declared(SMOKE) if r.name in ("main", "macro-actions", "beta: beta=2.0")]
    assert len(runs) == 3
    report = br.fill(SMOKE, workers=2, directory=tmp_path, runs=runs)
    assert len(report.computed) == 3 and report.workers == 2
    costs = br.read_costs(SMOKE, tmp_path)
    assert set(costs) == {r.filename for r in runs}
    assert all(c["cpu_s"] >= 0 and c["wall_s"] > 0 for c in costs.values())
    again = br.fill(SMOKE, workers=2, directory=tmp_path, runs=runs)
    assert again.computed == []  # everything read from the cache
    monkeypatch.setenv(br.STRICT_ENV, "1")
    main = cached_protocol(scale=SMOKE, directory=tmp_path)
    beta = sweep(grid={"beta": [2.0]}, methods=("proposed",), scale=SMOKE, directory=tmp_path)
    assert main.meta["from_cache"] and beta.computed == [False]
    by_name = {r.name: r for r in runs}
    for res, run in ((main, by_name["main"]), (beta.results[0], by_name["beta: beta=2.0"])):
        direct = run_protocol(run.config, run.methods, run.trials, run.experiments, run.seed, 1)
        for name in ("steps", "returns", "collisions", "intrinsic", "executions"):
            np.testing.assert_array_equal(getattr(res, name), getattr(direct, name))


def test_the_workers_warm_numbas_kernels_in_parts_before_the_runs(monkeypatch, tmp_path):
    """With two workers or more, the fill's pool first warms each part of the kernels once
    (:func:`skillpaper.runs.numba_cache.warm`, one part a worker) and counts their CPU
    seconds, once per numba cache directory; with one worker, which compiles every kernel
    once anyway, nothing."""
    from concurrent.futures import Future

    from skillpaper.runs.numba_cache import WARM_PARTS, warm

    class Pool:
        def __init__(self):
            self.calls = []

        def submit(self, fn, *args):
            self.calls.append((fn, args))
            fut = Future()
            fut.set_result(1.5)
            return fut

    monkeypatch.setattr(br, "_WARMED", set())
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "a"))
    pool, tally, said = Pool(), {"cpu": 0.25}, []
    br._warm_up(pool, 1, said.append, tally)
    assert pool.calls == [] and tally["cpu"] == 0.25 and not said
    br._warm_up(pool, 2, said.append, tally)
    assert pool.calls == [(warm, (k,)) for k in range(WARM_PARTS)] and WARM_PARTS >= 2
    assert tally["cpu"] == 0.25 + 1.5 * WARM_PARTS and "warmed" in said[0]
    pool = Pool()
    br._warm_up(pool, 2, said.append, tally)  # this cache is warm: the next pass skips it
    assert pool.calls == []
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "b"))
    br._warm_up(pool, 2, said.append, tally)  # another cache: warmed
    assert len(pool.calls) == WARM_PARTS


def test_fill_rejects_bad_workers(tmp_path):
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="workers"):
            br.fill(SMOKE, workers=bad, directory=tmp_path, runs=[])


def test_a_group_registers_once():
    with pytest.raises(ValueError, match="registered twice"):
        br.book_group("main")(lambda scale, seed: ())


def test_a_new_group_extends_the_list(monkeypatch):
    monkeypatch.setitem(br.GROUPS, "extra", lambda scale, seed: [
        br.book_run("extra", "extra: beta 0.3", PaperConfig(beta=0.3), ("proposed",), scale)
    ])  # fmt: skip
    br._declared_cached.cache_clear()
    try:
        assert "extra: beta 0.3" in _names()
    finally:
        monkeypatch.delitem(br.GROUPS, "extra")
        br._declared_cached.cache_clear()
    assert "extra: beta 0.3" not in _names()


def test_list_on_the_command_line(capsys):
    assert br.main(["--scale", "smoke", "--list"]) == 0
    out = capsys.readouterr().out
    assert f"{len(br.declared(SMOKE))} runs at the smoke scale" in out
    assert "room side 35" in out


def test_expected_wall_follows_the_fill_schedule():
    from benchmarks.book_cost import expected_wall

    assert expected_wall([], 2) == 0.0
    assert expected_wall([3.0, 2.0, 2.0, 1.0], 1) == pytest.approx(8.0)
    assert expected_wall([3.0, 2.0, 2.0, 1.0], 2) == pytest.approx(4.0)  # {3, 1}, {2, 2}
    assert expected_wall([4.0, 3.0, 3.0, 2.0], 3) == pytest.approx(5.0)  # {4}, {3, 2}, {3}
    # a job longer than the share of every core (total / cores) is spread over every core
    assert expected_wall([10.0, 1.0, 1.0], 2) == pytest.approx(6.0)
    with pytest.raises(ValueError, match="cores"):
        expected_wall([1.0], 0)


def test_remedy_test_set_is_declared_only_after_the_pick_and_only_for_it(tmp_path, monkeypatch):
    from skillpaper.analysis import remedy

    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path))
    br._declared_cached.cache_clear()
    try:
        before = br.declared(SMOKE)
        assert not [r for r in before if r.name.startswith("test set")]
        development = [r for r in before if r.group == "remedy"]
        assert development and {r.seed for r in development} == {remedy.DEV_SEED}
        references = [r for r in before if r.name == "main" or r.name.startswith("goal: ")]
        br.fill(SMOKE, workers=2, directory=tmp_path, runs=development + references)
        br._declared_cached.cache_clear()
        after = br.declared(SMOKE)
        test = [r for r in after if r.name.startswith("test set")]
        pick = remedy.pick_remedy(remedy.development_table(remedy.development_runs(SMOKE)))
        assert pick["pick"] is not None and len(test) == 4
        assert {r.seed for r in test} == {remedy.TEST_SEED}
        assert remedy.TEST_SEED not in {r.seed for r in after if r not in test}
        configs = {r.config for r in test}
        for cfg, remedy_cfg in remedy.held_out_configs(pick["pick"]).values():
            assert cfg.replace(**SMOKE.config_changes()) in configs
            assert remedy_cfg.replace(**SMOKE.config_changes()) in configs
    finally:
        br._declared_cached.cache_clear()


def test_the_strict_check_learns_the_remedys_pick_only_for_a_run_it_does_not_know(
    tmp_path, monkeypatch, strict
):
    """A request among the runs declared without reading the cache (every run but the
    remedy's test set) is checked without reading the development runs for the pick; any
    other request is checked against the whole list, pick included."""
    picks = []

    def pick(scale):
        picks.append(scale.name)
        return None

    monkeypatch.setattr(br, "_remedy_pick", pick)
    br._declared_cached.cache_clear()
    br._declared_without_reads.cache_clear()
    try:
        run = br.book_run("stress", "macro-actions", PaperConfig(), ("macro_actions",), SMOKE)
        (tmp_path / run.filename).write_bytes(b"")
        br.check_declared(SMOKE, run.request, tmp_path / run.filename)
        assert picks == []
        with pytest.raises(br.UndeclaredRunError, match="does not hold"):
            br.check_declared(SMOKE, run.request, tmp_path / "run-smoke-0000000000000000.npz")
        assert picks == ["smoke"]
        assert run.filename in br._declared_without_reads(SMOKE, br.BOOK_SEED)
        assert not any(
            r.name.startswith("test set") and r.filename in br._declared_without_reads(SMOKE, 0)
            for r in br.declared(SMOKE)
        )
    finally:
        br._declared_cached.cache_clear()
        br._declared_without_reads.cache_clear()


# --- tasks: a chapter's computations that are not protocol runs -------------------------
def _write_marker(path: str, text: str, workers: int = 1) -> None:
    """A task for the tests: writes ``text`` and the thread count it was given."""
    from pathlib import Path

    Path(path).write_text(f"{text} {workers}")


def test_the_four_rooms_tasks_are_the_pages_own_calls():
    from skillpaper.analysis import rooms_example as rx

    for scale in SCALES.values():
        tasks = {t.name: t for t in br.declared_tasks(scale) if t.group == "rooms"}
        assert set(tasks) == {"rooms: SMDP Q-learning curves", "rooms: four-rooms study",
                              "rooms: intra-option learning"}  # fmt: skip
        # the page: rx.learning_curves(scale.name), rx.four_rooms_study(scale.name),
        # rx.intra_option_run(scale.name) (RoomsRuns)
        intra = tasks["rooms: intra-option learning"]
        assert intra.path == rx.intra_option_request(scale.name)[1]
        assert intra.function == "skillpaper.analysis.rooms_example:intra_option_run"
        assert dict(intra.kwargs) == {"scale": scale.name, "seed": 0}
        assert tasks["rooms: SMDP Q-learning curves"].path == rx.learning_curves_request(
            scale.name)[1]  # fmt: skip
        assert tasks["rooms: four-rooms study"].path == rx.four_rooms_study_request(scale.name)[1]
        assert dict(tasks["rooms: four-rooms study"].kwargs) == {"scale": scale.name, "seed": 0}
        assert tasks["rooms: four-rooms study"].threads == "workers"


def test_the_failure_tasks_are_the_verdicts_diagnostic_runs_and_strict_pages_need_them(
    tmp_path, strict
):
    from skillpaper.analysis import failure

    for scale in SCALES.values():
        tasks = [t for t in br.declared_tasks(scale) if t.group == "failure"]
        configs = failure.diagnostic_configs()
        assert [t.name for t in tasks] == [f"failure: diagnostic run ({n})" for n in configs]
        for task, cfg in zip(tasks, configs.values(), strict=True):
            assert task.function == "skillpaper.analysis.failure:diagnostic_run"
            assert dict(task.kwargs) == {"config": cfg, "scale": scale.name, "seed": 0}
            assert task.path == failure.diagnostic_file(cfg, scale.name)
            assert task.path.name.startswith(f"diag-{scale.name}-") and task.threads == "workers"
    cfg = failure.diagnostic_configs()["control"]
    with pytest.raises(br.MissingRunError, match="python -m skillpaper.book"):
        failure.diagnostic_run(cfg, scale=SMOKE, directory=tmp_path)  # declared, not computed
    with pytest.raises(br.UndeclaredRunError, match="does not hold"):
        failure.diagnostic_run(cfg.replace(r_p=1.0), scale=SMOKE, directory=tmp_path)
    assert list(tmp_path.iterdir()) == []  # nothing computed


def test_a_task_is_computed_in_the_sweep_once_and_its_cost_recorded(tmp_path):
    out = tmp_path / "marker.txt"
    task = br.BookTask("t", "marker", "tests.test_book_runs:_write_marker",
                       (("path", str(out)), ("text", "done")), out, threads="workers")  # fmt: skip
    report = br._fill_once(SMOKE, 2, tmp_path, runs=[], tasks=[task])
    assert out.read_text() == "done 2"  # alone, it outlasts the others' share: every thread
    assert [t.name for t in report.tasks] == ["marker"] and report.computed == []
    assert "and 1 tasks" in report.summary()
    assert br.read_costs(SMOKE, tmp_path)["marker.txt"]["name"] == "marker"
    out.write_text("kept")
    again = br._fill_once(SMOKE, 2, tmp_path, runs=[], tasks=[task])
    assert again.tasks == [] and out.read_text() == "kept"


def test_the_cost_report_counts_the_tasks_beside_the_runs(tmp_path, monkeypatch):
    """``make bench``'s report (benchmarks.book_cost) counts what the sweep computes: the
    declared runs and the declared tasks, by group, in the CPU seconds and in the expected
    wall time; a task whose file is cached without a cost record is named as not measured."""
    from benchmarks import book_cost as bc

    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path))  # the tasks write there
    run = br.book_run("tiny", "tiny: Q-learning", PaperConfig(n_skills=0), ("q_learning",), SMOKE)
    marker, kept = tmp_path / "marker.txt", tmp_path / "kept.txt"
    monkeypatch.setattr(br, "GROUPS", {"tiny": lambda scale, seed: [run]})
    monkeypatch.setattr(br, "TASK_GROUPS", {"t": lambda scale, seed: [
        br.BookTask("t", "marker", "tests.test_book_runs:_write_marker", (), marker),
        br.BookTask("t", "kept", "tests.test_book_runs:_write_marker", (), kept)]})  # fmt: skip
    # the sweep found everything computed; its ledger holds the run and one task
    monkeypatch.setattr(bc, "fill", lambda *a, **k: br.FillReport([run], [], 0.0, 0.0, 1))
    entry = lambda name, group, cpu: {"name": name, "group": group, "cpu_s": cpu,  # noqa: E731
                                      "wall_s": cpu, "threads": 1}  # fmt: skip
    br._write_ledger(SMOKE, tmp_path, {run.filename: entry(run.name, "tiny", 3.0),
                                       "marker.txt": entry("marker", "t", 2.0)}, {})  # fmt: skip
    br._declared_cached.cache_clear()
    try:
        cost = bc.book_cost(SMOKE, workers=1, cores=(1, 2), directory=tmp_path)
        elsewhere = bc.book_cost(SMOKE, workers=1, cores=(1,), directory=tmp_path / "other")
    finally:
        br._declared_cached.cache_clear()
    assert (cost["runs"], cost["tasks"], cost["measured"]) == (1, 2, 2)
    assert cost["unmeasured"] == ["kept"]
    assert {k: (g["runs"], g["tasks"], g["cpu_s"]) for k, g in cost["groups"].items()} == {
        "tiny": (1, 0, 3.0), "t": (0, 1, 2.0)}  # fmt: skip
    assert [(r["name"], r["kind"]) for r in cost["largest"]] == [
        ("tiny: Q-learning", "run"), ("marker", "task")]  # fmt: skip
    # on 2 cores the run (3 CPU s, more than 5 / 2) is spread over both, then the task
    assert cost["cpu_s"] == 5.0 and cost["expected_wall_s"] == {1: 5.0, 2: 3.5}
    text = bc.format_cost(cost)
    assert "1 runs and 2 tasks, 5.0 CPU s" in text and "marker (t, task)" in text
    assert "not measured: 1 runs or tasks (['kept'] ...)" in text
    # the tasks are computed into the cache directory only: a report on another has none
    assert elsewhere["tasks"] == 0 and elsewhere["unmeasured"] == [run.name]


class _InProcess(ThreadPoolExecutor):
    """A pool of threads in place of fill's worker processes (the same calls, no spawn)."""

    def __init__(self, max_workers=None, mp_context=None):
        super().__init__(max_workers)


def test_the_record_of_the_last_fill_covers_every_pass(tmp_path, monkeypatch):
    """A fill whose list grows after a pass (as the remedy's test set does) records one last
    fill: the runs of both passes, their CPU and wall seconds summed."""
    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path))
    monkeypatch.setattr(br, "ProcessPoolExecutor", _InProcess)
    cfg = PaperConfig(n_skills=0, episodes=5)
    first = br.book_run("a", "a: Q-learning", cfg, ("q_learning",), SMOKE)

    def second(scale, seed):  # declared once the first is computed
        if first.path(tmp_path).exists():
            yield br.book_run("b", "b: beta 0.3", cfg.replace(beta=0.3), ("q_learning",), scale)

    monkeypatch.setattr(br, "GROUPS", {"a": lambda scale, seed: [first], "b": second})
    monkeypatch.setattr(br, "TASK_GROUPS", {})
    br._declared_cached.cache_clear()
    try:
        report = br.fill(SMOKE, 1, tmp_path)
    finally:
        br._declared_cached.cache_clear()
    assert [r.name for r in report.computed] == ["a: Q-learning", "b: beta 0.3"]
    last = br.read_last_fill(SMOKE, tmp_path)
    assert last["computed"] == 2 and last["passes"] == 2 and last["declared"] == 2
    assert last["cpu_s"] == pytest.approx(report.cpu_s, abs=2e-3) and last["cpu_s"] > 0
    assert last["wall_s"] == pytest.approx(report.wall_s, abs=0.05)
    costs = br.read_costs(SMOKE, tmp_path)
    assert sum(c["cpu_s"] for c in costs.values()) == pytest.approx(last["cpu_s"], abs=2e-3)
