"""skillpaper.runs.numba_cache: a corrupted numba cache is recompiled with one warning, and a
save into the cache holds an exclusive lock beside the function's index."""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys

import pytest
from numba.core import caching

from skillpaper.runs import numba_cache


def test_a_corrupted_numba_cache_is_recompiled(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    code = (
        "import numpy as np, skillpaper\n"
        "r = skillpaper.Room(size=5, obstacles=np.zeros((0, 2)))\n"
        "print(r.step(r.start_state, 1))\n"
    )
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    files = [p for p in (tmp_path / "numba").rglob("*") if p.suffix in (".nbi", ".nbc")]
    assert files
    for p in files:
        p.write_bytes(p.read_bytes()[:10])  # truncated
    again = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert again.returncode == 0 and again.stdout == first.stdout, again.stderr
    assert "numba cache file" in again.stderr and "Traceback" not in again.stderr
    third = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert third.returncode == 0 and "numba cache" not in third.stderr  # rewritten


def test_a_save_holds_an_exclusive_lock_beside_the_index(tmp_path):
    """Inside ``_locked`` another open file description cannot take the lock; after it, it can."""
    index = tmp_path / "sub" / "f.nbi"
    with numba_cache._locked(str(index)):
        lock = index.with_name("f.nbi.lock")
        assert lock.is_file()
        fd = os.open(lock, os.O_RDWR)
        try:
            with pytest.raises(BlockingIOError):
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        finally:
            os.close(fd)
    fd = os.open(lock, os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # released on leaving
    finally:
        os.close(fd)


def test_install_wraps_numbas_cache_file_once():
    """Installed on import, and idempotent: a second install does not wrap the wrappers."""
    cls = caching.IndexDataCacheFile
    before = (cls._load_index, cls._load_data, cls.save)
    numba_cache.install()
    assert cls._skillpaper_guarded is True
    assert (cls._load_index, cls._load_data, cls.save) == before
    assert not hasattr(cls.save.__wrapped__, "__wrapped__")  # numba's own save, wrapped once
