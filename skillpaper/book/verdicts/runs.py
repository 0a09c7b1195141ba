"""The runs the book's verdicts and figures read, by name, each loaded once per build.

:class:`BookRuns` is the one place that loads a cached run for a page or a verdict: the
shared protocol run, the book's sweeps (:data:`skillpaper.book.sweep_grids.SWEEPS`) and the
stress-test runs (:mod:`skillpaper.analysis.stress`), all from the on-disk cache the chapters share
(:func:`skillpaper.runs.cache.cached_protocol`, :func:`skillpaper.runs.sweep.sweep`). A run is named
by a string (:meth:`BookRuns.run`):

- ``"base"``: the paper's three learners at the paper's settings;
- ``"macro"``: the trial's skills as macro-actions (SMDP Q-learning);
- ``"noint"``: the option framework without interruption;
- ``"squared"``: the proposed method with the quadratic form of eq. (1);
- ``"goal:<label>"``: the four learners with the goal of :data:`skillpaper.analysis.stress.GOAL_PLACEMENTS`
  ``<label>`` (``"goal:paper: corner (15,15)"`` is ``"base"`` with ``"macro"``);
- ``"size:<side>"``: the four learners in a room of ``<side>`` cells per side;
- ``"macro:strongest"``: the strongest reading of the macro-action rival
  (:func:`skillpaper.analysis.rival.strongest_variant`, chosen as the lowest mean over the default room
  and the ten goal placements) in the paper's room.

Beyond the named runs: :attr:`BookRuns.macro_variants` (every reading of the macro-action
rival at every placement, :func:`skillpaper.analysis.rival.variant_runs`), :attr:`BookRuns.diagnostics`
(the failure's diagnostic runs, :func:`skillpaper.analysis.failure.diagnostic_run`),
:attr:`BookRuns.development` and :meth:`BookRuns.held_out` (the remedy's development and
test sets, :mod:`skillpaper.analysis.remedy`).

:data:`RUN_NAMES` lists them, so that a declared list of the book's runs can be checked
against it.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

__all__ = ["BookRuns", "RoomsRuns", "RUN_NAMES", "mean_steps", "trial_means"]


def _names() -> tuple[str, ...]:
    from skillpaper.analysis.stress import GOAL_PLACEMENTS, ROOM_SIDES

    return (
        "base", "macro", "macro:strongest", "noint", "squared",
        *(f"goal:{label}" for label in GOAL_PLACEMENTS),
        *(f"size:{side}" for side in ROOM_SIDES),
    )  # fmt: skip


#: Every named run of :meth:`BookRuns.run`.
RUN_NAMES = _names()


def mean_steps(res, method: str = "proposed", last: int | None = None) -> float:
    """A method's mean steps per episode over trials, experiments and (the ``last``)
    episodes: the mean over trials of :meth:`Results.trial_means
    <skillpaper.runs.results.Results.trial_means>`."""
    return float(res.trial_means("steps", last)[res.index(method)].mean())


def trial_means(res, method: str) -> np.ndarray:
    """A method's mean steps per trial (over experiments and episodes), ``[trial]``:
    :meth:`Results.trial_means <skillpaper.runs.results.Results.trial_means>`."""
    return res.trial_means("steps")[res.index(method)]


class BookRuns:
    """The runs of one build (``scale``, ``seed``), each read from the cache once."""

    def __init__(self, scale=None, seed: int = 0):
        from skillpaper.runs.cache import cached_protocol
        from skillpaper.runs.scale import current_scale

        self.scale = current_scale(scale) if scale is None or isinstance(scale, str) else scale
        self.seed = seed
        self.results = cached_protocol(scale=self.scale, seed=seed)
        self.sweeps: dict = {}
        self._runs: dict = {"base": self.results}

    @property
    def config(self):
        return self.results.config

    def sweep(self, name: str):
        """The sweep ``name`` of :data:`skillpaper.book.sweep_grids.SWEEPS` (cached)."""
        from skillpaper.book.sweep_grids import SWEEPS
        from skillpaper.runs.sweep import sweep

        if name not in self.sweeps:
            sw = SWEEPS[name]
            self.sweeps[name] = sweep(
                grid=sw.grid, methods=sw.methods, scale=self.scale, seed=self.seed,
                progress=False,
            )  # fmt: skip
        return self.sweeps[name]

    def variant(self, sweep: str, **changes):
        """The run of sweep ``sweep`` with the settings ``changes``."""
        sw = self.sweep(sweep)
        return sw.results[sw.index(**changes)]

    def run(self, name: str):
        """The named run (see the module's docstring)."""
        if name not in RUN_NAMES:
            raise KeyError(f"no run named {name!r}; the runs are {RUN_NAMES}")
        if name not in self._runs:
            self._runs[name] = self._load(name)
        return self._runs[name]

    def _load(self, name: str):
        from skillpaper.analysis.stress import (
            GOAL_PLACEMENTS,
            LEARNERS4,
            NO_INTERRUPTION,
            size_config,
            size_scale,
        )
        from skillpaper.runs.cache import cached_protocol

        cfg, kw = self.config, dict(scale=self.scale, seed=self.seed)
        if name == "macro":
            return cached_protocol(methods=("macro_actions",), **kw)
        if name == "macro:strongest":
            from skillpaper.analysis.remedy import DEFAULT_ROOM

            return self.macro_variants[(self.strongest_variant, DEFAULT_ROOM)]
        if name == "noint":
            return cached_protocol(cfg.replace(**NO_INTERRUPTION), ("options",), **kw)
        if name == "squared":
            return cached_protocol(cfg.replace(feature_form="squared"), ("proposed",), **kw)
        kind, _, label = name.partition(":")
        if kind == "goal":
            changes = GOAL_PLACEMENTS[label]
            if not changes:
                return self.results
            return cached_protocol(cfg.replace(**changes), LEARNERS4, **kw)
        side = int(label)
        if side == cfg.room_size:
            return self.results
        big = size_config(cfg, side)
        return cached_protocol(big, LEARNERS4, size_scale(self.scale, big), seed=self.seed)

    @functools.cached_property
    def macro_variants(self) -> dict:
        """:func:`skillpaper.analysis.rival.variant_runs`: ``{(reading, placement): results}``."""
        from skillpaper.analysis.rival import variant_runs

        return variant_runs(self.scale, self.seed)

    @functools.cached_property
    def macro_variant_table(self) -> pd.DataFrame:
        """:func:`skillpaper.analysis.rival.variant_table` of :attr:`macro_variants`."""
        from skillpaper.analysis.rival import variant_table

        return variant_table(self.macro_variants)

    @functools.cached_property
    def strongest_variant(self) -> str:
        """:func:`skillpaper.analysis.rival.strongest_variant` of :attr:`macro_variant_table`."""
        from skillpaper.analysis.rival import strongest_variant

        return strongest_variant(self.macro_variant_table)

    @functools.cached_property
    def diagnostics(self) -> dict:
        """The failure's diagnostic runs at the goal (15,1) (:func:`skillpaper.analysis.failure.diagnostic_run`):
        ``{"paper": r_p as in the paper, "control": r_p = 0}``."""
        from skillpaper.analysis.failure import diagnostic_configs, diagnostic_run

        return {name: diagnostic_run(cfg, scale=self.scale, seed=self.seed)
                for name, cfg in diagnostic_configs().items()}  # fmt: skip

    @functools.cached_property
    def development(self) -> dict:
        """:func:`skillpaper.analysis.remedy.development_runs` (seed :data:`~skillpaper.analysis.remedy.DEV_SEED`)."""
        from skillpaper.analysis.remedy import development_runs

        return development_runs(self.scale)

    @functools.cache  # noqa: B019 (one BookRuns per build)
    def held_out(self, pick: str) -> dict:
        """:func:`skillpaper.analysis.remedy.held_out_runs` of the remedy ``pick`` (the test set)."""
        from skillpaper.analysis.remedy import held_out_runs

        return held_out_runs(pick, self.scale)

    def learner(self, name: str, method: str):
        """``(results, method)`` of ``method`` in run ``name``. The macro-actions of a goal
        placement (``"goal:<label>"``) are the strongest reading of the rival
        (:attr:`strongest_variant`) at that placement; in the room-size study (``"size:<side>"``)
        they are the package's default reading, the only one run in larger rooms (in the
        paper's room: the ``"macro"`` run)."""
        kind, _, label = name.partition(":")
        if method == "macro_actions" and kind == "goal":
            return self.macro_variants[(self.strongest_variant, label)], method
        res = self.run(name)
        if method not in res.methods and method == "macro_actions":
            return self.run("macro"), method
        return res, method

    @functools.cached_property
    def explore(self) -> pd.DataFrame:
        """:func:`skillpaper.analysis.exploration.exploration_table` of the shared run (its
        own visit tables: nothing is run again)."""
        from skillpaper.analysis.exploration import exploration_table

        return exploration_table(self.results)


class RoomsRuns:
    """The runs of the chapter "The options framework on its home ground" at ``scale``, each
    computed (or read from its cache) once: the value iterations of every reading
    (:func:`skillpaper.analysis.rooms_example.planning_claims`), the readings' margins, the SMDP
    Q-learning curves, the four-rooms study of the paper's methods and the intra-option
    learning run. The rooms entries of the registry read them.

    Attributes (each computed on first use, see ``_DERIVED``): ``readings`` and
    ``pinned`` (its pinned reading), ``margins`` (``readings_margins()``), ``curves``
    (``learning_curves``), ``claim4`` (``claim4_holds(curves)``), ``study``
    (``four_rooms_study``), ``orderings`` (``four_rooms_orderings(study)``), ``intra``
    (``intra_option_run``) and ``claim5`` (``claim5_holds(intra["errors"])``)."""

    def __init__(self, scale=None):
        from skillpaper.runs.scale import current_scale

        self.scale = current_scale(scale) if scale is None or isinstance(scale, str) else scale

    @functools.cached_property
    def readings(self) -> dict:
        """``{name: planning_claims(reading)}`` for every reading of :data:`~skillpaper.analysis.rooms_example.READINGS`."""
        from skillpaper.analysis import rooms_example as rx

        return {name: rx.planning_claims(r) for name, r in rx.READINGS.items()}

    @property
    def pinned(self) -> dict:
        return self.readings["pinned"]

    #: The other runs, each an attribute computed on first use by a function of
    #: :mod:`skillpaper.analysis.rooms_example` (``rx``) from the runs before it:
    #: ``name: (function, its arguments as a function of the instance and rx)``.
    _DERIVED = {
        "margins": ("readings_margins", lambda self, rx: ()),
        "curves": ("learning_curves", lambda self, rx: (self.scale.name,)),
        "claim4": ("claim4_holds", lambda self, rx: (self.curves,)),
        "study": ("four_rooms_study", lambda self, rx: (self.scale.name,)),
        "orderings": ("four_rooms_orderings", lambda self, rx: (self.study,)),
        "intra": ("intra_option_run", lambda self, rx: (self.scale.name,)),
        "claim5": ("claim5_holds", lambda self, rx: (self.intra["errors"],)),
    }

    def __getattr__(self, name: str):
        """A run of ``_DERIVED``, computed on first use and kept on the instance."""
        if name not in RoomsRuns._DERIVED:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        from skillpaper.analysis import rooms_example as rx

        function, args = RoomsRuns._DERIVED[name]
        value = getattr(rx, function)(*args(self, rx))
        setattr(self, name, value)
        return value

    def __dir__(self):
        return sorted({*super().__dir__(), *RoomsRuns._DERIVED})
