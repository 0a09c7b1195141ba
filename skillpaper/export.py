"""Results of the protocol of Sec. IV-B as files: Parquet, CSV and ``.npz``, written atomically.

:func:`export_results` writes the two tables the book's Data chapter offers for download and
``skillpaper reproduce`` writes beside its figures: every episode of every experiment
(:meth:`Results.to_frame <skillpaper.results.Results.to_frame>`, Parquet) and a trial's curve
per method, the mean of its experiments (:func:`trial_means_frame`, CSV). Every file is
written to a temporary file beside its target and renamed
(:func:`skillpaper.results.atomic_write`), so an
interrupted write leaves no partial file behind.

Every file records the provenance of its run (:mod:`skillpaper.provenance`: package version,
git commit and dirty flag, lock file hash, Python, numpy and numba versions, CPU, config hash
and seed), read back by :func:`read_provenance`: in a Parquet file as the schema metadata key
``skillpaper.provenance`` (JSON); in a CSV file as comment lines ``# key: value`` (the value
in JSON) before the header, so read it with ``pandas.read_csv(path, comment="#")``; in an
``.npz`` file in its header (:meth:`Results.save <skillpaper.results.Results.save>`).

Array conventions (as in :class:`skillpaper.results.Results`):
``results.steps[method, trial, experiment, episode]``;
``results.trial_curves(name)[method, trial, episode]``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .provenance import provenance_of
from .results import METRICS as RESULT_METRICS
from .results import Results, atomic_write

__all__ = [
    "METRICS",
    "PARQUET_PROVENANCE_KEY",
    "trial_means_frame",
    "export_results",
    "write_results",
    "read_provenance",
]

#: The key of the provenance record in a Parquet file's schema metadata.
PARQUET_PROVENANCE_KEY = b"skillpaper.provenance"

#: The first comment line of a CSV file written by this module.
_CSV_BANNER = "# skillpaper results; provenance of the run (values in JSON):"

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
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(results.to_frame(), preserve_index=False)
    record = json.dumps(provenance_of(results, "export")).encode()
    table = table.replace_schema_metadata(
        {**(table.schema.metadata or {}), PARQUET_PROVENANCE_KEY: record}
    )
    with atomic_write(path) as tmp:
        pq.write_table(table, tmp)


def _write_csv(results: Results, path: Path) -> None:
    record = provenance_of(results, "export")
    with atomic_write(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as fh:
        fh.write(_CSV_BANNER + "\n")
        for key, value in record.items():
            fh.write(f"# {key}: {json.dumps(value)}\n")
        trial_means_frame(results).to_csv(fh, index=False)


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


def read_provenance(path) -> dict:
    """The provenance record stored in a file written by this module (or by
    :meth:`Results.save <skillpaper.results.Results.save>`): ``.parquet``, ``.npz`` or CSV.
    A file without one raises ``ValueError``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".parquet":
        import pyarrow.parquet as pq

        metadata = pq.read_schema(path).metadata or {}
        if PARQUET_PROVENANCE_KEY not in metadata:
            raise ValueError(f"{path} has no {PARQUET_PROVENANCE_KEY.decode()} metadata")
        return json.loads(metadata[PARQUET_PROVENANCE_KEY])
    if suffix == ".npz":
        record = Results.load(path).meta.get("provenance")
        if not isinstance(record, dict):
            raise ValueError(f"{path} records no provenance")
        return record
    record = {}
    with open(path, encoding="utf-8") as fh:
        if fh.readline().rstrip("\n") != _CSV_BANNER:
            raise ValueError(f"{path} does not start with the provenance of a skillpaper export")
        for line in fh:
            if not line.startswith("# "):
                break
            key, _, value = line[2:].rstrip("\n").partition(": ")
            record[key] = json.loads(value)
    return record
