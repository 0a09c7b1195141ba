"""Why the proposed method fails when the skills do not fit the task (beyond the paper).

With the goal at (15,1) the paper's skills, acquired from (1,1) to (5,5), point up and to
the right, away from it; the stress chapter finds the method then far slower than
Q-learning. This module measures the mechanism from the engine's own runs: the proposed
kernel's diagnostics path (:func:`skillpaper.engine.proposed._proposed_recorded`, the same
run as the fast path, bit for bit, plus per-episode sums) gives, per window of episodes,

- the terms of the skill-value target of eq. (5) per update: r_int, R_Lambda (eq. (6)) and
  gamma^k max Q, and the share of r_int in it;
- the bias b = beta gamma^-(t_Lambda - 1) Q_Lambda of eq. (8) per step, the temperature tau
  and b / tau (the bias's weight in the soft-max);
- the share of steps that take the favoured action a_Lambda(t_Lambda);
- the share of steps taken in the 5 x 5 corner at the top right (:func:`corner_region`),
  where the up-and-right skills lead;
- the share of episodes that reach the destination;

and the same with r_p = 0 (no intrinsic reward), the control. The diagnostic runs are
cached on disk beside the protocol runs (:func:`diagnostic_run`).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from skillpaper.config import PaperConfig
from skillpaper.engine.proposed import DIAGNOSTICS
from skillpaper.runs.cache import at_scale, cache_dir, cache_path, check_request, run_request
from skillpaper.runs.scale import Scale

__all__ = [
    "FAILING_GOAL",
    "CORNER",
    "corner_region",
    "episode_windows",
    "diagnostic_configs",
    "diagnostic_file",
    "diagnostic_run",
    "mechanism_table",
    "mechanism_explains_failure",
    "control_recovers",
]

#: The placement whose failure is explained: the goal at (15,1), skills kept.
FAILING_GOAL = {"goal_x": 15, "goal_y": 1}
#: Side of the corner square whose occupancy is measured.
CORNER = 5

#: Window boundaries at the paper's 300 episodes (scaled for other numbers of episodes).
_WINDOWS_300 = (0, 10, 50, 100, 150, 200, 250, 300)


def corner_region(room, side: int = CORNER) -> np.ndarray:
    """uint8 mask over the flat states of ``room``: 1 on the free cells of the ``side`` x
    ``side`` square in the top-right corner (x, y > room.size - side)."""
    if not 1 <= side <= room.size:
        raise ValueError(f"side={side!r} must be in [1, {room.size}] (the room's side)")
    mask = np.zeros(room.blocked.size, dtype=np.uint8)
    for x in range(room.size - side + 1, room.size + 1):
        for y in range(room.size - side + 1, room.size + 1):
            s = room.state(x, y)
            mask[s] = 0 if room.blocked[s] else 1
    return mask


def episode_windows(episodes: int) -> list[tuple[int, int]]:
    """Windows ``[start, stop)`` of episodes: at 300 episodes 0-9, 10-49, 50-99, ...,
    250-299; for another number the boundaries scale with it (empty windows dropped)."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes!r} must be >= 1")
    cuts = sorted({round(b * episodes / 300) for b in _WINDOWS_300})
    return [(a, b) for a, b in zip(cuts, cuts[1:], strict=False) if b > a]


def _cache_path(request: dict, scale, directory) -> tuple[Path, str]:
    """The file of the diagnostics run of the protocol ``request`` (:func:`run_request`) and its
    key: the protocol run's key (config, scale, seed, version, engine source) with the columns
    of the diagnostics path, ``diag-<scale>-<key>.npz`` beside the protocol run's file."""
    run_file = cache_path(directory or cache_dir(), scale, request)
    base = run_file.stem.rsplit("-", 1)[1]  # the protocol run's key (cache_key)
    key = hashlib.sha256(json.dumps([base, "diagnostics", *DIAGNOSTICS]).encode()).hexdigest()[:16]
    return run_file.with_name(f"diag-{scale.name}-{key}.npz"), key


def diagnostic_configs() -> dict[str, PaperConfig]:
    """The configs of the failure's two diagnostic runs at the goal (15,1): ``"paper"``
    (r_p as in the paper) and ``"control"`` (r_p = 0), as the book reads them."""
    paper = PaperConfig().replace(**FAILING_GOAL)
    return {"paper": paper, "control": paper.replace(r_p=0.0)}


def diagnostic_file(config: PaperConfig | None = None, scale=None, seed: int = 0,
                    directory: Path | None = None) -> Path:  # fmt: skip
    """The cache file of ``diagnostic_run(config, scale, seed)`` (the book's parallel
    pre-computation, :mod:`skillpaper.book.book_runs`, asks whether it exists)."""
    return _diagnostic_request(config, scale, seed, None, None, directory)[3]


def _diagnostic_request(config, scale, seed, trials, experiments, directory):
    """``(config, scale, request, path, key)`` of a diagnostic run: ``config`` (default: the
    goal (15,1)) at ``scale``, its protocol request (checked) and its cache file."""
    config = PaperConfig().replace(**FAILING_GOAL) if config is None else config
    config, scale, trials, experiments = at_scale(config, scale, trials, experiments)
    request = run_request(config, ("proposed",), trials, experiments, seed)
    path, key = _cache_path(request, scale, directory)
    return config, scale, request, path, key


def diagnostic_run(
    config: PaperConfig | None = None,
    scale: Scale | str | None = None,
    seed: int = 0,
    *,
    trials: int | None = None,
    experiments: int | None = None,
    workers: int | None = None,
    directory: Path | None = None,
) -> dict:
    """The proposed method at ``config`` (default: the goal (15,1)) through the diagnostics
    path, ``trials`` x ``experiments`` of the scale: ``{"diag": float64[trial, experiment,
    episode, len(DIAGNOSTICS)], "steps": int32[trial, experiment, episode], "config":
    the config run (episodes of the scale), "seed": seed}``, cached on disk (key as
    :func:`skillpaper.runs.cache.cache_key`, checked by :func:`~skillpaper.runs.cache.run_request`,
    written atomically). The steps are those of the
    protocol run with the same settings and seed, bit for bit (a test checks it)."""
    from skillpaper.engine.protocol import prepare_trial, run_experiment

    config, scale, request, path, key = _diagnostic_request(  # the request checked first
        config, scale, seed, trials, experiments, directory
    )
    trials, experiments = request["trials"], request["experiments"]
    check_request(scale, request, path)  # the book's strict mode: a declared, computed run
    header = json.dumps({"key": key, "config": config.to_dict(), "seed": seed}, sort_keys=True)
    if path.exists():
        try:
            with np.load(path) as z:
                if str(z["header"]) == header:
                    return {"diag": z["diag"], "steps": z["steps"], "config": config, "seed": seed}
        except Exception:  # unreadable: recompute
            pass
    diag = np.zeros((trials, experiments, config.episodes, len(DIAGNOSTICS)))
    steps = np.zeros((trials, experiments, config.episodes), dtype=np.int32)

    def one_trial(t):
        trial = prepare_trial(config, seed, t)
        region = corner_region(trial.room)
        for x in range(experiments):
            out = run_experiment("proposed", config, trial, seed, x, diagnostics=region)
            diag[t, x] = out["diagnostics"]
            steps[t, x] = out["steps"]

    with ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
        list(pool.map(one_trial, range(trials)))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, diag=diag, steps=steps, header=np.array(header))
        os.replace(tmp, path)
    except OSError:  # the cache is an accelerator, never a point of failure
        pass
    return {"diag": diag, "steps": steps, "config": config, "seed": seed}


def _col(name: str) -> int:
    return DIAGNOSTICS.index(name)


def mechanism_table(run: dict):
    """One row per window of :func:`episode_windows`: sums over the trials, experiments and
    episodes of the window, as ratios.

    Columns: ``episodes`` (the window), ``r_int``, ``R_Lambda``, ``bootstrap`` and
    ``target`` (per skill-value update, the terms of eq. (5) as they enter it), ``r_int
    share`` (r_int over the sum of the absolute values of r_int, R_Lambda and the bootstrap), ``bias b`` (per step), ``tau``
    (mean over the window's episodes), ``b / tau`` (per step), ``favoured`` (share of steps
    taking a_Lambda(t_Lambda)), ``corner`` (share of steps taken in the top-right corner),
    ``reached`` (share of episodes reaching the destination) and ``steps`` (mean per
    episode)."""
    import pandas as pd

    diag = run["diag"]
    config = run["config"]
    flat = diag.reshape(-1, diag.shape[2], diag.shape[3])  # [run, episode, column]
    rows = []
    for a, b in episode_windows(config.episodes):
        w = flat[:, a:b].sum(axis=(0, 1))
        n_upd, n_steps = w[_col("updates")], w[_col("steps")]
        r_int = w[_col("r_int")] / n_upd
        ext = w[_col("extrinsic")] / n_upd
        boot = w[_col("bootstrap")] / n_upd
        rows.append(
            {
                "episodes": f"{a}–{b - 1}",
                "r_int": r_int,
                "R_Lambda": ext,
                "bootstrap": boot,
                "target": r_int + ext + boot,
                "r_int share": abs(r_int) / (abs(r_int) + abs(ext) + abs(boot)),
                "bias b": w[_col("bias")] / n_steps,
                "tau": float(np.mean([config.tau(e) for e in range(a, b)])),
                "b / tau": w[_col("bias_over_tau")] / n_steps,
                "favoured": w[_col("favoured")] / n_steps,
                "corner": w[_col("in_region")] / n_steps,
                "reached": flat[:, a:b, _col("reached")].mean(),
                "steps": flat[:, a:b, _col("steps")].mean(),
            }
        )
    return pd.DataFrame(rows).set_index("episodes")


def mechanism_explains_failure(table, control_table=None) -> dict:
    """Whether the measured mechanism explains the failure at the goal (15,1): the intrinsic
    reward keeps the skill values' target positive although the extrinsic terms are
    negative (first and last window), the bias's weight b / tau grows from the first window
    to the last, and in the last window most steps (> 50 %) are in the top-right corner,
    where the skills lead, while the destination is reached in under 5 % of its episodes.

    Finding: *the mechanism of the failure when the skills do not fit* (consequence class
    1: it says when not to use the method; skills pointing away from the goal trap it).
    Returns the four conditions and ``holds`` (all of them)."""
    first, last = table.iloc[0], table.iloc[-1]
    out = {
        "positive_target": bool(
            all(r["target"] > 0 and r["R_Lambda"] + r["bootstrap"] < 0 for r in (first, last))
        ),
        "bias_weight_grows": bool(last["b / tau"] > first["b / tau"]),
        "trapped_in_corner": bool(last["corner"] > 0.5),
        "goal_rarely_reached": bool(last["reached"] < 0.05),
    }
    out["holds"] = all(out.values())
    return out


def control_recovers(proposed, control, q_learning) -> dict:
    """The r_p = 0 control at the goal (15,1), from the trials' mean steps (paired by trial):
    without the intrinsic reward, does the method get out of the trap? ``recovers`` is True
    when the control is faster than the method with r_p = 2 at p < 0.001 (paired t-test).
    Also returns the means and the control's excess over Q-learning with its p-value.

    Finding: *the intrinsic reward drives the failure* (consequence class 3, detail of the
    mechanism)."""
    from .stats import paired_t

    proposed, control, q = (np.asarray(v, dtype=float) for v in (proposed, control, q_learning))
    _, p = paired_t(control, proposed)
    _, p_q = paired_t(control, q)
    return {
        "proposed": float(proposed.mean()),
        "control": float(control.mean()),
        "q_learning": float(q.mean()),
        "p": float(p),
        "p_vs_q": float(p_q),
        "recovers": bool(control.mean() < proposed.mean() and p < 1e-3),
    }


def fingerprint(run: dict) -> str:
    """SHA-256 (16 hex) of a diagnostic run's arrays (for tests and provenance)."""
    h = hashlib.sha256(np.ascontiguousarray(run["diag"]).tobytes())
    h.update(np.ascontiguousarray(run["steps"]).tobytes())
    return h.hexdigest()[:16]
