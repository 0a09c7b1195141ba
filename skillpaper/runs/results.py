"""Results of a protocol run and how they are stored: :class:`Results` (arrays
``[method, trial, experiment, episode]`` and the visit tables, with :meth:`Results.save` /
:meth:`Results.load`)
and :func:`atomic_write`, the one way this package writes a file (results, exports, the
results cache): a temporary file beside the target, renamed over it only on success, so an
interrupted write leaves nothing half-written.

Nothing here decides a result's bits; the engine (:mod:`skillpaper.engine`) fills the arrays.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skillpaper.config import PaperConfig
from skillpaper.engine.records import METRICS, VISIT_DTYPES

from .files import atomic_write
from .validate import ARRAY_DTYPES

__all__ = ["METRICS", "TABLES", "Results"]

#: The format of a results file. 2: the visit tables ``visits`` and ``first_tried`` are
#: stored (a file of format 1 holds none, and is refused: a cached run is then recomputed).
RESULTS_FORMAT = "skillpaper-results-2"

#: The visit tables of a run (:class:`Results`), dtypes in
#: :data:`skillpaper.engine.records.VISIT_DTYPES`.
TABLES = tuple(VISIT_DTYPES)


@dataclass(eq=False)
class Results:
    """Per-episode results of a protocol run.

    Every metric array has shape ``[method, trial, experiment, episode]``:
        steps: int32, steps of the episode (Figs. 9-10).
        returns: float64, undiscounted extrinsic return.
        collisions: int32, collisions with walls or obstacles.
        intrinsic: float64, mean r_int per skill execution (Fig. 11); NaN where undefined.
        executions: int32, skill executions (proposed) / steps inside options (options).
    Per trial:
        shortest_path: int32 ``[trial]``, BFS shortest path of the test room.
        skill_lengths: int32 ``[trial, skill]``, T_Lambda; skill_M: float64, M_Lambda.
    Where the learners acted (the kernels' tables, :class:`~skillpaper.engine.records.EpisodeLog`;
    states are the flat cells of the test room, actions up, right, down, left):
        visits: int64 ``[method, trial, state, action]``, the primitive actions taken in
            each state, summed over the trial's experiments (add up to the trial's steps).
        first_tried: int32 ``[method, trial, experiment, state, action]``, the episode
            (1-based) in which the experiment first took the action in the state, 0 if
            never: the pairs tried in its first e episodes are ``1 <= first_tried <= e``
            (a run of e episodes is the first e episodes of a longer one, SPEC §8).
        A run of :func:`~skillpaper.runs.protocol.run_protocol` always has both (and only
        such results can be saved); results built for statistics alone may leave them
        None.
    """

    config: PaperConfig
    methods: tuple[str, ...]
    seed: int
    steps: np.ndarray
    returns: np.ndarray
    collisions: np.ndarray
    intrinsic: np.ndarray
    executions: np.ndarray
    shortest_path: np.ndarray
    skill_lengths: np.ndarray
    skill_M: np.ndarray
    meta: dict = field(default_factory=dict)
    visits: np.ndarray | None = None
    first_tried: np.ndarray | None = None

    # --- shape ----------------------------------------------------------------------
    @property
    def trials(self) -> int:
        return int(self.steps.shape[1])

    @property
    def experiments(self) -> int:
        return int(self.steps.shape[2])

    @property
    def episodes(self) -> int:
        return int(self.steps.shape[3])

    def index(self, method: str) -> int:
        """Position of ``method`` on the first axis."""
        if method not in self.methods:
            raise ValueError(f"method {method!r} is not in these results {self.methods}")
        return self.methods.index(method)

    def metric(self, name: str) -> np.ndarray:
        """The array of metric ``name`` (one of steps, returns, collisions, intrinsic,
        executions)."""
        if name not in METRICS:
            raise ValueError(f"metric {name!r} is not one of {METRICS}")
        return getattr(self, name)

    def tables(self) -> dict[str, np.ndarray]:
        """The visit tables ``{"visits": ..., "first_tried": ...}``; ``ValueError`` if these
        results hold none (built without a run, e.g. for statistics)."""
        missing = [name for name in TABLES if getattr(self, name) is None]
        if missing:
            raise ValueError(
                f"these results hold no {' or '.join(missing)}: only a protocol run "
                "(skillpaper.runs.protocol.run_protocol, or a cached one) records them"
            )
        return {name: getattr(self, name) for name in TABLES}

    def trial_curves(self, name: str = "steps") -> np.ndarray:
        """A trial's curve is the mean of its experiments (Sec. IV-B): shape
        ``[method, trial, episode]`` (NaN-aware for ``intrinsic``)."""
        arr = self.metric(name).astype(np.float64)
        if name == "intrinsic":
            # an (episode, trial) where no experiment executed a skill stays NaN
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # mean of an all-NaN slice
                return np.nanmean(arr, axis=2)
        return arr.mean(axis=2)

    def trial_means(self, name: str = "steps", last: int | None = None) -> np.ndarray:
        """One number per method and trial, shape ``[method, trial]``: the mean of the trial's
        curve (:meth:`trial_curves`) over all its episodes, or over the last ``last`` (all if
        fewer). For ``"steps"`` this is the trial's mean steps, the paired unit of SPEC §8
        (:func:`skillpaper.analysis.stats.trial_statistic` ``"all"`` and ``"last50"``)."""
        curves = self.trial_curves(name)
        if last is not None:
            curves = curves[..., -int(last) :]
        return curves.mean(axis=-1)

    # --- tidy form --------------------------------------------------------------------
    def to_frame(self):
        """A tidy :class:`pandas.DataFrame`: one row per (method, trial, experiment, episode)
        with columns method, trial, experiment, episode, steps, returns, collisions,
        intrinsic, executions."""
        import pandas as pd

        m, t, x, e = self.steps.shape
        idx = np.indices((m, t, x, e)).reshape(4, -1)
        frame = pd.DataFrame(
            {
                "method": pd.Categorical.from_codes(idx[0], categories=list(self.methods)),
                "trial": idx[1].astype(np.int32),
                "experiment": idx[2].astype(np.int32),
                "episode": idx[3].astype(np.int32),
            }
        )
        for name in METRICS:
            frame[name] = self.metric(name).reshape(-1)
        return frame

    # --- persistence ------------------------------------------------------------------
    def save(self, path) -> Path:
        """Write to ``path`` (an uncompressed ``.npz``: the arrays plus a JSON header with the
        config, methods, seed, package version and the run's provenance,
        ``meta["provenance"]``, see :mod:`skillpaper.runs.provenance`; results without one get a
        record made now, marked ``"recorded": "save"``). Written atomically: a temporary file
        in the same directory, then renamed. Results without the visit tables (see
        :meth:`tables`) raise ``ValueError``: no file is written. Uncompressed because the
        book reads every run in each of its pages: deflate cost about 30 ms per MB to write
        and 7 to read, where a paper-scale book holds about 1 GB of arrays."""
        from .provenance import provenance_of

        path = Path(path)
        header = {
            "format": RESULTS_FORMAT,
            "config": self.config.to_dict(),
            "methods": list(self.methods),
            "seed": self.seed,
            "meta": {**self.meta, "provenance": provenance_of(self, "save")},
        }
        arrays = {name: self.metric(name) for name in METRICS}
        arrays.update(
            shortest_path=self.shortest_path, skill_lengths=self.skill_lengths,
            skill_M=self.skill_M, **self.tables(),
        )  # fmt: skip
        with atomic_write(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, header=np.array(json.dumps(header)), **arrays)
        return path

    @classmethod
    def load(cls, path) -> Results:
        """Read results written by :meth:`save`. A file that is not such a file (another
        format, truncated, empty, edited: a malformed header, missing or extra arrays, a
        wrong dtype or shape, see :func:`skillpaper.runs.validate.check_results`) raises
        ``ValueError`` naming the file, as do values no run produces (damage, see
        :func:`skillpaper.runs.validate.check_values`: steps outside [1, max_steps], non-finite
        returns, totals that do not add up) and a config the header holds that
        :class:`PaperConfig` refuses; a file that cannot be opened raises ``OSError``."""
        from .validate import check_header, check_results

        with open(Path(path), "rb") as fh:  # OSError (missing, unreadable) passes through
            try:
                header, arrays = _read_npz(fh, path)
                check_header(header, str(path))
                try:
                    config = PaperConfig.from_dict(header["config"])
                except ValueError as exc:
                    raise ValueError(f"{path}: the header's config is refused: {exc}") from None
                methods = tuple(header["methods"])
                meta = header.get("meta", {})
                check_results(config, methods, meta, arrays, str(path))
            except ValueError as exc:
                if str(path) in str(exc):
                    raise
                raise ValueError(f"{path}: {exc}") from exc  # every refusal names the file
            except Exception as exc:  # e.g. a truncated member: zlib.error, EOFError
                raise ValueError(
                    f"{path} is not a readable skillpaper results file: {exc}"
                ) from exc
        return cls(config=config, methods=methods, seed=int(header["seed"]), meta=meta, **arrays)

    def equals(self, other: Results) -> bool:
        """Bit-for-bit equality of every array, the config, methods and seed."""
        same = (
            self.config == other.config
            and self.methods == other.methods
            and self.seed == other.seed
        )
        return same and all(
            np.array_equal(getattr(self, n), getattr(other, n), equal_nan=True)
            for n in ARRAY_DTYPES
        )


def _read_npz(fh, path) -> tuple[dict, dict]:
    """The JSON header and the arrays of a results file open as ``fh``."""
    try:
        data = np.load(fh, allow_pickle=False)
    except Exception as exc:  # not .npy/.npz (e.g. pickled), truncated, empty
        raise ValueError(f"{path} is not a readable skillpaper results file: {exc}") from exc
    if not isinstance(data, np.lib.npyio.NpzFile):  # a plain .npy array
        raise ValueError(f"{path} is not a skillpaper results file")
    with data:
        if "header" not in data.files:
            raise ValueError(f"{path} is not a skillpaper results file (no header)")
        raw = data["header"]
        if raw.ndim != 0 or raw.dtype.kind != "U":
            raise ValueError(f"{path}: the header is not a JSON string")
        try:
            header = json.loads(str(raw))
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: the header is not valid JSON ({exc})") from exc
        if not isinstance(header, dict) or header.get("format") != RESULTS_FORMAT:
            found = header.get("format") if isinstance(header, dict) else None
            older = " (written before runs kept their visit counts)" * (
                found == "skillpaper-results-1"
            )
            raise ValueError(f"{path} has format {found!r}{older}, expected {RESULTS_FORMAT!r}")
        arrays = {k: data[k] for k in data.files if k != "header"}
    return header, arrays
