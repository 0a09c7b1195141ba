"""The verdict of a strict build, computed once and read by every page.

Eight chapters glue the book's verdict (:func:`skillpaper.book.verdicts.book.book_verdict`):
the scorecard, every registry entry and the shared numbers, computed from about 130 cached
runs (15 CPU s at the paper's scale). In the book's strict mode (``make book``, the notebook
run of ``make test``; :func:`skillpaper.book.book_runs.strict`), where every run a page reads
is declared and computed before the pages execute, the first page to ask computes it and
stores it in the cache directory; the others read it. Outside strict mode it is always
computed, never stored or read.

The stored verdict is keyed (:func:`verdict_key`) by everything it is computed from:

- the source of the whole package, its ``.py`` files and the ``.md`` files that hold the
  verdicts' words (:func:`source_fingerprint`);
- the versions of the numerical packages (numpy, scipy, pandas, numba);
- the scale and the seed;
- every run and task file of the cache directory at that scale (name, size, inode and
  modification time; :func:`inputs`): a run recomputed or rewritten gives a new key.

A page that finds no stored verdict of its key takes the cache directory's lock
(:func:`fcntl.flock`; a second page waits for the first instead of computing the same
verdict beside it), computes it and stores it (atomically) only if the key did not change
while it computed. A stored file that cannot be read is computed again and replaced.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import pickle
from collections.abc import Callable
from pathlib import Path

__all__ = ["source_fingerprint", "inputs", "verdict_key", "verdict_path", "stored"]

PACKAGE = Path(__file__).resolve().parents[2]

#: The prefixes of the cache files a verdict reads: the protocol runs, the failure's
#: diagnostic runs and the four-rooms chapter's tasks.
INPUT_PREFIXES = ("run-{scale}-", "diag-{scale}-", "rooms-")

#: The packages whose version is part of the key.
NUMERICAL_PACKAGES = ("numpy", "scipy", "pandas", "numba")


@functools.cache
def source_fingerprint() -> str:
    """SHA-256 (hex, 16 chars) of every ``.py`` and ``.md`` file of the package, by path:
    the code that computes a verdict and the templates of its words. Read once per process:
    the verdict of a process is computed by the code it loaded."""
    digest = hashlib.sha256()
    files = sorted(p for p in PACKAGE.rglob("*") if p.suffix in (".py", ".md") and p.is_file())
    for path in files:
        digest.update(str(path.relative_to(PACKAGE)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def inputs(directory: Path, scale_name: str) -> list[tuple]:
    """``(name, size, inode, mtime_ns)`` of every file of ``directory`` a verdict at the
    scale ``scale_name`` may read (:data:`INPUT_PREFIXES`), by name."""
    prefixes = tuple(p.format(scale=scale_name) for p in INPUT_PREFIXES)
    out = []
    with os.scandir(directory) as entries:
        for entry in entries:
            if entry.name.startswith(prefixes) and entry.name.endswith(".npz"):
                st = entry.stat()
                out.append((entry.name, st.st_size, st.st_ino, st.st_mtime_ns))
    return sorted(out)


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in NUMERICAL_PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:  # pragma: no cover - every one is a dependency
            out[name] = None
    return out


def verdict_key(directory: Path, scale_name: str, seed: int) -> str:
    """SHA-256 (hex, 16 chars) of what a verdict is computed from (see the module's
    docstring)."""
    request = {
        "source": source_fingerprint(),
        "versions": _versions(),
        "scale": scale_name,
        "seed": int(seed),
        "inputs": inputs(directory, scale_name),
    }
    return hashlib.sha256(json.dumps(request, sort_keys=True).encode()).hexdigest()[:16]


def verdict_path(directory: Path, scale_name: str, key: str) -> Path:
    """The stored verdict's file: ``verdict-<scale>-<key>.pkl`` in ``directory``."""
    return Path(directory) / f"verdict-{scale_name}-{key}.pkl"


def _read(path: Path) -> dict | None:
    try:
        with open(path, "rb") as fh:
            held = pickle.load(fh)
    except FileNotFoundError:
        return None
    except Exception:  # noqa: BLE001 - damaged or foreign: computed again and replaced
        return None
    return held if isinstance(held, dict) and held.get("format") == FORMAT else None


#: The stored dict's format tag.
FORMAT = "skillpaper-verdict-1"


@contextlib.contextmanager
def _locked(directory: Path):
    """The cache directory's advisory lock (the pages of one build, one at a time)."""
    import fcntl

    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # no directory to lock: the verdict is computed (and not stored)
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def stored(directory: Path, scale_name: str, seed: int, compute: Callable[[], dict]) -> dict:
    """The verdict's parts (``compute()``, a dict of picklable values) at ``scale_name`` and
    ``seed``, from the stored file of its key if there is one, else computed under the
    cache directory's lock and stored if the key did not change meanwhile."""
    from skillpaper.runs.files import atomic_write

    directory = Path(directory)
    if not directory.is_dir():  # no cache: nothing to read or store
        return compute()
    path = verdict_path(directory, scale_name, verdict_key(directory, scale_name, seed))
    held = _read(path)
    if held is not None:
        return held["parts"]
    with _locked(directory):
        held = _read(path)  # stored by the page that held the lock before
        if held is not None:
            return held["parts"]
        parts = compute()
        if verdict_path(directory, scale_name, verdict_key(directory, scale_name, seed)) == path:
            try:
                with atomic_write(path) as tmp:
                    tmp.write_bytes(pickle.dumps({"format": FORMAT, "parts": parts}))
                for old in directory.glob(f"verdict-{scale_name}-*.pkl"):
                    if old != path:  # of older code or older runs
                        old.unlink(missing_ok=True)
            except OSError:
                pass  # the store is an accelerator, never a point of failure
    return parts
