"""Results of the protocol of Sec. IV-B as files: Parquet, CSV and ``.npz``, written atomically.

:func:`export_results` writes the two tables the book's Data chapter offers for download and
``skillpaper reproduce`` writes beside its figures: every episode of every experiment
(:meth:`Results.to_frame <skillpaper.results.Results.to_frame>`, Parquet) and a trial's curve
per method, the mean of its experiments (:func:`trial_means_frame`, CSV). Every file is
written to a temporary file beside its target and renamed
(:func:`skillpaper.results.atomic_write`), so an
interrupted write leaves no partial file behind.

Array conventions (as in :class:`skillpaper.results.Results`):
``results.steps[method, trial, experiment, episode]``;
``results.trial_curves(name)[method, trial, episode]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .results import METRICS as RESULT_METRICS
from .results import Results, atomic_write

__all__ = [
    "METRICS",
    "trial_means_frame",
    "export_results",
    "write_results",
]

#: Metrics of :class:`~skillpaper.results.Results`, in column order.
METRICS = RESULT_METRICS


def trial_means_frame(results: Results):
    """A trial's curve per method (the mean over its experiments, Sec. IV-B) as a tidy
    :class:`pandas.DataFrame`: one row per (method, trial, episode), columns ``method``,
    ``trial``, ``episode``, the five metrics (float64; ``intrinsic`` NaN where no skill was
    executed) and the trial's ``shortest_path``."""
    import pandas as pd

    m, t, e = len(results.methods), results.trials, results.episodes
    idx = np.indices((m, t, e)).reshape(3, -1)
    frame = pd.DataFrame(
        {
            "method": pd.Categorical.from_codes(idx[0], categories=list(results.methods)),
            "trial": idx[1].astype(np.int32),
            "episode": idx[2].astype(np.int32),
        }
    )
    for name in METRICS:
        frame[name] = results.trial_curves(name).reshape(-1)
    frame["shortest_path"] = np.asarray(results.shortest_path, dtype=np.int32)[idx[1]]
    return frame


def _write_parquet(results: Results, path: Path) -> None:
    with atomic_write(path) as tmp:
        results.to_frame().to_parquet(tmp, index=False)


def _write_csv(results: Results, path: Path) -> None:
    with atomic_write(path) as tmp:
        trial_means_frame(results).to_csv(tmp, index=False)


def export_results(results: Results, directory, stem: str = "results") -> dict[str, Path]:
    """Write ``results`` into ``directory``: ``<stem>.parquet`` (the tidy per-episode frame of
    :meth:`Results.to_frame`) and ``<stem>_trial_means.csv`` (:func:`trial_means_frame`).
    Each file is written atomically. Returns the paths by kind (``parquet``, ``csv``)."""
    directory = Path(directory)
    paths = {
        "parquet": directory / f"{stem}.parquet",
        "csv": directory / f"{stem}_trial_means.csv",
    }
    _write_parquet(results, paths["parquet"])
    _write_csv(results, paths["csv"])
    return paths


def write_results(results: Results, path) -> None:
    """Write ``results`` to one file, by suffix: ``.npz`` (:meth:`Results.save`),
    ``.parquet`` (per episode) or anything else as CSV (:func:`trial_means_frame`)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        results.save(path)
    elif suffix == ".parquet":
        _write_parquet(results, path)
    else:
        _write_csv(results, path)
