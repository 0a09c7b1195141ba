"""Every run the book needs, declared once, and the one parallel sweep that computes them.

The chapters and the verdicts (:mod:`skillpaper.book.verdicts`) read their protocol runs through
:func:`skillpaper.runs.cache.cached_protocol` and :func:`skillpaper.runs.sweep.sweep`. This module
declares those runs (config, methods, scale, seed) from the same definitions the pages use,
never from a copy kept beside them:

- ``main``: the shared run of the paper's three learners (every chapter, the verdicts);
- ``sweep <name>``: every variant of every sweep of
  :data:`skillpaper.book.sweep_grids.SWEEPS` (the sensitivity and ablation chapters, the
  Interpretations page, the Discussion, the verdicts);
- ``stress``: the runs of the stress-test chapter, from the settings of
  :mod:`skillpaper.analysis.stress` (macro-actions, options without interruption, the goal
  placements, eq. (1) squared, the room sizes; the chapter, the Discussion and the verdicts).

Beside the protocol runs, a chapter may declare *tasks*: computations that are not protocol
runs but keep their result in a cache file of their own (:class:`BookTask`; the four-rooms
example's SMDP Q-learning curves, its four-rooms study and its intra-option run,
:mod:`skillpaper.analysis.rooms_example`; the failure's diagnostic runs,
:func:`skillpaper.analysis.failure.diagnostic_run`). They are computed in the same parallel
sweep when their file is missing, and strict mode holds the diagnostic runs to the list as
it holds the protocol runs.

``python -m skillpaper.book --workers N`` computes every declared run that the cache
(:func:`skillpaper.runs.cache.cache_dir`) does not hold, in one parallel sweep over the list: one
process per worker, the longest runs first. ``make book`` runs it before the build, so each
page only reads the cache, and a rebuild with the cache full is Sphinx time only. The bits are
those :func:`~skillpaper.runs.cache.cached_protocol` would compute (the same
:func:`~skillpaper.runs.protocol.run_protocol` call; a seed gives the same bits for any
number of workers, SPEC §8), and the files are the same cache files. The CPU seconds each run
took are kept in ``book-runs-cost-<scale>.json`` in the cache directory; ``make bench``
(:mod:`benchmarks.book_cost`) reports them: the number of runs, their CPU seconds and the
expected wall time on N cores.

Strict mode
    With ``SKILLPAPER_BOOK_RUNS_STRICT=1`` (set by ``make book`` and by the notebook run of
    ``make test``) every request of a run (:func:`skillpaper.runs.cache.check_request`, called by
    ``cached_protocol`` and ``sweep`` before they read the cache) must be a declared run, and
    its file must already be in the cache: a page asking for a run this list does not hold
    raises :class:`UndeclaredRunError`, one whose run was not computed beforehand raises
    :class:`MissingRunError`. So the pre-computation cannot silently miss a run. A request is
    first looked up among the runs declared without reading the cache (all but the remedy's
    test set), so a page that asks for none of the test set never reads the development runs
    to learn the pick.

Adding a chapter's runs (the four-rooms example, the remedy, ...)
    1. Define the chapter's settings once, in the module the chapter reads them from (as
       :mod:`skillpaper.analysis.stress` does): config changes, methods, scale.
    2. Declare them here: a function ``(scale, seed) -> iterable of BookRun`` decorated with
       ``@book_group("<name>")``, building each run with :func:`book_run` from those settings
       (see :func:`_stress`). A new sweep needs nothing: add it to
       :data:`skillpaper.book.sweep_grids.SWEEPS` and it is declared by :func:`_sweeps`.
    3. ``SKILLPAPER_SCALE=smoke python -m skillpaper.book --list`` shows the runs;
       ``make bench`` shows what the chapter adds to the book's cost; the strict notebook run
       of ``make test`` fails if the chapter asks for a run it did not declare.
"""

from __future__ import annotations

import argparse
import contextvars
import dataclasses
import functools
import json
import os
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from skillpaper.config import PaperConfig
from skillpaper.engine.protocol import METHODS
from skillpaper.runs.cache import (
    STRICT_ENV,
    cache_dir,
    cache_key,
    load_matching,
    run_request,
    save_or_warn,
)
from skillpaper.runs.files import atomic_write
from skillpaper.runs.scale import SCALES, Scale, current_scale

__all__ = [
    "STRICT_ENV",
    "BOOK_SEED",
    "BookRun",
    "UndeclaredRunError",
    "MissingRunError",
    "book_group",
    "book_run",
    "BookTask",
    "book_task_group",
    "TASK_GROUPS",
    "declared_tasks",
    "fill_tasks",
    "GROUPS",
    "declared",
    "declared_paths",
    "strict",
    "check_declared",
    "fill",
    "FillReport",
    "read_costs",
    "read_last_fill",
    "main",
]

#: The master seed of every run of the book (SPEC §8).
BOOK_SEED = 0


class UndeclaredRunError(RuntimeError):
    """A page asked, in strict mode, for a run that :func:`declared` does not list."""


class MissingRunError(RuntimeError):
    """A page asked, in strict mode, for a declared run that is not in the cache."""


@dataclass(frozen=True)
class BookRun:
    """One run of the book: what :func:`~skillpaper.runs.cache.cached_protocol` computes for
    ``(config, methods, scale, seed)``.

    Attributes
        group: the :func:`book_group` that declares it; names: its names (a run declared
            twice, by two groups or as two variants, has every name).
        config: the full config, its episodes those of ``scale``.
        methods: the learners; scale: the run's scale (trials, experiments, episodes);
        seed: the master seed.
    """

    group: str
    names: tuple[str, ...]
    config: PaperConfig
    methods: tuple[str, ...]
    scale: Scale
    seed: int = BOOK_SEED

    @property
    def name(self) -> str:
        return self.names[0]

    @property
    def trials(self) -> int:
        return self.scale.trials

    @property
    def experiments(self) -> int:
        return self.scale.experiments

    @property
    def request(self) -> dict:
        """The request :func:`skillpaper.runs.cache.cached_protocol` makes for this run."""
        return run_request(self.config, self.methods, self.trials, self.experiments, self.seed)

    @functools.cached_property
    def key(self) -> str:
        """:func:`~skillpaper.runs.cache.cache_key` of the run, computed once per run (the
        strict check reads the declared runs' file names for every request)."""
        return cache_key(self.config, self.methods, self.trials, self.experiments, self.seed)

    @property
    def filename(self) -> str:
        """The cache file's name (as :func:`~skillpaper.runs.cache.cached_protocol` names it)."""
        return f"run-{self.scale.name}-{self.key}.npz"

    def path(self, directory: Path | str | None = None) -> Path:
        return Path(directory if directory is not None else cache_dir()) / self.filename

    def size(self) -> float:
        """A rough measure of the run's work (method-episodes times the room's free cells),
        to order runs whose cost was never measured."""
        cells = (self.config.room_size - 2) ** 2
        return float(
            len(self.methods) * self.trials * self.experiments * self.config.episodes * cells
        )


def book_run(
    group: str,
    name: str,
    config: PaperConfig,
    methods: Sequence[str],
    scale: Scale,
    seed: int = BOOK_SEED,
) -> BookRun:
    """The run ``cached_protocol(config, methods, scale, seed)`` makes: ``config`` with the
    episodes of ``scale`` (as :func:`~skillpaper.runs.cache.cached_protocol` sets them)."""
    if not isinstance(config, PaperConfig):
        raise TypeError(f"book_run {name!r}: config must be a PaperConfig, got {type(config)}")
    config = config.replace(**scale.config_changes())
    return BookRun(group, (name,), config, tuple(methods), scale, int(seed))


#: The groups of declared runs: name -> function (scale, seed) -> iterable of BookRun.
GROUPS: dict[str, Callable[[Scale, int], Iterable[BookRun]]] = {}


@functools.lru_cache(maxsize=8)
def _declared_cached(scale: Scale, seed: int) -> tuple[BookRun, ...]:
    runs: dict[str, BookRun] = {}
    for fn in GROUPS.values():
        for run in fn(scale, seed):
            if run.filename in runs:
                first = runs[run.filename]
                runs[run.filename] = dataclasses.replace(first, names=first.names + run.names)
            else:
                runs[run.filename] = run
    return tuple(runs.values())


#: While True, a group that reads the cache to declare its runs (the remedy's test set, after
#: the pick on the development set) declares none of those: :func:`_declared_without_reads`.
_WITHOUT_READS = contextvars.ContextVar("skillpaper_book_runs_without_reads", default=False)


@functools.lru_cache(maxsize=8)
def _declared_without_reads(scale: Scale, seed: int) -> frozenset[str]:
    """The file names of the runs declared without reading the cache (those :func:`fill`'s
    first pass declares on an empty cache): the strict check of a page's request looks here
    first, so that a page whose runs are all among them reads no development run to learn
    the remedy's pick."""
    token = _WITHOUT_READS.set(True)
    try:
        return frozenset(run.filename for fn in GROUPS.values() for run in fn(scale, seed))
    finally:
        _WITHOUT_READS.reset(token)


def book_group(name: str):
    """Register a function ``(scale, seed) -> iterable of BookRun`` as the group ``name``."""

    def register(fn):
        if name in GROUPS:
            raise ValueError(f"book run group {name!r} is registered twice")
        GROUPS[name] = fn
        _declared_cached.cache_clear()
        _declared_without_reads.cache_clear()
        return fn

    return register


@book_group("main")
def _main(scale: Scale, seed: int) -> Iterable[BookRun]:
    """The shared run: ``cached_protocol(scale=scale)`` (every chapter, the verdicts)."""
    yield book_run("main", "main", PaperConfig(), METHODS, scale, seed)


@book_group("sweeps")
def _sweeps(scale: Scale, seed: int) -> Iterable[BookRun]:
    """Every variant of :data:`skillpaper.book.sweep_grids.SWEEPS`, as
    :func:`skillpaper.runs.sweep.sweep` requests it (base :class:`PaperConfig`); the Discussion's
    sweep is made of sensitivity variants."""
    from skillpaper.runs.sweep import expand_grid, variant_label

    from .sweep_grids import SWEEPS

    for sw in SWEEPS.values():
        for changes in expand_grid(sw.grid):
            config = PaperConfig().replace(**changes)
            yield book_run("sweeps", f"{sw.name}: {variant_label(changes)}", config, sw.methods,
                           scale, seed)  # fmt: skip


@book_group("stress")
def _stress(scale: Scale, seed: int) -> Iterable[BookRun]:
    """The stress-test chapter's runs (:mod:`skillpaper.analysis.stress`), which the Discussion and
    the verdicts read too."""
    from skillpaper.analysis.stress import (
        GOAL_PLACEMENTS,
        LEARNERS4,
        NO_INTERRUPTION,
        ROOM_SIDES,
        size_config,
        size_scale,
    )

    base = PaperConfig()
    yield book_run("stress", "macro-actions", base, ("macro_actions",), scale, seed)
    yield book_run("stress", "options without interruption", base.replace(**NO_INTERRUPTION),
                   ("options",), scale, seed)  # fmt: skip
    for label, changes in GOAL_PLACEMENTS.items():
        if changes:  # the paper's goal is the shared run (and the macro-action run)
            yield book_run("stress", f"goal: {label}", base.replace(**changes), LEARNERS4,
                           scale, seed)  # fmt: skip
    yield book_run("stress", "eq. (1) squared", base.replace(feature_form="squared"),
                   ("proposed",), scale, seed)  # fmt: skip
    for side in ROOM_SIDES:
        if side != base.room_size:  # the paper's room is the shared run
            cfg = size_config(base.replace(**scale.config_changes()), side)
            yield book_run("stress", f"room side {side}", cfg, LEARNERS4,
                           size_scale(scale, cfg), seed)  # fmt: skip


@book_group("rival")
def _rival(scale: Scale, seed: int) -> Iterable[BookRun]:
    """Every reading of the macro-action rival at every goal placement
    (:func:`skillpaper.analysis.rival.variant_runs`; the default reading's runs are the stress
    chapter's)."""
    from skillpaper.analysis.rival import MACRO_VARIANTS
    from skillpaper.analysis.stress import GOAL_PLACEMENTS

    for vname, vchanges in MACRO_VARIANTS.items():
        if not vchanges:
            continue  # the default reading: the stress group's runs
        for pname, pchanges in GOAL_PLACEMENTS.items():
            cfg = PaperConfig().replace(**pchanges, **vchanges)
            yield book_run("rival", f"macro-actions {vname}: {pname}", cfg, ("macro_actions",),
                           scale, seed)  # fmt: skip


def _remedy_development(scale: Scale) -> list[BookRun]:
    """The development set's runs of every remedy (:func:`skillpaper.analysis.remedy.development_runs`;
    the paper's method and Q-learning there are the stress chapter's runs)."""
    from skillpaper.analysis.remedy import CANDIDATES, DEV_SEED
    from skillpaper.analysis.stress import GOAL_PLACEMENTS

    return [
        book_run("remedy", f"remedy {cname}: {pname}",
                 PaperConfig().replace(**pchanges, **cchanges), ("proposed",), scale, DEV_SEED)
        for pname, pchanges in GOAL_PLACEMENTS.items()
        for cname, cchanges in CANDIDATES.items()
    ]  # fmt: skip


def _remedy_pick(scale: Scale) -> str | None:
    """The remedy :func:`skillpaper.analysis.remedy.pick_remedy` picks on the development set, read
    from the cache only; None while any development run is not computed yet."""
    from skillpaper.analysis.remedy import CANDIDATES, DEV_SEED, development_table, pick_remedy
    from skillpaper.analysis.stress import GOAL_PLACEMENTS, LEARNERS4

    def means(config, methods, method):
        run = book_run("remedy", "", config, methods, scale, DEV_SEED)
        res = load_matching(run.path(), run.request)
        if res is None:
            raise LookupError
        return res.trial_means("steps")[res.index(method)]

    try:
        rows = {}
        for pname, pchanges in GOAL_PLACEMENTS.items():
            cfg = PaperConfig().replace(**pchanges)
            methods = METHODS if not pchanges else LEARNERS4
            row = {m: means(cfg, methods, m) for m in ("q_learning", "proposed")}
            for cname, cchanges in CANDIDATES.items():
                row[cname] = means(cfg.replace(**cchanges), ("proposed",), "proposed")
            rows[pname] = row
    except LookupError:
        return None
    return pick_remedy(development_table(rows))["pick"]


@book_group("remedy")
def _remedy(scale: Scale, seed: int) -> Iterable[BookRun]:
    """The remedy chapter's runs: the development set (every candidate at every placement,
    seed :data:`~skillpaper.analysis.remedy.DEV_SEED`), then the test set (seed
    :data:`~skillpaper.analysis.remedy.TEST_SEED`) of the one remedy picked on it. The test set is
    declared only once the development runs are in the cache, so it is computed after the
    pick and only for the pick (:func:`fill` computes in passes until nothing new is
    declared)."""
    from skillpaper.analysis.remedy import TEST_SEED, held_out_configs

    yield from _remedy_development(scale)
    pick = None if _WITHOUT_READS.get() else _remedy_pick(scale)
    if pick is None:
        return
    for name, (cfg, remedy_cfg) in held_out_configs(pick).items():
        yield book_run("remedy", f"test set {name}", cfg, ("q_learning", "proposed"), scale,
                       TEST_SEED)  # fmt: skip
        yield book_run("remedy", f"test set {name}: {pick}", remedy_cfg, ("proposed",), scale,
                       TEST_SEED)  # fmt: skip


@dataclass(frozen=True)
class BookTask:
    """A computation of a chapter that is not a protocol run and caches its own result:
    ``function(**kwargs)`` (``function`` named ``"module:name"``) writes ``path``
    (atomically); the page's own call then reads it. ``threads``: the keyword that takes the
    worker's thread count, if any."""

    group: str
    name: str
    function: str
    kwargs: tuple[tuple[str, object], ...]
    path: Path
    threads: str | None = None

    @property
    def filename(self) -> str:
        return self.path.name

    def call(self, threads: int = 1):
        import importlib

        module, name = self.function.split(":")
        kwargs = dict(self.kwargs)
        if self.threads:
            kwargs[self.threads] = threads
        return getattr(importlib.import_module(module), name)(**kwargs)


#: The groups of declared tasks: name -> function (scale, seed) -> iterable of BookTask.
TASK_GROUPS: dict[str, Callable[[Scale, int], Iterable[BookTask]]] = {}


def book_task_group(name: str):
    """Register a function ``(scale, seed) -> iterable of BookTask`` as the group ``name``."""

    def register(fn):
        if name in TASK_GROUPS:
            raise ValueError(f"book task group {name!r} is registered twice")
        TASK_GROUPS[name] = fn
        return fn

    return register


@book_task_group("rooms")
def _rooms(scale: Scale, seed: int) -> Iterable[BookTask]:
    """The four-rooms chapter's three long computations, as the page calls them
    (``rx.learning_curves(scale.name)``, ``rx.four_rooms_study(scale.name)``,
    ``rx.intra_option_run(scale.name)``)."""
    from skillpaper.analysis import rooms_example as rx

    if scale.name in rx.LEARNING_SCALES:
        _, path = rx.learning_curves_request(scale.name, seed)
        yield BookTask("rooms", "rooms: SMDP Q-learning curves",
                       "skillpaper.analysis.rooms_example:learning_curves",
                       (("scale", scale.name), ("seed", seed)), path)  # fmt: skip
    _, path = rx.four_rooms_study_request(scale.name, seed)
    yield BookTask("rooms", "rooms: four-rooms study", "skillpaper.analysis.rooms_example:four_rooms_study",
                   (("scale", scale.name), ("seed", seed)), path, threads="workers")  # fmt: skip
    if scale.name in rx.INTRA_STEPS:
        _, path = rx.intra_option_request(scale.name, seed)
        yield BookTask("rooms", "rooms: intra-option learning",
                       "skillpaper.analysis.rooms_example:intra_option_run",
                       (("scale", scale.name), ("seed", seed)), path)  # fmt: skip


@book_task_group("failure")
def _failure(scale: Scale, seed: int) -> Iterable[BookTask]:
    """The failure chapter's two diagnostic runs, as the verdicts and the page read them
    (:attr:`skillpaper.book.verdicts.runs.BookRuns.diagnostics`)."""
    from skillpaper.analysis.failure import diagnostic_configs, diagnostic_file

    for name, cfg in diagnostic_configs().items():
        yield BookTask("failure", f"failure: diagnostic run ({name})",
                       "skillpaper.analysis.failure:diagnostic_run",
                       (("config", cfg), ("scale", scale.name), ("seed", seed)),
                       diagnostic_file(cfg, scale.name, seed), threads="workers")  # fmt: skip


def declared_tasks(scale: Scale | str | None = None, seed: int = BOOK_SEED) -> list[BookTask]:
    """Every task the book declares at ``scale`` (default :func:`current_scale`)."""
    scale = _scale(scale)
    return [task for fn in TASK_GROUPS.values() for task in fn(scale, int(seed))]


def _scale(scale: Scale | str | None) -> Scale:
    return scale if isinstance(scale, Scale) else current_scale(scale)


def fill_tasks(scale: Scale | str | None, directory: Path | str) -> list[BookTask]:
    """The tasks :func:`fill` computes into ``directory``: every declared task when it is the
    cache directory itself (:func:`~skillpaper.runs.cache.cache_dir`), where the tasks write
    their files, else none."""
    same = Path(directory).resolve() == cache_dir().resolve()
    return declared_tasks(scale) if same else []


def declared(scale: Scale | str | None = None, seed: int = BOOK_SEED) -> list[BookRun]:
    """Every run the book needs at ``scale`` (default :func:`current_scale`), each once (a
    run declared twice keeps its first group and every name), in declaration order."""
    return list(_declared_cached(_scale(scale), int(seed)))


def declared_paths(scale: Scale | str | None = None, seed: int = BOOK_SEED) -> set[str]:
    """The cache file names of :func:`declared` (``run-<scale>-<key>.npz``)."""
    return {r.filename for r in declared(scale, seed)}


# --- strict mode -------------------------------------------------------------------------
def strict() -> bool:
    """Is strict mode on (``SKILLPAPER_BOOK_RUNS_STRICT=1``)?"""
    value = os.environ.get(STRICT_ENV, "").strip()
    if value not in ("", "0", "1"):
        raise ValueError(f"{STRICT_ENV}={value!r}: allowed are 1 (strict) and 0 or unset (off)")
    return value == "1"


def _describe(scale: Scale, request: dict) -> str:
    base = PaperConfig().replace(**scale.config_changes()).to_dict()
    changes = {k: v for k, v in request["config"].items() if base.get(k) != v}
    return (
        f"methods {tuple(request['methods'])}, config changes {changes or '{}'}, "
        f"{scale.name} scale ({request['trials']} trials x {request['experiments']} "
        f"experiments), seed {request['seed']}"
    )


def check_declared(scale: Scale, request: dict, path: Path) -> None:
    """In strict mode, refuse a run that is not declared or not yet computed (called by
    :func:`skillpaper.runs.cache.check_request` for every run requested); otherwise nothing."""
    if not strict():
        return
    path = Path(path)
    book_scale = SCALES.get(scale.name)
    if book_scale is None:
        raise UndeclaredRunError(
            f"{STRICT_ENV}=1: a run at scale {scale.name!r} was requested; the book's runs "
            f"are declared at the scales {tuple(SCALES)} ({_describe(scale, request)})"
        )
    name = path.name
    if (
        name not in _declared_without_reads(book_scale, BOOK_SEED)
        and name not in {task.filename for task in declared_tasks(book_scale, BOOK_SEED)}
        and name not in declared_paths(book_scale, BOOK_SEED)
    ):
        raise UndeclaredRunError(
            f"{STRICT_ENV}=1: a page asked for a run the book's list does not hold: "
            f"{_describe(scale, request)}. Declare it in skillpaper/book/book_runs.py (see its "
            "docstring, 'Adding a chapter's runs') so that it is computed before the pages."
        )
    if not path.exists():
        raise MissingRunError(
            f"{STRICT_ENV}=1: the declared run {path.name} ({_describe(scale, request)}) is "
            f"not in the cache {path.parent}; compute the book's runs first: "
            f"SKILLPAPER_SCALE={scale.name} python -m skillpaper.book"
        )


# --- the parallel sweep ------------------------------------------------------------------
def _cost_file(scale: Scale, directory: Path) -> Path:
    return directory / f"book-runs-cost-{scale.name}.json"


def _read_ledger(scale: Scale, directory: Path) -> dict:
    try:
        data = json.loads(_cost_file(scale, directory).read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def read_costs(scale: Scale | str | None = None, directory: Path | str | None = None) -> dict:
    """The measured cost of the runs computed by :func:`fill` at ``scale``: cache file
    name -> ``{"name", "group", "cpu_s", "wall_s", "threads"}`` (``{}`` without a record)."""
    directory = Path(directory if directory is not None else cache_dir())
    runs = _read_ledger(_scale(scale), directory).get("runs", {})
    return runs if isinstance(runs, dict) else {}


def read_last_fill(scale: Scale | str | None = None, directory: Path | str | None = None) -> dict:
    """The summary of the last :func:`fill` at ``scale`` that computed something: runs
    computed, workers, wall and CPU seconds, the load average before and after, the date
    (``{}`` without a record). A fill of several passes (:func:`fill`) has one record: their
    sums, and ``passes``."""
    directory = Path(directory if directory is not None else cache_dir())
    last = _read_ledger(_scale(scale), directory).get("last_fill", {})
    return last if isinstance(last, dict) else {}


def _write_ledger(scale: Scale, directory: Path, costs: dict, last_fill: dict) -> None:
    try:
        with atomic_write(_cost_file(scale, directory)) as tmp:
            data = {"runs": costs, "last_fill": last_fill}
            tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    except OSError:
        pass  # the record is a report, never a point of failure


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover - no load average on this platform
        return []


def _compute(config: dict, methods, trials, experiments, seed, threads):
    """The task of one run in a worker process: the results and the CPU seconds (every
    thread of the process) and wall seconds they took."""
    from skillpaper.runs.sweep import run_variant

    cpu, wall = time.process_time(), time.perf_counter()
    res = run_variant(config, methods, trials, experiments, seed, workers=threads)
    return res, time.process_time() - cpu, time.perf_counter() - wall


def _compute_task(task: BookTask, threads: int):
    """The task of one :class:`BookTask` in a worker process: nothing (the task writes its
    own cache file), and the CPU and wall seconds it took."""
    cpu, wall = time.process_time(), time.perf_counter()
    task.call(threads)
    return None, time.process_time() - cpu, time.perf_counter() - wall


@dataclass
class FillReport:
    """What :func:`fill` did: the declared runs, which it computed, the CPU seconds of those
    (summed over processes) and the wall seconds of the call."""

    runs: list[BookRun]
    computed: list[BookRun]
    cpu_s: float
    wall_s: float
    workers: int
    tasks: list[BookTask] = dataclasses.field(default_factory=list)

    def summary(self) -> str:
        busy = self.computed or self.tasks
        cores = self.cpu_s / self.wall_s if self.wall_s > 0 and busy else 0.0
        return (
            f"book runs: {len(self.runs)} declared, {len(self.runs) - len(self.computed)} in "
            f"the cache, {len(self.computed)} computed"
            + (f" (and {len(self.tasks)} tasks)" if self.tasks else "")
            + f" on {self.workers} workers in "
            f"{self.wall_s:.1f} s wall, {self.cpu_s:.1f} CPU s ({cores:.2f} cores)"
        )


def _estimator(runs_todo: list, costs: dict) -> Callable:
    """``estimate(item)``: the CPU seconds of a run or task, as measured before (the same file,
    or the same name under older code), else a guess from its size (a task never measured
    counts as the largest run, so it starts among the first)."""
    by_name = {v.get("name"): v for v in costs.values() if isinstance(v, dict)}
    runs_estimates = [run.size() * 1e-9 for run in runs_todo]

    def estimate(item) -> float:
        known = costs.get(item.filename) or by_name.get(item.name)  # same item, older code
        if known:
            return float(known["cpu_s"])
        if isinstance(item, BookTask):  # never measured: among the first
            return max(runs_estimates, default=1.0)
        return item.size() * 1e-9

    return estimate


def _submit(pool, item, threads: int):
    """Start the run or task ``item`` on ``threads`` threads in ``pool``."""
    if isinstance(item, BookTask):
        return pool.submit(_compute_task, item, threads)
    return pool.submit(_compute, item.config.to_dict(), item.methods, item.trials,
                       item.experiments, item.seed, threads)  # fmt: skip


def _cost(item, run_cpu: float, run_wall: float, threads: int) -> dict:
    """The ledger's entry of a computed run or task."""
    return {"name": item.name, "group": item.group, "cpu_s": round(run_cpu, 3),
            "wall_s": round(run_wall, 3), "threads": threads}  # fmt: skip


#: The numba cache directories (NUMBA_CACHE_DIR) that a pool of this process warmed.
_WARMED: set[str] = set()


def _warm_up(pool, workers: int, say, tally: dict) -> None:
    """With two workers or more, before any run: each of the first
    :data:`~skillpaper.runs.numba_cache.WARM_PARTS` workers compiles (or loads from numba's
    cache) one part of the kernels, and the runs start once every part is done, so that no
    kernel is compiled by two workers at once (with an empty cache each would compile every
    kernel it calls); the workers then load the other parts from the cache. Once a numba
    cache directory is warm, the later pools of this process (the next passes of
    :func:`fill`) skip the step."""
    where = os.environ.get("NUMBA_CACHE_DIR", "")
    if workers < 2 or where in _WARMED:
        return
    from skillpaper.runs.numba_cache import WARM_PARTS, warm

    wall = time.perf_counter()
    cpu = sum(f.result() for f in [pool.submit(warm, k) for k in range(WARM_PARTS)])
    tally["cpu"] += cpu
    _WARMED.add(where)
    say(f"  numba kernels warmed: {cpu:.1f} CPU s ({time.perf_counter() - wall:.1f} s wall)")


def _run_pool(todo, workers, estimate, directory, costs, say, tally: dict) -> None:
    """Compute ``todo`` (longest first) in ``workers`` processes; save each run as it arrives
    and record its cost in ``costs``. ``tally`` keeps, even when interrupted, the CPU seconds
    (``"cpu"``), the tasks done (``"tasks"``) and how many items were left (``"pending"``)."""
    import multiprocessing

    total = sum(estimate(r) for r in todo)
    pending = {}
    ctx = multiprocessing.get_context("spawn")  # no fork of a process with threads
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        try:
            _warm_up(pool, workers, say, tally)
            for item in todo:  # a run that would alone outlast the others' share: every thread
                threads = workers if estimate(item) > total / workers else 1
                pending[_submit(pool, item, threads)] = (item, threads)
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    item, threads = pending.pop(fut)
                    res, run_cpu, run_wall = fut.result()
                    if isinstance(item, BookTask):
                        tally["tasks"].append(item)
                    else:
                        save_or_warn(res, item.path(directory))
                    tally["cpu"] += run_cpu
                    costs[item.filename] = _cost(item, run_cpu, run_wall, threads)
                    say(f"  {item.name}: {run_cpu:.1f} CPU s ({run_wall:.1f} s wall)")
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
        finally:
            tally["pending"] = len(pending)


def _fill_once(
    scale: Scale | str | None = None,
    workers: int | None = None,
    directory: Path | str | None = None,
    runs: Sequence[BookRun] | None = None,
    progress: Callable[[str], None] | None = None,
    tasks: Sequence[BookTask] = (),
) -> FillReport:
    """Compute every run of ``runs`` (default :func:`declared` at ``scale``) that the cache
    does not hold, and every task of ``tasks`` whose file is missing, in ``workers``
    processes (default every core), the longest first; each run is saved as it arrives
    (atomically, as :func:`~skillpaper.runs.cache.cached_protocol` saves it; a task saves itself).

    A run takes one thread, except one that would alone outlast the others' share of the
    work, which takes every worker's thread (the engine's threads release the GIL)."""
    wall = time.perf_counter()
    scale = _scale(scale)
    workers = (os.cpu_count() or 1) if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r}: must be an int >= 1")
    directory = Path(directory if directory is not None else cache_dir())
    runs = declared(scale) if runs is None else list(runs)
    say = progress or (lambda msg: None)
    todo = [r for r in runs if load_matching(r.path(directory), r.request) is None]
    costs = read_costs(scale, directory)
    todo_tasks = [t for t in tasks if not t.path.exists()]
    estimate = _estimator(todo, costs)
    todo = sorted(todo + todo_tasks, key=estimate, reverse=True)  # longest processing time first
    tally = {"cpu": 0.0, "tasks": [], "pending": 0}
    load_before = _load()
    if todo:
        say(f"computing {len(todo) - len(todo_tasks)} of {len(runs)} book runs"
            + (f" and {len(todo_tasks)} of {len(tasks)} tasks" if todo_tasks else "")
            + f" on {workers} workers")  # fmt: skip
        try:
            _run_pool(todo, workers, estimate, directory, costs, say, tally)
        finally:
            last = read_last_fill(scale, directory)
            if tally["cpu"] > 0:
                last = {"computed": len(todo) - tally["pending"] - len(tally["tasks"]),
                        "tasks": len(tally["tasks"]), "declared": len(runs), "workers": workers,
                        "wall_s": round(time.perf_counter() - wall, 3),
                        "cpu_s": round(tally["cpu"], 3),
                        "load_before": load_before, "load_after": _load(),
                        "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}  # fmt: skip
            _write_ledger(scale, directory, costs, last)
    computed = [r for r in todo if not isinstance(r, BookTask)]
    return FillReport(
        runs, computed, tally["cpu"], time.perf_counter() - wall, workers, tally["tasks"]
    )


def fill(
    scale: Scale | str | None = None,
    workers: int | None = None,
    directory: Path | str | None = None,
    runs: Sequence[BookRun] | None = None,
    progress: Callable[[str], None] | None = None,
) -> FillReport:
    """Compute every declared run the cache does not hold (:func:`_fill_once`). With the
    default ``runs`` (:func:`declared`) it computes in passes: a group may declare runs only
    once others are computed (the remedy's test set, declared after the pick on the
    development set), so the list is read again after each pass that computed something.
    The record of the last fill (:func:`read_last_fill`) is then that of all its passes."""
    if runs is not None:
        return _fill_once(scale, workers, directory, runs, progress)
    scale = _scale(scale)
    directory = Path(directory if directory is not None else cache_dir())
    tasks = fill_tasks(scale, directory)
    reports, records = [], []
    for _ in range(4):
        _declared_cached.cache_clear()
        reports.append(_fill_once(scale, workers, directory, None, progress, tasks))
        tasks = []  # computed in the first pass
        if reports[-1].computed or reports[-1].tasks:  # the pass wrote its record
            records.append(read_last_fill(scale, directory))
        if not reports[-1].computed:
            break
    _declared_cached.cache_clear()
    if len(records) > 1:
        _write_ledger(scale, directory, read_costs(scale, directory), _merged(records))
    last = reports[-1]
    return FillReport(
        last.runs,
        [r for rep in reports for r in rep.computed],
        sum(rep.cpu_s for rep in reports),
        sum(rep.wall_s for rep in reports),
        last.workers,
        [t for rep in reports for t in rep.tasks],
    )


def _merged(records: list[dict]) -> dict:
    """One record of the last fill from those of its passes (oldest first): the runs and
    tasks computed, wall and CPU seconds summed; the load before the first pass and after the
    last; the last pass's date, workers and declared runs."""
    if not all(records):  # a record that could not be written or read: the last as it is
        return records[-1]
    first, last = records[0], records[-1]
    return {**last, "computed": sum(r.get("computed", 0) for r in records),
            "tasks": sum(r.get("tasks", 0) for r in records),
            "wall_s": round(sum(r.get("wall_s", 0.0) for r in records), 3),
            "cpu_s": round(sum(r.get("cpu_s", 0.0) for r in records), 3),
            "load_before": first.get("load_before"), "passes": len(records)}  # fmt: skip


# --- command line ------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m skillpaper.book",
        description="Compute every run the book needs (one parallel sweep), before the build.",
    )
    parser.add_argument("--workers", type=int, default=None, help="processes (default: cores)")
    parser.add_argument("--scale", choices=tuple(SCALES), default=None,
                        help="default: SKILLPAPER_SCALE, else paper")  # fmt: skip
    parser.add_argument("--list", action="store_true", help="list the runs, compute nothing")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers {args.workers}: must be >= 1")
    scale = current_scale(args.scale)
    if args.list:
        for run in declared(scale):
            print(f"{run.filename}  {run.group:7s} {' = '.join(run.names)}  {run.methods}")
        print(f"{len(declared(scale))} runs at the {scale.name} scale")
        for task in declared_tasks(scale):
            state = "cached" if task.path.exists() else "to compute"
            print(f"{task.filename}  {task.group:7s} {task.name}  ({state})")
        return 0
    report = fill(scale, args.workers, progress=lambda m: print(m, file=sys.stderr, flush=True))
    print(report.summary())
    return 0
