"""On-disk cache of protocol runs shared by the book's chapters (and the sweep runner).

A run is keyed by everything that determines its bits: the config, the methods, the numbers
of trials and experiments, the seed, the package version and a fingerprint of the engine's
source code (:func:`skillpaper.engine.code_fingerprint`). The key is a SHA-256 of a
canonical JSON of those; the file name carries it. A file is written atomically (temporary
file + rename, see :meth:`Results.save`), so an interrupted run leaves nothing behind; on
read the stored header is compared with the request, and a file that does not match (stale,
foreign or corrupt) is never silently reused: it is recomputed and replaced.

Every result that stands for a request passes one check, :func:`refusal`: a file read from
the cache, and a result that comes back from an executor (:func:`skillpaper.runs.sweep.sweep`). It
must be a :class:`Results` of exactly the request (config, methods, trials, experiments, seed,
package version, engine fingerprint), well formed and holding only values the engine can
produce (:func:`skillpaper.runs.validate.check_values`). Anything else is warned about once and
recomputed. The request itself is checked first (:func:`run_request`, the checks of
:func:`~skillpaper.runs.protocol.run_protocol`), so a bad argument is refused whether or not
a matching file exists.

The cache is an accelerator, never a point of failure: a directory that cannot be read or
written (a name too long, no permission, a directory where a file should be, a full disk)
gives one warning per directory, and the run is computed and returned.

The directory is ``SKILLPAPER_CACHE`` if set, else ``.skillpaper_cache`` at the repository
root (found from this file), else in the current directory.
"""

from __future__ import annotations

import copy
import dataclasses
import errno
import hashlib
import json
import os
import warnings
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from skillpaper.config import PaperConfig
from skillpaper.engine import code_fingerprint
from skillpaper.engine.protocol import METHODS, check_run
from skillpaper.runs.protocol import run_protocol

from .provenance import VERSION, repository_root
from .results import Results
from .scale import Scale, current_scale
from .validate import ARRAY_DTYPES, check_results

__all__ = [
    "cache_dir",
    "cache_key",
    "cache_path",
    "at_scale",
    "cached_protocol",
    "check_request",
    "install_strict_check",
    "load_matching",
    "mismatch",
    "refusal",
    "run_request",
]


def cache_dir() -> Path:
    """Where cached runs live."""
    env = os.environ.get("SKILLPAPER_CACHE")
    if env:
        return Path(env)
    root = repository_root()
    if root is not None:
        return root / ".skillpaper_cache"
    return Path.cwd() / ".skillpaper_cache"


def run_request(config, methods, trials, experiments, seed, workers=None) -> dict:
    """The request of a protocol run: its arguments checked and normalised by
    :func:`~skillpaper.engine.protocol.check_run` (so a bad ``seed``, ``trials``,
    ``experiments``, ``workers`` or method raises ``ValueError`` before any cache lookup),
    as the plain data that keys the cache (:func:`cache_key`)."""

    config, methods, trials, experiments, seed, _ = check_run(
        config, methods, trials, experiments, seed, workers
    )
    return {
        "code": code_fingerprint(),
        "config": config.to_dict(),
        "methods": list(methods),
        "trials": trials,
        "experiments": experiments,
        "seed": seed,
        "version": VERSION,
    }


def cache_key(config, methods, trials, experiments, seed) -> str:
    """SHA-256 (hex, 16 chars) of the canonical JSON of a run request (:func:`run_request`)."""
    return _key_of(run_request(config, methods, trials, experiments, seed))


def _key_of(request: dict) -> str:
    return hashlib.sha256(json.dumps(request, sort_keys=True).encode()).hexdigest()[:16]


def at_scale(config, scale, trials=None, experiments=None):
    """``(config, scale, trials, experiments)`` of a run at ``scale`` (a :class:`Scale`, a
    name or None for :func:`current_scale`): the config with the scale's episodes, and the
    scale's trials and experiments where they are not given. The one reading of a scale of
    the cached runs (:func:`cached_protocol`, :func:`skillpaper.runs.sweep.sweep`, the
    diagnostics run of :mod:`skillpaper.analysis.failure`)."""
    scale = scale if isinstance(scale, Scale) else current_scale(scale, "scale")
    if config is not None:
        config = config.replace(**scale.config_changes())
    trials = scale.trials if trials is None else trials
    experiments = scale.experiments if experiments is None else experiments
    return config, scale, trials, experiments


def cache_path(directory: Path | str, scale: Scale, request: dict) -> Path:
    """The file of ``request`` (:func:`run_request`) at ``scale`` in the cache ``directory``:
    ``run-<scale>-<key>.npz``, the key :func:`cache_key` of the request."""
    return Path(directory) / f"run-{scale.name}-{_key_of(request)}.npz"


def refusal(res, request: dict, where: str = "the result") -> str | None:
    """Why ``res`` cannot stand for ``request`` (:func:`run_request`), or ``None`` if it can:
    it must be a :class:`Results`, well formed with values the engine can produce
    (:func:`skillpaper.runs.validate.check_results`, :func:`~skillpaper.runs.validate.check_values`),
    and of exactly the request (config, methods, trials, experiments, seed, package version
    and engine fingerprint). The one check of every result a cache or an executor gives
    (a file read by :meth:`Results.load` has passed the first part there, and is held to
    the second, :func:`mismatch`)."""

    if not isinstance(res, Results):
        return f"is {type(res).__name__}, not Results"
    try:
        arrays = {name: getattr(res, name) for name in ARRAY_DTYPES}
        if not all(isinstance(a, np.ndarray) for a in arrays.values()):
            return "holds arrays that are not numpy arrays"
        if not isinstance(res.config, PaperConfig) or not isinstance(res.meta, dict):
            return "has no PaperConfig or no meta dict"
        check_results(res.config, tuple(res.methods), res.meta, arrays, where)
    except Exception as exc:  # noqa: BLE001 - any malformation is a refusal
        return "is malformed: " + str(exc).removeprefix(f"{where}: ")
    return mismatch(res, request)


def mismatch(res: Results, request: dict) -> str | None:
    """How the well-formed ``res`` differs from ``request`` (config, methods, trials,
    experiments, seed, package version, engine fingerprint), or ``None``: the second part of
    :func:`refusal`."""
    got = {
        "code": res.meta.get("code"),
        "config": res.config.to_dict(),
        "methods": list(res.methods),
        "trials": res.trials,
        "experiments": res.experiments,
        "seed": res.seed,
        "version": res.meta.get("version"),
    }
    differ = [k for k in request if got.get(k) != request[k]]
    if not differ:
        return None
    if "config" in differ:
        fields = [
            f"{k}={v!r}" for k, v in (got["config"] or {}).items() if request["config"].get(k) != v
        ]
        differ[differ.index("config")] = "config (" + ", ".join(fields) + ")"
    return "does not match its request: its " + ", ".join(
        d if d.startswith("config") else f"{d}={got[d]!r} (asked {request[d]!r})" for d in differ
    )


#: Cache directories whose failure was already reported (a warning once per directory).
_FAILED: set[str] = set()


def _cache_failed(path: Path, exc: OSError, doing: str) -> None:
    """Warn once per directory that the cache at ``path`` cannot be used."""
    where = str(path.parent)
    if where in _FAILED:
        return
    _FAILED.add(where)
    after = "" if doing == "written" else " (and not cached if it cannot be written either)"
    warnings.warn(
        f"the cache {where} cannot be {doing} ({exc.strerror or exc}); the run is computed "
        f"and returned{after}" + (" but not cached" if doing == "written" else ""),
        stacklevel=4,
    )


#: The runs :func:`load_matching` read in this process: resolved path -> (the file's
#: signature, the results as read). A page reads the same run in several places (the
#: verdicts read 126 files 198 times), and a file is read and checked once while it is
#: unchanged; its arrays are read-only, so no reader can change another's copy.
_READ: OrderedDict[str, tuple[tuple, Results]] = OrderedDict()

#: At most this many bytes of arrays are kept in :data:`_READ` (least recently read dropped).
READ_MEMO_BYTES = 3 * 2**30


def _signature(path: Path) -> tuple:
    """What identifies the content of ``path`` as long as it is not rewritten: an atomic
    rewrite (:meth:`Results.save`) gives a new inode, an edit a new size or time."""
    st = path.stat()
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def _nbytes(res: Results) -> int:
    return sum(getattr(res, name).nbytes for name in ARRAY_DTYPES)


def _read(path: Path) -> Results:
    """:meth:`Results.load` of ``path`` (its checks included), once while the file is
    unchanged (:data:`_READ`): a copy that shares the read-only arrays, with its own meta."""
    key, sig = str(path.resolve()), _signature(path)
    held = _READ.get(key)
    if held is None or held[0] != sig:
        res = Results.load(path)  # checks structure and values (skillpaper.runs.validate)
        for name in ARRAY_DTYPES:
            getattr(res, name).flags.writeable = False
        _READ[key] = held = (sig, res)
        total = sum(_nbytes(r) for _, r in _READ.values())
        while total > READ_MEMO_BYTES and len(_READ) > 1:
            total -= _nbytes(_READ.popitem(last=False)[1][1])
    _READ.move_to_end(key)
    return dataclasses.replace(held[1], meta=copy.deepcopy(held[1].meta))


def load_matching(path: Path, request: dict) -> Results | None:
    """The run stored at ``path`` if it passes :func:`refusal` for ``request``, else None:
    a missing file silently; a corrupt, damaged, foreign or stale one with a warning (it is
    then recomputed and overwritten); a cache that cannot be read (a name too long, no
    permission, a directory in the file's place) with one warning per directory. Never
    reuses a file that does not match, never raises for the cache's sake. A file is read
    and checked once per process while it is unchanged; its arrays are read-only."""
    path = Path(path)
    try:
        if not path.exists():
            return None
        if path.is_dir():
            raise IsADirectoryError(errno.EISDIR, "a directory is where a cached run goes")
        res = _read(path)
    except OSError as exc:
        _cache_failed(path, exc, "read")
        return None
    except Exception as exc:  # corrupt, damaged or foreign file: recompute, never reuse
        message = str(exc).replace(str(path), path.name)
        warnings.warn(
            f"cached run {path.name} is unreadable ({message}); recomputing", stacklevel=3
        )
        return None
    problem = mismatch(res, request)  # its structure and values were checked when read
    if problem is not None:
        warnings.warn(f"cached run {path.name} {problem}; recomputing", stacklevel=3)
        return None
    return res


#: The environment variable of the book's strict mode (:mod:`skillpaper.book.book_runs`).
STRICT_ENV = "SKILLPAPER_BOOK_RUNS_STRICT"


#: The check of the book's strict mode, installed by the book layer
#: (:func:`skillpaper.book.book_runs.check_declared`, when :mod:`skillpaper.book` is
#: imported): the cache, a layer below, calls it without importing it.
_STRICT_CHECKS: list = []


def install_strict_check(check) -> None:
    """Install ``check(scale, request, path)``, called by :func:`check_request` in the book's
    strict mode (one check; installing it again replaces it)."""
    _STRICT_CHECKS[:] = [check]


def check_request(scale: Scale, request: dict, path: Path) -> None:
    """Called with every run requested from the cache (by :func:`cached_protocol` and
    :func:`skillpaper.runs.sweep.sweep`) before it is read. In the book's strict mode
    (``SKILLPAPER_BOOK_RUNS_STRICT`` set, not ``0``) the run must be one of the book's
    declared runs, already computed (the installed check,
    :func:`skillpaper.book.book_runs.check_declared`, raises); otherwise nothing. Strict mode
    with no check installed is an error, never a silent pass."""
    if os.environ.get(STRICT_ENV, "").strip() not in ("", "0"):
        if not _STRICT_CHECKS:
            raise RuntimeError(
                f"{STRICT_ENV} is set but the book's declared-run check is not installed: "
                "import skillpaper.book (it installs skillpaper.book.book_runs.check_declared)"
            )
        _STRICT_CHECKS[0](scale, request, Path(path))


def save_or_warn(res: Results, path: Path) -> bool:
    """Store ``res`` at ``path`` in the cache; a failure (a read-only or full directory, a
    file where the directory should be, a name too long) warns once per directory and
    returns False: the cache is an accelerator, never a point of failure."""
    path = Path(path)
    try:
        res.save(path)
    except OSError as exc:
        _cache_failed(path, exc, "written")
        return False
    return True


def cached_protocol(
    config: PaperConfig | None = None,
    methods: Sequence[str] = METHODS,
    scale: Scale | str | None = None,
    seed: int = 0,
    trials: int | None = None,
    experiments: int | None = None,
    workers: int | None = None,
    directory: Path | None = None,
    progress: bool = False,
) -> Results:
    """:func:`run_protocol` at ``scale`` (default :func:`current_scale`), computed once.

    The scale sets the number of episodes (overriding ``config.episodes``) and, unless
    ``trials``/``experiments`` are given, the numbers of trials and experiments.
    ``results.meta["from_cache"]`` tells whether the run was read from disk;
    ``results.meta["elapsed_seconds"]`` is the wall time of the run that computed it."""
    config = PaperConfig() if config is None else config
    if not isinstance(config, PaperConfig):
        raise ValueError(f"config must be a PaperConfig, got {type(config).__name__}")
    config, scale, trials, experiments = at_scale(config, scale, trials, experiments)
    methods = tuple(methods)
    req = run_request(config, methods, trials, experiments, seed, workers)  # checked first
    path = cache_path(directory or cache_dir(), scale, req)
    check_request(scale, req, path)
    res = load_matching(path, req)
    if res is not None:
        res.meta["from_cache"] = True
        return res
    res = run_protocol(
        config,
        methods,
        trials=trials,
        experiments=experiments,
        seed=req["seed"],
        workers=workers,
        progress=progress,
    )
    save_or_warn(res, path)
    res.meta["from_cache"] = False
    return res
