"""A corrupted numba cache is a cache miss, not a crash.

The kernels are compiled with ``cache=True``: numba stores the machine code in index
(``.nbi``) and data (``.nbc``) files under ``NUMBA_CACHE_DIR`` (or ``__pycache__``). numba
unpickles them without guarding against a truncated or overwritten file, so a damaged file
would make every later run fail with ``UnpicklingError``. :func:`install` (run when this
module is imported, first thing in :mod:`skillpaper`) makes an unreadable index or data file count as absent: the
kernel is compiled again and the file overwritten, with one warning naming the directory
(deleting it clears the cache).

It also makes the cache safe for processes that share it (the workers of ``pytest -n``, of
:func:`skillpaper.book.book_runs.fill`, the book's notebooks). numba writes each file atomically,
but a new entry is a read-modify-write of the function's index: two processes saving
different signatures of one function at the same moment both read the same index, both
number their data file ``.1``, and one keeps the other's index entry pointing at its own
machine code. :func:`install` holds an exclusive lock (``fcntl.flock`` on ``<index>.lock``
beside the index) around each save, so the index and the data files always agree.

Processes that start with an empty cache would each compile every kernel they call (about 40
CPU s): numba compiles a signature that another process is still compiling once more.
:func:`warm` splits the kernels into :data:`WARM_PARTS` parts of about equal compile time,
each compiled (or loaded) by tiny runs in one process, so that N processes warm the cache
in parallel before their real work, and then load the other parts from it
(:func:`skillpaper.book.book_runs.fill` does so before its sweep).
"""

from __future__ import annotations

import contextlib
import functools
import os
import warnings

__all__ = ["install", "warm", "WARM_PARTS"]

_WARNED: set[str] = set()


def _warn(path: str, exc: Exception) -> None:
    import os

    where = os.path.dirname(path)
    if where not in _WARNED:
        _WARNED.add(where)
        warnings.warn(
            f"numba cache file {os.path.basename(path)} is unreadable ({type(exc).__name__}: "
            f"{exc}); recompiling. Deleting {where} clears the numba cache.",
            RuntimeWarning,
            stacklevel=2,
        )


@contextlib.contextmanager
def _locked(index_path: str):
    """An exclusive lock on ``index_path + ".lock"`` (created if missing); no lock where
    the file system does not offer one (the save is then numba's own)."""
    try:
        import fcntl

        os.makedirs(os.path.dirname(index_path) or ".", exist_ok=True)
        fd = os.open(index_path + ".lock", os.O_RDWR | os.O_CREAT, 0o666)
    except (ImportError, OSError):
        yield
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        os.close(fd)  # closing the file releases the lock


def install() -> None:
    """Guard numba's cache reader and lock its writer (idempotent)."""
    from numba.core import caching

    cls = caching.IndexDataCacheFile
    if getattr(cls, "_skillpaper_guarded", False):
        return
    load_index, load_data, save = cls._load_index, cls._load_data, cls.save

    @functools.wraps(load_index)
    def guarded_index(self):
        try:
            return load_index(self)
        except OSError:
            raise
        except Exception as exc:  # truncated or foreign pickle: an empty index
            _warn(self._index_path, exc)
            return {}

    @functools.wraps(load_data)
    def guarded_data(self, name):
        try:
            return load_data(self, name)
        except OSError:
            raise
        except Exception as exc:  # numba's load() treats OSError as "no entry"
            _warn(self._data_path(name), exc)
            raise OSError(f"unreadable numba cache file {name}") from exc

    @functools.wraps(save)
    def locked_save(self, key, data):
        with _locked(self._index_path):  # read the index, number the file, write both
            return save(self, key, data)

    cls._load_index = guarded_index
    cls._load_data = guarded_data
    cls.save = locked_save
    cls._skillpaper_guarded = True


def _warm_proposed() -> None:
    """Rooms (BFS, sensor tables), skill acquisition (Q-learning, greedy policies,
    rollouts) and the proposed learner, with and without its diagnostics, from one trial of
    one skill and one episode."""
    import numpy as np

    from skillpaper.config import PaperConfig
    from skillpaper.engine.protocol import prepare_trial, run_experiment

    cfg = PaperConfig(episodes=1, n_skills=1)
    trial = prepare_trial(cfg, 0, 0)
    run_experiment("proposed", cfg, trial, 0, 0)
    mask = np.ones(trial.room.blocked.shape, dtype=np.uint8)
    run_experiment("proposed", cfg, trial, 0, 0, diagnostics=mask)


def _warm_rivals() -> None:
    """Eq. (1)'s invariant feature, the area options, the macro-actions, Q-learning, the
    four-rooms hallway options and SMDP Q-learning over them, one episode each."""
    import numpy as np

    from skillpaper.config import PaperConfig
    from skillpaper.engine.hallway_options import four_rooms_hallway_options
    from skillpaper.engine.invariant_feature import invariant_feature
    from skillpaper.engine.protocol import prepare_trial, run_experiment, stream
    from skillpaper.engine.smdp_q_learning import smdp_q_learning

    invariant_feature(np.random.default_rng(0).random((6, 2)))  # first: the proposed calls it
    cfg = PaperConfig(episodes=1, n_skills=0)  # area options and macro-actions without skills
    trial = prepare_trial(cfg, 0, 0)
    for method in ("options", "macro_actions"):
        run_experiment(method, cfg, trial, 0, 0)
    four = PaperConfig(layout="four_rooms", room_size=11, n_obstacles=0, start_x=1, start_y=11,
                       goal_x=9, goal_y=5, episodes=1)  # fmt: skip
    trial = prepare_trial(four, 0, 0, with_skills=False)
    run_experiment("options", four, trial, 0, 0)  # the hallway options
    smdp_q_learning(trial.room, four_rooms_hallway_options(1.0, 0.9), 1, 0.1, stream(0, 0))
    run_experiment("q_learning", cfg, prepare_trial(cfg, 0, 0, with_skills=False), 0, 0)


#: The parts of :func:`warm`, of about equal compile time (cold: about 25 CPU s each).
_PARTS = ((_warm_proposed,), (_warm_rivals,))

#: How many parts :func:`warm` splits the kernels into.
WARM_PARTS = len(_PARTS)


def warm(part: int) -> float:
    """Compile, or load from the cache, the kernels of part ``part`` (0 to
    :data:`WARM_PARTS` - 1) of the book's runs by running them on tiny inputs (nothing is
    returned or saved but numba's cache); returns the CPU seconds it took. The parts together
    call every kernel the protocol runs and the four-rooms example call, with the same
    argument types, so a process that warmed one part while others warmed the rest loads
    every kernel from the cache."""
    import time

    if isinstance(part, bool) or not isinstance(part, int) or not 0 <= part < WARM_PARTS:
        raise ValueError(f"part={part!r}: must be an int in [0, {WARM_PARTS - 1}]")
    cpu = time.process_time()
    for step in _PARTS[part]:
        step()
    return time.process_time() - cpu


install()
