"""Results of the protocol of Sec. IV-B as files: Parquet, CSV and ``.npz``, written atomically.

:func:`export_results` writes the two tables the book's Data chapter offers for download and
``skillpaper reproduce`` writes beside its figures: every episode of every experiment
(:meth:`Results.to_frame <skillpaper.protocol.Results.to_frame>`, Parquet) and a trial's curve
per method, the mean of its experiments (:func:`trial_means_frame`, CSV). Every file is
written to a temporary file beside its target and renamed (:func:`atomic_write`), so an
interrupted write leaves no partial file behind.

Array conventions (as in :class:`skillpaper.protocol.Results`):
``results.steps[method, trial, experiment, episode]``;
``results.trial_curves(name)[method, trial, episode]``.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import numpy as np

from .protocol import Results, new_file_mode

__all__ = [
    "METRICS",
    "trial_means_frame",
    "export_results",
    "write_results",
    "atomic_write",
    "new_file_mode",
]

#: Metrics of :class:`~skillpaper.protocol.Results`, in column order.
METRICS = ("steps", "returns", "collisions", "intrinsic", "executions")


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


@contextlib.contextmanager
def atomic_write(path: Path):
    """Yield a temporary path beside ``path``; rename it to ``path`` only on success (with
    the mode of :func:`new_file_mode`), else remove it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, new_file_mode())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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
