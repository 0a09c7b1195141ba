"""A corrupted numba cache is a cache miss, not a crash.

The kernels are compiled with ``cache=True``: numba stores the machine code in index
(``.nbi``) and data (``.nbc``) files under ``NUMBA_CACHE_DIR`` (or ``__pycache__``). numba
unpickles them without guarding against a truncated or overwritten file, so a damaged file
would make every later run fail with ``UnpicklingError``. :func:`install` (run when this
module is imported, first thing in :mod:`skillpaper`) makes an unreadable index or data file count as absent: the
kernel is compiled again and the file overwritten, with one warning naming the directory
(deleting it clears the cache).
"""

from __future__ import annotations

import functools
import warnings

__all__ = ["install"]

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


def install() -> None:
    """Guard numba's cache reader (idempotent)."""
    from numba.core import caching

    cls = caching.IndexDataCacheFile
    if getattr(cls, "_skillpaper_guarded", False):
        return
    load_index, load_data = cls._load_index, cls._load_data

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

    cls._load_index = guarded_index
    cls._load_data = guarded_data
    cls._skillpaper_guarded = True


install()
