"""The on-disk cache of protocol runs (skillpaper.runs.cache): where it lives, its keys, the
one check a result must pass to stand for a request, and the cache as an accelerator that
never fails a run."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import fake_results

import skillpaper.runs.cache as cache
from skillpaper.config import PaperConfig
from skillpaper.engine import code_fingerprint
from skillpaper.runs.cache import (
    cache_dir,
    cache_key,
    cached_protocol,
    check_request,
    load_matching,
    refusal,
    run_request,
    save_or_warn,
)
from skillpaper.runs.provenance import VERSION
from skillpaper.runs.scale import Scale

TINY = Scale("tiny", 1, 1, 3)
METHODS = ("q_learning", "options", "proposed")


def stored(seed=0, config=None):
    """A well-formed result of 2 trials x 1 experiment x 4 episodes with its run's meta."""
    res = fake_results(
        np.full((3, 2, 1, 4), 40), config=config, seed=seed,
        meta={"code": code_fingerprint(), "version": VERSION},
    )  # fmt: skip
    return res, run_request(res.config, METHODS, 2, 1, seed)


def test_cache_dir_from_the_environment_or_the_repository(monkeypatch, tmp_path):
    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c"
    monkeypatch.delenv("SKILLPAPER_CACHE")
    assert cache_dir().name == ".skillpaper_cache"
    assert (cache_dir().parent / "pyproject.toml").exists()  # the repository's root


def test_the_key_depends_on_every_part_of_the_request():
    cfg = PaperConfig(episodes=4)
    key = cache_key(cfg, METHODS, 2, 1, 0)
    assert len(key) == 16 and int(key, 16) >= 0
    assert cache_key(PaperConfig(episodes=4), METHODS, 2, 1, 0) == key  # a new, equal config
    others = {
        cache_key(cfg.replace(beta=0.25), METHODS, 2, 1, 0),
        cache_key(cfg, METHODS[:2], 2, 1, 0),
        cache_key(cfg, METHODS, 3, 1, 0),
        cache_key(cfg, METHODS, 2, 2, 0),
        cache_key(cfg, METHODS, 2, 1, 1),
    }
    assert len(others) == 5 and key not in others


def test_a_bad_request_is_refused_before_any_lookup():
    with pytest.raises(ValueError, match="seed"):
        run_request(PaperConfig(), METHODS, 2, 1, -1)
    with pytest.raises(ValueError, match="sarsa"):
        cache_key(PaperConfig(), ("sarsa",), 2, 1, 0)
    with pytest.raises(ValueError, match="config must be a PaperConfig, got dict"):
        cached_protocol({}, scale=TINY)


def test_refusal_accepts_the_request_and_names_each_difference():
    res, req = stored()
    assert refusal(res, req) is None
    assert refusal("a string", req) == "is str, not Results"
    _, other_seed = stored(seed=4)
    assert refusal(res, other_seed) == "does not match its request: its seed=0 (asked 4)"
    _, other_cfg = stored(config=PaperConfig(beta=0.25))
    assert refusal(res, other_cfg) == "does not match its request: its config (beta=0.5)"
    res.meta["code"] = "another engine"
    assert "code='another engine'" in refusal(res, req)


def test_refusal_of_a_malformed_or_damaged_result():
    res, req = stored()
    res.steps = res.steps.astype(np.int64)
    assert refusal(res, req, "the result") == (
        "is malformed: steps has dtype int64, expected int32"
    )
    res, req = stored()
    res.steps[0, 0, 0, 0] = 0
    assert refusal(res, req).startswith("is malformed: steps[0, 0, 0, 0] = 0 is outside")
    res, req = stored()
    res.returns = list(res.returns)
    assert refusal(res, req) == "holds arrays that are not numpy arrays"


def test_load_matching_missing_stale_corrupt(tmp_path):
    res, req = stored()
    path = tmp_path / "run.npz"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_matching(path, req) is None  # missing: silently
    res.save(path)
    assert load_matching(path, req).equals(res)
    _, other = stored(seed=4)
    with pytest.warns(UserWarning, match=r"cached run run.npz does not match its request: its "
                      r"seed=0 \(asked 4\); recomputing"):  # fmt: skip
        assert load_matching(path, other) is None
    path.write_bytes(b"not a zip file")
    with pytest.warns(UserWarning, match=r"cached run run.npz is unreadable .*; recomputing"):
        assert load_matching(path, req) is None


def test_a_file_is_read_once_while_unchanged_and_again_when_rewritten(tmp_path, monkeypatch):
    from skillpaper.runs.results import Results

    reads = []
    load = Results.load.__func__
    monkeypatch.setattr(Results, "load", classmethod(lambda c, p: reads.append(p) or load(c, p)))
    res, req = stored()
    path = res.save(tmp_path / "run.npz")
    first, second = load_matching(path, req), load_matching(path, req)
    assert len(reads) == 1 and first.equals(res) and second.equals(res)
    assert first is not second and first.meta is not second.meta
    first.meta["from_cache"] = True
    assert "from_cache" not in second.meta  # each reader its own meta
    assert not any(getattr(second, n).flags.writeable for n in cache.ARRAY_DTYPES)
    with pytest.raises(ValueError, match="read-only"):
        second.steps[0, 0, 0, 0] = 1  # no reader can change another's arrays
    _, other = stored(seed=4)
    with pytest.warns(UserWarning, match="does not match its request"):
        assert load_matching(path, other) is None  # the request is compared on every read
    stored(seed=5)[0].save(path)  # rewritten (atomically: a new file)
    with pytest.warns(UserWarning, match=r"its seed=5 \(asked 0\)"):
        assert load_matching(path, req) is None  # the new file is read, not the one held
    assert len(reads) == 2 and load_matching(path, stored(seed=5)[1]).seed == 5
    assert len(reads) == 2
    path.write_bytes(b"damaged")
    with pytest.warns(UserWarning, match="is unreadable"):
        assert load_matching(path, req) is None


def test_the_read_memo_keeps_at_most_its_bytes(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "_READ", type(cache._READ)())
    res, req = stored()
    size = sum(getattr(res, n).nbytes for n in cache.ARRAY_DTYPES)
    monkeypatch.setattr(cache, "READ_MEMO_BYTES", 2 * size)
    for i in range(4):
        assert load_matching(res.save(tmp_path / f"run{i}.npz"), req) is not None
    assert [p.rsplit("/", 1)[-1] for p in cache._READ] == ["run2.npz", "run3.npz"]


def test_an_unusable_cache_warns_once_per_directory(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "_FAILED", set())
    res, req = stored()
    (tmp_path / "run.npz").mkdir()  # a directory where the file goes
    with pytest.warns(UserWarning, match=r"cannot be read \(a directory is where a cached run"):
        assert load_matching(tmp_path / "run.npz", req) is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the second time: no warning
        assert load_matching(tmp_path / "run.npz", req) is None
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.warns(UserWarning, match=r"cannot be written .* but not cached"):
        assert save_or_warn(res, blocker / "run.npz") is False


def test_strict_mode_calls_the_installed_check_and_never_passes_silently(monkeypatch, tmp_path):
    monkeypatch.setattr(cache, "_STRICT_CHECKS", [])
    monkeypatch.delenv(cache.STRICT_ENV, raising=False)
    check_request(TINY, {}, tmp_path / "x.npz")  # not strict: nothing
    monkeypatch.setenv(cache.STRICT_ENV, "1")
    with pytest.raises(RuntimeError, match=r"SKILLPAPER_BOOK_RUNS_STRICT is set but the book's "):
        check_request(TINY, {}, tmp_path / "x.npz")
    seen = []
    cache.install_strict_check(lambda *args: seen.append(args))
    cache.install_strict_check(lambda scale, req, path: seen.append((scale.name, path.name)))
    check_request(TINY, {"a": 1}, str(tmp_path / "x.npz"))
    assert seen == [("tiny", "x.npz")]  # installed again: replaced, called once
    monkeypatch.setenv(cache.STRICT_ENV, "0")
    check_request(TINY, {}, tmp_path / "x.npz")
    assert len(seen) == 1


def test_cached_protocol_computes_once_at_the_scales_episodes(tmp_path):
    first = cached_protocol(methods=("q_learning",), scale=TINY, directory=tmp_path, seed=2)
    assert not first.meta["from_cache"] and first.episodes == 3 and first.trials == 1
    (path,) = tmp_path.iterdir()
    assert path.name == f"run-tiny-{cache_key(first.config, ('q_learning',), 1, 1, 2)}.npz"
    again = cached_protocol(methods=("q_learning",), scale=TINY, directory=tmp_path, seed=2)
    assert again.meta["from_cache"] and again.equals(first)
