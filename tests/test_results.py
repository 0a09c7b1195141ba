"""The results container (skillpaper.runs.results): its shape, metrics and trial curves, the
tidy frame, and the file it is saved to and read back from (atomically, refusing others)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pandas as pd
import pytest
from conftest import fake_results

import skillpaper.runs.results as results_module
from skillpaper.engine.records import METRICS
from skillpaper.runs.results import RESULTS_FORMAT, Results


def small(seed=0) -> Results:
    """Three methods x 2 trials x 3 experiments x 4 episodes, every entry different."""
    rng = np.random.default_rng(seed)
    return fake_results(rng.integers(10, 200, (3, 2, 3, 4)), seed=seed)


def test_shape_properties_follow_the_arrays():
    r = small()
    assert (r.trials, r.experiments, r.episodes) == (2, 3, 4)
    assert r.index("options") == 1


def test_unknown_method_and_metric_are_refused_by_name():
    r = small()
    with pytest.raises(ValueError, match=r"method 'sarsa' is not in these results \('q_learn"):
        r.index("sarsa")
    with pytest.raises(ValueError, match=r"metric 'reward' is not one of \('steps', 'returns'"):
        r.metric("reward")
    assert r.metric("collisions") is r.collisions


def test_trial_curves_are_the_mean_over_experiments():
    r = small()
    curves = r.trial_curves("steps")
    assert curves.shape == (3, 2, 4) and curves.dtype == np.float64
    np.testing.assert_allclose(curves[2, 1], r.steps[2, 1].mean(axis=0))


def test_intrinsic_curves_ignore_experiments_without_a_skill_execution():
    intrinsic = np.full((3, 2, 3, 4), np.nan)
    intrinsic[2, 0, 0, :] = [1.0, 2.0, 3.0, 4.0]
    intrinsic[2, 0, 1, :2] = [3.0, 4.0]
    r = fake_results(np.full((3, 2, 3, 4), 20), intrinsic=intrinsic)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the all-NaN slices warn nothing
        curves = r.trial_curves("intrinsic")
    np.testing.assert_array_equal(curves[2, 0], [2.0, 3.0, 3.0, 4.0])
    assert np.isnan(curves[2, 1]).all() and np.isnan(curves[0]).all()


def test_to_frame_has_one_row_per_episode_in_array_order():
    r = small()
    df = r.to_frame()
    assert list(df.columns) == ["method", "trial", "experiment", "episode", *METRICS]
    assert len(df) == r.steps.size
    assert isinstance(df["method"].dtype, pd.CategoricalDtype)
    assert list(df["method"].cat.categories) == list(r.methods)
    row = df[(df.method == "proposed") & (df.trial == 1) & (df.experiment == 2) & (df.episode == 3)]
    assert row["steps"].item() == r.steps[2, 1, 2, 3]
    assert row["returns"].item() == r.returns[2, 1, 2, 3]
    assert df["trial"].dtype == np.int32 and df["steps"].dtype == np.int32


def test_save_load_round_trip_keeps_every_bit(tmp_path):
    r = small()
    r.meta = {"trials": 2, "note": "kept"}
    path = r.save(tmp_path / "run.npz")
    back = Results.load(path)
    assert back.equals(r) and back.seed == r.seed and back.methods == r.methods
    assert back.meta["note"] == "kept" and back.meta["provenance"]["recorded"] == "save"
    for name in METRICS:
        assert getattr(back, name).dtype == getattr(r, name).dtype, name
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]  # no temporary file left


def test_an_interrupted_save_leaves_nothing(tmp_path, monkeypatch):
    def fail(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(results_module.np, "savez", fail)
    with pytest.raises(KeyboardInterrupt):
        small().save(tmp_path / "run.npz")
    assert list(tmp_path.iterdir()) == []


def test_an_interrupted_save_keeps_the_old_file(tmp_path, monkeypatch):
    path = small(seed=1).save(tmp_path / "run.npz")
    monkeypatch.setattr(results_module.np, "savez", lambda *a, **k: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        small(seed=2).save(path)
    assert Results.load(path).seed == 1 and len(list(tmp_path.iterdir())) == 1


def test_load_refuses_another_format_naming_the_file(tmp_path):
    path = tmp_path / "other.npz"
    header = {"format": "someone-else-1", "config": {}, "methods": [], "seed": 0}
    np.savez(path, header=np.array(json.dumps(header)), steps=np.zeros(3))
    with pytest.raises(ValueError, match=rf"other.npz has format 'someone-else-1', expected "
                       rf"'{RESULTS_FORMAT}'"):  # fmt: skip
        Results.load(path)
    np.save(tmp_path / "plain.npy", np.zeros(3))
    with pytest.raises(ValueError, match="plain.npy is not a skillpaper results file"):
        Results.load(tmp_path / "plain.npy")
    with pytest.raises(OSError):
        Results.load(tmp_path / "missing.npz")


def test_load_refuses_a_config_the_settings_refuse(tmp_path):
    path = small().save(tmp_path / "run.npz")
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    header = json.loads(str(arrays.pop("header")))
    header["config"]["reward_rule"] = "bonus"
    np.savez(path, header=np.array(json.dumps(header)), **arrays)
    with pytest.raises(ValueError, match=r"run.npz: the header's config is refused: .*reward_rule"):
        Results.load(path)


def test_equals_sees_one_entry_and_treats_nan_as_equal():
    a, b = small(), small()
    assert a.equals(b)  # intrinsic is NaN throughout: NaN equals NaN here
    b.skill_M[1, 4] += 1e-12
    assert not a.equals(b)
    c = small()
    c.seed = 5
    assert not a.equals(c)
