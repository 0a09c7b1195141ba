"""skillpaper.book.verdicts.verdict_store: the verdict of a strict build is computed once and
read by every page, keyed by the package's source, the numerical packages' versions, the
scale, the seed and every input file; a changed input, a damaged file or an input written
while computing is never read as the stored verdict."""

from __future__ import annotations

import pickle
import threading
import time

import skillpaper.book.verdicts.verdict_store as vs


def _run_file(directory, name="run-smoke-0001.npz", content=b"a run"):
    path = directory / name
    path.write_bytes(content)
    return path


def counting(parts=None):
    calls = []

    def compute():
        calls.append(1)
        return parts if parts is not None else {"card": [len(calls)]}

    return compute, calls


def test_computed_once_then_read_while_the_inputs_are_unchanged(tmp_path):
    _run_file(tmp_path)
    compute, calls = counting()
    assert vs.stored(tmp_path, "smoke", 0, compute) == {"card": [1]}
    assert vs.stored(tmp_path, "smoke", 0, compute) == {"card": [1]} and len(calls) == 1
    assert [p.name.split("-")[1] for p in tmp_path.glob("verdict-*.pkl")] == ["smoke"]
    assert vs.stored(tmp_path, "smoke", 1, compute) == {"card": [2]}  # another seed
    assert vs.stored(tmp_path, "paper", 0, compute) == {"card": [3]}  # another scale


def test_a_rewritten_or_new_input_gives_a_new_key_and_the_old_file_goes(tmp_path):
    run = _run_file(tmp_path)
    compute, calls = counting()
    vs.stored(tmp_path, "smoke", 0, compute)
    first = vs.verdict_key(tmp_path, "smoke", 0)
    run.write_bytes(b"another run, longer")  # recomputed: new size and time
    assert vs.verdict_key(tmp_path, "smoke", 0) != first
    assert vs.stored(tmp_path, "smoke", 0, compute) == {"card": [2]}
    assert len(list(tmp_path.glob("verdict-smoke-*.pkl"))) == 1  # the older one removed
    second = vs.verdict_key(tmp_path, "smoke", 0)
    _run_file(tmp_path, "diag-smoke-0002.npz")
    third = vs.verdict_key(tmp_path, "smoke", 0)
    _run_file(tmp_path, "rooms-intra-0003.npz")
    assert len({first, second, third, vs.verdict_key(tmp_path, "smoke", 0)}) == 4
    fourth = vs.verdict_key(tmp_path, "smoke", 0)
    _run_file(tmp_path, "run-paper-0004.npz")  # another scale's run: not an input
    _run_file(tmp_path, "book-runs-cost-smoke.json", b"{}")  # a report: not an input
    assert vs.verdict_key(tmp_path, "smoke", 0) == fourth


def test_the_key_holds_the_source_and_the_versions(tmp_path, monkeypatch):
    key = vs.verdict_key(tmp_path, "smoke", 0)
    monkeypatch.setattr(vs, "source_fingerprint", lambda: "0" * 16)
    assert vs.verdict_key(tmp_path, "smoke", 0) != key
    monkeypatch.undo()
    monkeypatch.setattr(vs, "_versions", lambda: {"numpy": "0.0"})
    assert vs.verdict_key(tmp_path, "smoke", 0) != key
    fp = vs.source_fingerprint()
    assert len(fp) == 16 and fp == vs.source_fingerprint.__wrapped__()


def test_a_damaged_or_foreign_file_is_computed_again_and_replaced(tmp_path):
    _run_file(tmp_path)
    compute, calls = counting()
    vs.stored(tmp_path, "smoke", 0, compute)
    path = vs.verdict_path(tmp_path, "smoke", vs.verdict_key(tmp_path, "smoke", 0))
    for damage in (b"not a pickle", pickle.dumps({"format": "other", "parts": {}}),
                   pickle.dumps(["a list"])):  # fmt: skip
        path.write_bytes(damage)
        assert vs.stored(tmp_path, "smoke", 0, compute) == {"card": [len(calls)]}
    assert len(calls) == 4 and vs.stored(tmp_path, "smoke", 0, compute) == {"card": [4]}


def test_an_input_written_while_computing_is_not_stored(tmp_path):
    _run_file(tmp_path)
    calls = []

    def compute():  # a page that computed a run it lacked while it computed
        calls.append(1)
        _run_file(tmp_path, f"run-smoke-new{len(calls)}.npz")
        return {"card": len(calls)}

    assert vs.stored(tmp_path, "smoke", 0, compute) == {"card": 1}
    assert list(tmp_path.glob("verdict-*.pkl")) == []
    assert vs.stored(tmp_path, "smoke", 0, compute) == {"card": 2}


def test_a_second_page_waits_for_the_first_instead_of_computing(tmp_path):
    _run_file(tmp_path)
    calls, started = [], threading.Event()

    def slow():
        calls.append(1)
        started.set()
        time.sleep(0.5)
        return {"card": "first"}

    first = threading.Thread(target=vs.stored, args=(tmp_path, "smoke", 0, slow))
    first.start()
    started.wait(5)
    assert vs.stored(tmp_path, "smoke", 0, slow) == {"card": "first"}  # waited, then read
    first.join()
    assert len(calls) == 1


def test_without_a_cache_directory_it_is_computed_and_not_stored(tmp_path):
    compute, calls = counting()
    missing = tmp_path / "missing"
    assert vs.stored(missing, "smoke", 0, compute) == {"card": [1]}
    assert vs.stored(missing, "smoke", 0, compute) == {"card": [2]} and not missing.exists()
    assert vs.verdict_path(tmp_path, "smoke", "k").name == "verdict-smoke-k.pkl"
