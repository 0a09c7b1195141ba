"""Structural checks of stored results: what a file must hold before it is used.

:func:`check_results` is called by :meth:`Results.load <skillpaper.results.Results.load>`
(so the on-disk cache and the sweep use only entries that pass it): the header's keys and
types, the array names, every array's dtype and its shape ``[method, trial, experiment,
episode]`` against the header (the methods, ``config.episodes``, ``config.n_skills``), and
the types of the ``meta`` entries it knows. ``meta`` may hold further keys (provenance); they
are kept as they are. Anything else raises ``ValueError`` naming what is wrong.
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["check_header", "check_results", "ARRAY_DTYPES"]

#: Every array of a results file and its dtype.
ARRAY_DTYPES = {
    "steps": np.int32,
    "returns": np.float64,
    "collisions": np.int32,
    "intrinsic": np.float64,
    "executions": np.int32,
    "shortest_path": np.int32,
    "skill_lengths": np.int32,
    "skill_M": np.float64,
}

_METRIC_NAMES = ("steps", "returns", "collisions", "intrinsic", "executions")


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


#: Types of the ``meta`` entries written by :func:`~skillpaper.engine.protocol.run_protocol`
#: (checked when present; other keys are allowed).
META_TYPES = {
    "version": (lambda v: isinstance(v, str), "a string"),
    "code": (lambda v: isinstance(v, str), "a string"),
    "trials": (_is_int, "an integer"),
    "experiments": (_is_int, "an integer"),
    "workers": (_is_int, "an integer"),
    "elapsed_seconds": (_is_number, "a number"),
    "from_cache": (lambda v: isinstance(v, bool), "a boolean"),
}


def check_header(header, where: str) -> None:
    """Raise ``ValueError`` unless ``header`` has the keys and types of a results header."""
    from .engine.protocol import LEARNERS

    if not isinstance(header, dict):
        raise ValueError(f"{where}: the header is a {type(header).__name__}, not an object")
    missing = sorted({"config", "methods", "seed"} - set(header))
    if missing:
        raise ValueError(f"{where}: the header lacks {', '.join(missing)}")
    if not isinstance(header["config"], dict):
        raise ValueError(f"{where}: the header's config is not an object")
    methods = header["methods"]
    if (
        not isinstance(methods, list)
        or not methods
        or not all(isinstance(m, str) and m in LEARNERS for m in methods)
        or len(set(methods)) != len(methods)
    ):
        raise ValueError(
            f"{where}: the header's methods {methods!r} are not distinct names from {LEARNERS}"
        )
    if not _is_int(header["seed"]) or header["seed"] < 0:
        raise ValueError(f"{where}: the header's seed {header['seed']!r} is not an integer >= 0")
    meta = header.get("meta", {})
    if not isinstance(meta, dict):
        raise ValueError(f"{where}: the header's meta is a {type(meta).__name__}, not an object")
    for key, (ok, kind) in META_TYPES.items():
        if key in meta and not ok(meta[key]):
            raise ValueError(f"{where}: meta[{key!r}]={meta[key]!r} is not {kind}")


def check_results(config, methods, meta: dict, arrays: dict, where: str) -> None:
    """Raise ``ValueError`` unless ``arrays`` are exactly the arrays of a run of ``methods``
    under ``config`` (names, dtypes, shapes consistent with each other and the header)."""
    names = set(arrays)
    expected = set(ARRAY_DTYPES)
    if names != expected:
        parts = []
        if expected - names:
            parts.append(f"lacks {', '.join(sorted(expected - names))}")
        if names - expected:
            parts.append(f"has unexpected {', '.join(sorted(names - expected))}")
        raise ValueError(f"{where}: the file {' and '.join(parts)}")
    for name, dtype in ARRAY_DTYPES.items():
        if arrays[name].dtype != dtype:
            raise ValueError(
                f"{where}: {name} has dtype {arrays[name].dtype}, expected {np.dtype(dtype)}"
            )
    shape = arrays["steps"].shape
    if len(shape) != 4:
        raise ValueError(
            f"{where}: steps has shape {shape}, expected [method, trial, experiment, episode]"
        )
    m, trials, experiments, episodes = shape
    if m != len(methods):
        raise ValueError(f"{where}: steps has {m} methods, the header names {len(methods)}")
    if trials < 1 or experiments < 1:
        raise ValueError(f"{where}: steps has shape {shape}, with no trial or experiment")
    if episodes != config.episodes:
        raise ValueError(
            f"{where}: steps has {episodes} episodes, the config has episodes={config.episodes}"
        )
    for name in _METRIC_NAMES:
        if arrays[name].shape != shape:
            raise ValueError(f"{where}: {name} has shape {arrays[name].shape}, steps {shape}")
    if arrays["shortest_path"].shape != (trials,):
        raise ValueError(
            f"{where}: shortest_path has shape {arrays['shortest_path'].shape}, "
            f"expected ({trials},)"
        )
    n_sk = config.n_skills if any(mt != "q_learning" for mt in methods) else 0
    for name in ("skill_lengths", "skill_M"):
        if arrays[name].shape != (trials, n_sk):
            raise ValueError(
                f"{where}: {name} has shape {arrays[name].shape}, expected ({trials}, {n_sk})"
            )
    for key, value in (("trials", trials), ("experiments", experiments)):
        if key in meta and meta[key] != value:
            raise ValueError(f"{where}: meta[{key!r}]={meta[key]} but the arrays hold {value}")
