"""skillpaper.runs.export: every export (parquet, CSV, one file) carries the run's provenance
record and the data written, and read_provenance refuses a file that has none."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from skillpaper import PaperConfig, run_protocol
from skillpaper.runs.export import (
    PARQUET_PROVENANCE_KEY,
    export_results,
    read_provenance,
    trial_means_frame,
    write_results,
)


@pytest.fixture(scope="module")
def run():
    cfg = PaperConfig(episodes=6)
    return run_protocol(cfg, trials=2, experiments=1, seed=5, workers=1)


def test_exports_carry_the_runs_record(run, tmp_path):
    paths = export_results(run, tmp_path)
    record = run.meta["provenance"]
    assert read_provenance(paths["parquet"]) == record
    meta = pq.read_schema(paths["parquet"]).metadata
    assert json.loads(meta[PARQUET_PROVENANCE_KEY]) == record
    assert read_provenance(paths["csv"]) == record
    # the data read back are the data written, the comment lines aside
    pd.testing.assert_frame_equal(
        pd.read_parquet(paths["parquet"]), run.to_frame(), check_categorical=False
    )
    means = pd.read_csv(paths["csv"], comment="#")
    expected = trial_means_frame(run)
    assert list(means.columns) == list(expected.columns)
    np.testing.assert_allclose(means["steps"], expected["steps"])
    write_results(run, tmp_path / "one.parquet")
    assert read_provenance(tmp_path / "one.parquet") == record


def test_read_provenance_rejects_a_foreign_file(tmp_path):
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="provenance"):
        read_provenance(tmp_path / "x.csv")
    pd.DataFrame({"a": [1]}).to_parquet(tmp_path / "x.parquet")
    with pytest.raises(ValueError, match="skillpaper.runs.provenance"):
        read_provenance(tmp_path / "x.parquet")
