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


def test_warm_rejects_a_part_that_does_not_exist():
    for bad in (-1, numba_cache.WARM_PARTS, 1.0, True, "0"):
        with pytest.raises(ValueError, match="part="):
            numba_cache.warm(bad)


_SIGNATURES = """
import importlib, pkgutil
import skillpaper.engine as engine
from numba.core.registry import CPUDispatcher

def signatures():
    out = set()
    for info in pkgutil.iter_modules(engine.__path__):
        module = importlib.import_module(f"skillpaper.engine.{info.name}")
        for name, obj in vars(module).items():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == module.__name__:
                out |= {f"{module.__name__}.{name}{sig}" for sig in obj.signatures}
    return out
"""


def test_the_warm_parts_call_every_kernel_the_runs_call():
    """A process that warmed every part calls, from Python, no kernel with a signature the
    parts did not call when it runs every learner (with the proposed method's diagnostics),
    in the random-obstacle and the four-rooms layout, and SMDP Q-learning over the hallway
    options: so the book's workers only load what the warm-up compiled. (With a warm numba
    cache a process lists only the kernels it called from Python, not their callees: the
    warm-up calls each of those itself.)"""
    code = _SIGNATURES + (
        "import numpy as np\n"
        "from skillpaper.analysis.rooms_example import four_rooms_config\n"
        "from skillpaper.config import PaperConfig\n"
        "from skillpaper.engine.hallway_options import four_rooms_hallway_options\n"
        "from skillpaper.engine.protocol import LEARNERS, prepare_trial, run_experiment, stream\n"
        "from skillpaper.engine.smdp_q_learning import smdp_q_learning\n"
        "from skillpaper.runs import numba_cache\n"
        "from skillpaper.runs.protocol import run_protocol\n"
        "for part in range(numba_cache.WARM_PARTS):\n"
        "    numba_cache.warm(part)\n"
        "warmed = signatures()\n"
        "cfg = PaperConfig(episodes=2)\n"
        "run_protocol(cfg, methods=LEARNERS, trials=1, experiments=1, seed=3, workers=1)\n"
        "trial = prepare_trial(cfg, 3, 0)\n"
        "mask = np.ones(trial.room.blocked.shape, np.uint8)\n"
        "run_experiment('proposed', cfg, trial, 3, 0, diagnostics=mask)\n"
        "four = four_rooms_config('G2', 2 / 3, 2)\n"
        "trial = prepare_trial(four, 3, 0)\n"
        "for method in LEARNERS:\n"
        "    run_experiment(method, four, trial, 3, 0)\n"
        "smdp_q_learning(trial.room, four_rooms_hallway_options(2 / 3, 0.9), 2, 0.1, stream(3))\n"
        "print(len(warmed), sorted(signatures() - warmed))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    count, new = out.stdout.split(" ", 1)
    assert int(count) >= 10 and new.strip() == "[]", out.stdout
