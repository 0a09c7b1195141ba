"""The rooms example of Sutton, Precup & Singh (1999), "Between MDPs and semi-MDPs": its
planning claims (1-3) and its SMDP Q-learning claim (4), computed and decided.

This module computes (planning with exact option models, :mod:`skillpaper.engine.planning`;
learning, :mod:`skillpaper.engine.smdp_q_learning`) and decides each claim with a pure
function of the computed arrays (``claim1_holds`` ... ``claim4_holds``); the chapter "The
options framework on its home ground" calls them and draws.

Cells are engine cells (x, y) of :func:`skillpaper.engine.environment.four_rooms`: x = map
column, y = 12 - map row. The text's cells, as (row, column) of the map: the start in the
upper-left corner (1, 1); G1 the right hallway (7, 9); G2 (9, 9), "in the middle of a room"
in the text, a cell it does not give (our reading).

Readings (:class:`Reading`) of what the text leaves open, each a [choice] of the chapter:
``accuracy`` ("accurately valued": non-zero, or within 1 % or 5 % of the converged value),
``v0_goal`` (V_0 of the goal: 1 or 0), ``policy_rule`` and ``hallway_start`` (the hallway
options, :mod:`skillpaper.engine.hallway_options`), ``goal_aware`` (whether the option models
for G2 know the goal), and ``action_success`` (2/3 in the text; 1 for comparison).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path

import numpy as np

from skillpaper.engine.environment import four_rooms, four_rooms_cell
from skillpaper.engine.hallway_options import hallway_options
from skillpaper.engine.planning import _backup as backup
from skillpaper.engine.planning import (
    converged_values,
    greedy_choices,
    policy_values,
    primitive_options,
    room_mdp,
    smdp_models,
    value_iteration,
)

__all__ = [
    "START",
    "G1",
    "G2",
    "GAMMA",
    "OPTION_SETS",
    "Reading",
    "READINGS",
    "PlanningRun",
    "planning_run",
    "iteration_table",
    "accurate",
    "claim1_holds",
    "claim2_holds",
    "claim3_holds",
    "planning_claims",
    "adjacent_rooms_mask",
    "accurate_radius",
    "with_reading",
    "ALPHAS",
    "LEARNING_SCALES",
    "learning_curves",
    "learning_curves_request",
    "smoothed_curve",
    "claim4_holds",
    "ACCURACIES",
    "run_accurate",
    "SETTINGS",
    "claim_margins",
    "margins_table",
    "wording_stronger",
    "readings_margins",
    "INTRA_STEPS",
    "intra_option_values",
    "INTRA_ARRAYS",
    "intra_option_request",
    "intra_option_run",
    "claim5_holds",
    "readings_table",
    "FOUR_ROOMS_LEARNERS",
    "SKILL_SETS",
    "FOUR_ROOMS_CASES",
    "MACRO_VARIANT",
    "macro_changes",
    "four_rooms_config",
    "mirrored_skills",
    "four_rooms_study",
    "four_rooms_study_request",
    "paper_ordering",
    "four_rooms_orderings",
    "moves_label",
    "four_rooms_table",
    "FOUR_ROOMS_P_COLUMNS",
]

START = four_rooms_cell(1, 1)  # upper-left corner
G1 = four_rooms_cell(7, 9)  # the right hallway
G2 = four_rooms_cell(9, 9)  # our reading of "in the middle of a room" (lower-right room)
CORNER = four_rooms_cell(11, 11)  # the lower-right corner of claim 3
GAMMA = 0.9
#: The option sets of the text: primitive actions A, hallway options H, and their union.
OPTION_SETS = ("A", "H", "A∪H")
#: The readings of "accurately valued": V > 0, within 1 % or 5 % of the converged value, or
#: the greedy choice under V_k being an optimal choice (its value under V*_O is V*_O).
ACCURACIES = ("nonzero", "1%", "5%", "greedy")


@dataclass(frozen=True)
class Reading:
    """One reading of the text's open details (see the module text)."""

    accuracy: str = "1%"
    v0_goal: float = 1.0
    action_success: float = 2 / 3
    policy_rule: str = "subgoal_optimal"
    hallway_start: str = "terminate"
    goal_aware: bool = True
    g2: tuple[int, int] = G2

    def __post_init__(self):
        if self.accuracy not in ACCURACIES:
            raise ValueError(f"accuracy={self.accuracy!r} is not one of {ACCURACIES}")
        if self.v0_goal not in (0.0, 1.0):
            raise ValueError(f"v0_goal={self.v0_goal!r} must be 0 or 1")

    @property
    def label(self) -> str:
        return (
            f"accurate = {self.accuracy}, V₀(G) = {self.v0_goal:g}, "
            f"p = {self.action_success:.3g}, {self.policy_rule}, {self.hallway_start}, "
            f"{'goal-aware' if self.goal_aware else 'goal-blind'} models"
        )


#: The reading the tests pin and the chapter leads with, then the alternatives it reports.
READINGS = {
    "pinned": Reading(),
    "nonzero": Reading(accuracy="nonzero"),
    "5%": Reading(accuracy="5%"),
    "V0(G)=0": Reading(v0_goal=0.0),
    "V0(G)=0, nonzero": Reading(v0_goal=0.0, accuracy="nonzero"),
    "deterministic": Reading(action_success=1.0),
    "shortest_path": Reading(policy_rule="shortest_path"),
    "continue": Reading(hallway_start="continue"),
    "goal-blind": Reading(goal_aware=False),
}


@dataclass(frozen=True, eq=False)
class PlanningRun:
    """Value iteration with one option set at one goal under one reading.

    Attributes
        V: ``[iterations + 1, n]`` values V_0..V_K; Vstar: the converged values V*_O.
        optimal: per iteration, is the greedy policy of V_k optimal (its exact value equals
            V*_O within 1e-9 in every free state)?
        multi_step: per iteration and state, is the greedy choice a multi-step option?
        greedy_ok: per iteration and state, is the greedy choice under V_k optimal (its
            backed-up value under V*_O within 1e-9 of V*_O; False where there is no choice)?
        free: the free cells; dist: BFS distance of each cell to the goal (moves).
    """

    option_set: str
    goal: tuple[int, int]
    reading: Reading
    V: np.ndarray
    Vstar: np.ndarray
    optimal: np.ndarray
    multi_step: np.ndarray
    free: np.ndarray
    dist: np.ndarray
    width: int
    greedy_ok: np.ndarray


@cache
def _models(option_set: str, goal: tuple[int, int], reading: Reading):
    room = four_rooms(START, goal)
    mdp = room_mdp(room, reading.action_success)
    blind = room_mdp(room, reading.action_success, goal=None)
    A = primitive_options(mdp)
    H = hallway_options(room, blind, GAMMA, reading.policy_rule, reading.hallway_start)
    options = {"A": A, "H": H, "A∪H": A | H}[option_set]
    models = smdp_models(mdp, options, GAMMA, model_mdp=None if reading.goal_aware else blind)
    return room, mdp, models


def planning_run(option_set: str, goal: tuple[int, int], reading: Reading,
                 iterations: int = 10) -> PlanningRun:  # fmt: skip
    """Synchronous value iteration for ``iterations`` iterations (see :class:`PlanningRun`).

    Computed once per process for each ``(option_set, goal, reading, iterations)`` (the
    chapter's claims, figures and tables ask for the same runs); its arrays are read-only."""
    if option_set not in OPTION_SETS:
        raise ValueError(f"option_set={option_set!r} is not one of {OPTION_SETS}")
    return _planning_run(option_set, tuple(goal), reading, iterations)


@cache
def _planning_run(option_set: str, goal: tuple[int, int], reading: Reading,
                  iterations: int) -> PlanningRun:  # fmt: skip
    room, mdp, models = _models(option_set, goal, reading)
    V = value_iteration(models, iterations, reading.v0_goal, room.goal_state)
    Vstar = converged_values(models)
    free = mdp.free
    Qstar = backup(models, Vstar)
    optimal, multi, greedy_ok = [], [], []
    for v in V:
        ch = greedy_choices(models, v)
        q = Qstar[np.maximum(ch, 0), np.arange(ch.size)]
        greedy_ok.append((ch >= 0) & (q >= Vstar - 1e-9))
        Vpi = policy_values(models, ch)
        optimal.append(bool(np.all(np.abs(Vpi - Vstar)[free] <= 1e-9)))
        multi.append(np.where(ch >= 0, models.options.multi_step[np.maximum(ch, 0)], False))
    dist = np.concatenate([room.distances_to_goal(), [-1]])
    run = PlanningRun(option_set, goal, reading, V, Vstar, np.array(optimal), np.array(multi),
                      free, dist, room.width, np.array(greedy_ok))  # fmt: skip
    for field in ("V", "Vstar", "optimal", "multi_step", "dist", "greedy_ok"):  # free: the MDP's
        getattr(run, field).flags.writeable = False
    return run


def accurate(V: np.ndarray, Vstar: np.ndarray, accuracy: str) -> np.ndarray:
    """Which states are "accurately valued": V > 0 (``"nonzero"``) or |V - V*| <= tol V*
    (``"1%"``, ``"5%"``). Works on one value vector or on a stack of them. (The reading
    ``"greedy"`` needs the option models: :func:`run_accurate`.)"""
    if accuracy == "greedy":
        raise ValueError("accuracy='greedy' depends on the option models: use run_accurate")
    if accuracy == "nonzero":
        return V > 0
    tol = {"1%": 0.01, "5%": 0.05}[accuracy]
    return np.abs(V - Vstar) <= tol * np.abs(Vstar)


def run_accurate(run: PlanningRun, accuracy: str | None = None) -> np.ndarray:
    """``[iterations + 1, n]``: which states are accurately valued at each iteration of
    ``run`` under ``accuracy`` (default: the run's reading), ``"greedy"`` included."""
    accuracy = run.reading.accuracy if accuracy is None else accuracy
    if accuracy == "greedy":
        return run.greedy_ok
    return accurate(run.V, run.Vstar, accuracy)


def iteration_table(run: PlanningRun):
    """Per iteration k: free states with a non-zero value, within 1 % and within 5 % of
    V*_O (counts out of the 104 free cells), and whether the greedy policy is optimal."""
    import pandas as pd

    f = run.free
    rows = []
    for k, v in enumerate(run.V):
        rows.append(
            {
                "iteration": k,
                "non-zero": int((v > 0)[f].sum()),
                "within 1 %": int(accurate(v, run.Vstar, "1%")[f].sum()),
                "within 5 %": int(accurate(v, run.Vstar, "5%")[f].sum()),
                "greedy optimal": bool(run.optimal[k]),
            }
        )
    return pd.DataFrame(rows)


# --- decision rules -------------------------------------------------------------------------
def accurate_radius(acc: np.ndarray, dist: np.ndarray, free: np.ndarray) -> int:
    """The largest d such that every free state within d moves of the goal is accurate (-1
    if the goal itself is not); the number of rings if all are."""
    d_max = int(dist[free].max())
    for d in range(d_max + 1):
        ring = free & (dist == d)
        if not acc[ring].all():
            return d - 1
    return d_max


def claim1_holds(run: PlanningRun) -> dict:
    """Claim 1 (A, G1): "the region of accurately valued states moves out by one cell per
    iteration". Holds if the accurate radius (:func:`accurate_radius`) grows by exactly one
    at every iteration until it covers every state (within the iterations run; at least two
    growth steps must be seen)."""
    acc = run_accurate(run)
    radii = [accurate_radius(a, run.dist, run.free) for a in acc]
    d_max = int(run.dist[run.free].max())
    steps = []
    for k in range(1, len(radii)):
        if radii[k - 1] >= d_max:
            break
        steps.append(radii[k] - radii[k - 1])
    holds = len(steps) >= 2 and all(s == 1 for s in steps)
    return {"radii": radii, "steps": steps, "holds": bool(holds)}


def claim2_holds(run: PlanningRun, adjacent_rooms: np.ndarray) -> dict:
    """Claim 2 (H, G1): after iteration 1 every state of the rooms next to the goal (the
    ``adjacent_rooms`` mask, with the goal) is accurate; after iteration 2 every state is and
    the greedy policy is optimal."""
    acc = run_accurate(run)
    f = run.free
    near = bool(acc[1][adjacent_rooms & f].all())
    everywhere = bool(acc[2][f].all())
    optimal = bool(run.optimal[2])
    return {
        "rooms next to the goal after 1": near,
        "every state after 2": everywhere,
        "greedy optimal after 2": optimal,
        "holds": near and everywhere and optimal,
    }


def claim3_holds(run_ah: PlanningRun, run_a: PlanningRun, corner: int) -> dict:
    """Claim 3 (A ∪ H, G2):

    - room-to-room planning dominates by iteration 3: at iteration 3, most states with a
      non-zero value take a multi-step option greedily;
    - a close approximation everywhere by iteration 4 (every state accurate under the
      reading), whereas with A alone only the states within three moves of the goal are
      non-zero at iteration 4;
    - the lower-right corner (state ``corner``) has a non-zero value at iteration 3 that
      iteration 4 overwrites (changes by more than 1 %)."""
    f = run_ah.free
    v3 = run_ah.V[3]
    valued = f & (v3 > 0)
    share = float(run_ah.multi_step[3][valued].mean()) if valued.any() else 0.0
    dominates = share > 0.5
    close = bool(run_accurate(run_ah)[4][f].all())
    a_nonzero = f & (run_a.V[4] > 0)
    within3 = f & (run_a.dist >= 0) & (run_a.dist <= 3)
    a_three = bool(np.array_equal(a_nonzero, within3))
    c3, c4 = float(run_ah.V[3][corner]), float(run_ah.V[4][corner])
    overwritten = c3 > 0 and abs(c4 - c3) > 0.01 * abs(c3)
    return {
        "multi-step share at 3": share,
        "room-to-room dominates by 3": bool(dominates),
        "close everywhere by 4": close,
        "A: non-zero at 4 = within 3 moves": a_three,
        "corner V3": c3,
        "corner V4": c4,
        "corner overwritten at 4": bool(overwritten),
        "holds": bool(dominates and close and a_three and overwritten),
    }


def adjacent_rooms_mask(goal: tuple[int, int]) -> np.ndarray:
    """The cells of the rooms that touch the hallway ``goal``, and the goal itself."""
    from skillpaper.engine.hallway_options import room_cells

    room = four_rooms(START, goal)
    label, _ = room_cells(room)
    g = room.goal_state
    w = room.width
    ids = {int(label[g + d]) for d in (1, -1, w, -w) if label[g + d] >= 0}
    mask = np.isin(label, list(ids))
    mask[g] = True
    return np.concatenate([mask, [False]])


def planning_claims(reading: Reading, iterations: int = 10) -> dict:
    """Claims 1-3 under ``reading``: the runs, their iteration tables and the decisions."""
    g2 = reading.g2
    runs = {
        ("A", "G1"): planning_run("A", G1, reading, iterations),
        ("H", "G1"): planning_run("H", G1, reading, iterations),
        ("A∪H", "G2"): planning_run("A∪H", g2, reading, iterations),
        ("A", "G2"): planning_run("A", g2, reading, iterations),
    }
    corner = four_rooms(START, g2).state(*CORNER)
    return {
        "runs": runs,
        "claim1": claim1_holds(runs["A", "G1"]),
        "claim2": claim2_holds(runs["H", "G1"], adjacent_rooms_mask(G1)),
        "claim3": claim3_holds(runs["A∪H", "G2"], runs["A", "G2"], corner),
    }


def with_reading(**changes) -> Reading:
    """The pinned reading with ``changes``."""
    return replace(READINGS["pinned"], **changes)


# --- which readings make claims 1-3 hold, and by how much ------------------------------------
#: The settings crossed in :func:`margins_table`: moves, V_0(G) and whether the G2 option
#: models know the goal (each with the pinned hallway details); each is read with every
#: reading of :data:`ACCURACIES`.
SETTINGS = tuple(
    {"action_success": p, "v0_goal": v, "goal_aware": a}
    for p in (2 / 3, 1.0) for v in (1.0, 0.0) for a in (True, False)
)  # fmt: skip
_ACC_LABEL = {"nonzero": "non-zero", "1%": "1 %", "5%": "5 %", "greedy": "greedy"}


def _setting_label(setting: dict) -> str:
    return (
        f"{'2/3 slip' if setting['action_success'] < 1 else 'deterministic'}, "
        f"V₀(G) = {setting['v0_goal']:g}, G2 models "
        f"{'know the goal' if setting['goal_aware'] else 'blind to it'}"
    )


def claim_margins(pc: dict, accuracy: str) -> dict:
    """Claims 1-3 of :func:`planning_claims` re-decided under ``accuracy`` (the same value
    iterations), each with how much of it holds: claim 1, the iterations in which the
    accurate radius grows by exactly one cell, of those until it covers every state; claim
    2, the free states accurate after iteration 2; claim 3, those accurate after iteration
    4. Returns ``{"1": (holds, done, of), "2": ..., "3": ...}``."""
    runs = {
        k: replace(r, reading=replace(r.reading, accuracy=accuracy)) for k, r in pc["runs"].items()
    }
    c1 = claim1_holds(runs["A", "G1"])
    c2 = claim2_holds(runs["H", "G1"], adjacent_rooms_mask(G1))
    ah = runs["A∪H", "G2"]
    g2 = ah.goal
    c3 = claim3_holds(ah, runs["A", "G2"], four_rooms(START, g2).state(*CORNER))
    h = runs["H", "G1"]
    n_free = int(h.free.sum())
    return {
        "1": (c1["holds"], sum(st == 1 for st in c1["steps"]), len(c1["steps"])),
        "2": (c2["holds"], int(run_accurate(h)[2][h.free].sum()), n_free),
        "3": (c3["holds"], int(run_accurate(ah)[4][ah.free].sum()), int(ah.free.sum())),
    }


def margins_table(margins: dict):
    """The compact table of readings: one row a setting of :data:`SETTINGS`, one column a
    claim; each cell, for every reading of "accurately valued", ✓ or ✗ and how much holds
    (see :func:`claim_margins`). ``margins`` maps ``(setting index, accuracy)`` to
    :func:`claim_margins`."""
    import pandas as pd

    rows = []
    for i, setting in enumerate(SETTINGS):
        row = {"setting": _setting_label(setting)}
        for c in ("1", "2", "3"):
            row[f"claim {c}"] = "; ".join(
                f"{_ACC_LABEL[a]} {'✓' if margins[i, a][c][0] else '✗'} "
                f"{margins[i, a][c][1]}/{margins[i, a][c][2]}"
                for a in ACCURACIES
            )
        rows.append(row)
    return pd.DataFrame(rows)


def wording_stronger(margins: dict) -> dict:
    """Where the text's wording is stronger than its numbers: a claim is, when in the
    text's own setting (the 2/3 slip, goal-aware models, either V_0(G)) it fails under
    both readings of "accurately valued" as close to the converged value (1 % and 5 %).
    Returns ``{claim: bool}`` and, under ``"holds_under"``, the (setting label, accuracy)
    pairs under which each claim holds."""
    text = [i for i, st in enumerate(SETTINGS) if st["action_success"] < 1 and st["goal_aware"]]
    out = {}
    holds_under = {}
    for c in ("1", "2", "3"):
        out[c] = not any(margins[i, a][c][0] for i in text for a in ("1%", "5%"))
        holds_under[c] = [
            (_setting_label(SETTINGS[i]), a)
            for i in range(len(SETTINGS)) for a in ACCURACIES if margins[i, a][c][0]
        ]  # fmt: skip
    out["holds_under"] = holds_under
    return out


def readings_margins(iterations: int = 10) -> dict:
    """:func:`claim_margins` for every setting of :data:`SETTINGS` and every reading of
    :data:`ACCURACIES`: ``{(setting index, accuracy): margins}``."""
    out = {}
    for i, setting in enumerate(SETTINGS):
        pc = planning_claims(with_reading(**setting), iterations)
        for a in ACCURACIES:
            out[i, a] = claim_margins(pc, a)
    return out


# --- claim 4: SMDP Q-learning --------------------------------------------------------------
#: The text's step sizes: 1/8, except 1/16 for H at G1 and 1/4 for A ∪ H at G2.
ALPHAS = {("A", "G1"): 1 / 8, ("H", "G1"): 1 / 16, ("A∪H", "G1"): 1 / 8,
          ("A", "G2"): 1 / 8, ("H", "G2"): 1 / 8, ("A∪H", "G2"): 1 / 4}  # fmt: skip
#: Runs and episodes per (option set, goal) at each scale: the text gives neither the runs
#: nor an episode count beyond its axes (10,000); our choice.
LEARNING_SCALES = {"paper": (20, 10_000), "smoke": (2, 300)}
EPSILON = 0.1
#: Step cap of one episode (the text gives none; never reached in our runs at paper scale).
MAX_EPISODE_STEPS = 1_000_000


def _task_file(kind: str, *parts) -> tuple[str, Path]:
    """The request and the cache file of one of this chapter's cached computations: the
    request is the JSON of the engine's fingerprint, the package version and ``parts``; the
    file is ``rooms-<kind>-<key>.npz`` in the cache directory, the key a hash of the request
    (the book's parallel pre-computation, :mod:`skillpaper.book.book_runs`, asks whether it
    exists)."""
    import hashlib
    import json

    from skillpaper.engine import code_fingerprint
    from skillpaper.runs.cache import cache_dir
    from skillpaper.runs.provenance import VERSION

    req = json.dumps([code_fingerprint(), VERSION, *parts])
    return req, cache_dir() / f"rooms-{kind}-{hashlib.sha256(req.encode()).hexdigest()[:16]}.npz"


def _read_task(path: Path, req: str, names) -> dict | None:
    """The arrays ``names`` of the cache file ``path`` if it holds ``req``, else None (a
    missing, foreign or corrupt file: the caller computes and replaces it)."""
    if path.exists():
        try:
            with np.load(path) as data:
                if str(data["request"]) == req:
                    return {name: data[name] for name in names}
        except (OSError, KeyError, ValueError):
            pass
    return None


def _write_task(path: Path, req: str, arrays: dict) -> None:
    """Write ``arrays`` and ``req`` to the cache file ``path``, atomically."""
    from skillpaper.runs.files import atomic_write

    with atomic_write(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, request=np.array(req), **arrays)


def learning_curves_request(scale: str = "paper", seed: int = 0, reading: Reading | None = None):
    """The request that keys :func:`learning_curves`' cache file, and the file's path
    (:func:`_task_file`)."""
    reading = READINGS["pinned"] if reading is None else reading
    if scale not in LEARNING_SCALES:
        raise ValueError(f"scale={scale!r} is not one of {tuple(LEARNING_SCALES)}")
    return _task_file("smdp-q", scale, seed, repr(reading))


def learning_curves(scale: str = "paper", seed: int = 0, reading: Reading | None = None):
    """Steps per episode of SMDP Q-learning, ``{(option set, goal): int64[runs, episodes]}``,
    for the six cases of the text (epsilon = 0.1, :data:`ALPHAS`, Q = 0 at the start, the
    2/3 slip). Cached on disk (key: code, scale, seed, reading), written atomically."""
    from skillpaper.engine.protocol import stream
    from skillpaper.engine.smdp_q_learning import smdp_q_learning

    reading = READINGS["pinned"] if reading is None else reading
    req, path = learning_curves_request(scale, seed, reading)
    runs, episodes = LEARNING_SCALES[scale]
    names = [(o, g) for g in ("G1", "G2") for o in OPTION_SETS]
    held = _read_task(path, req, [f"{o}|{g}" for o, g in names])
    if held is not None:
        return {(o, g): held[f"{o}|{g}"] for o, g in names}
    out = {}
    for gi, (o, g) in enumerate(names):
        room, _, models = _models(o, G1 if g == "G1" else reading.g2, reading)
        curves = np.zeros((runs, episodes), dtype=np.int64)
        for r in range(runs):
            rng = stream(seed, 2**31 - 1, gi, r)  # a key no protocol stream uses
            curves[r], _ = smdp_q_learning(
                room, models.options, episodes, ALPHAS[o, g], rng, GAMMA, EPSILON,
                reading.action_success, MAX_EPISODE_STEPS,
            )  # fmt: skip
        out[o, g] = curves
    _write_task(path, req, {f"{o}|{g}": v for (o, g), v in out.items()})
    return out


def smoothed_curve(steps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The text's plotting rule: the mean over runs of each of the first 100 episodes, then
    means over groups of 10 episodes. Returns (episode numbers from 1: the first of each
    point's episodes for the first 100, the centre of each group after, mean steps)."""
    mean = np.asarray(steps, dtype=np.float64).mean(axis=0)
    head = min(100, mean.size)
    x = list(np.arange(1, head + 1, dtype=np.float64))
    y = list(mean[:head])
    for start in range(head, mean.size - mean.size % 10 if mean.size > head else head, 10):
        x.append(start + 5.5)
        y.append(mean[start : start + 10].mean())
    return np.array(x), np.array(y)


def _decades(n: int) -> list[tuple[int, int]]:
    """Episode ranges (0-based, end exclusive) 1-10, 11-100, 101-1000, ... up to ``n``."""
    out, lo, hi = [], 0, 10
    while lo < n:
        out.append((lo, min(hi, n)))
        lo, hi = hi, hi * 10
    return out


def claim4_holds(curves: dict) -> dict:
    """Claim 4, decided on the mean steps per episode over runs:

    - "with options the goal is reached much sooner, even in the first episode": at both
      goals the first episode of H and of A ∪ H takes at most half the steps of A's;
    - "at G1 the option sets keep their advantage throughout": at G1, in every decade of
      episodes (1-10, 11-100, 101-1000, ...) H and A ∪ H take fewer steps than A;
    - "at G2, H alone is worst in the long term, and A ∪ H's advantage over A shrinks": in
      the last decade H takes the most steps, and A ∪ H's ratio to A is closer to 1 (larger)
      there than in the first decade."""
    mean = {k: np.asarray(v, dtype=np.float64).mean(axis=0) for k, v in curves.items()}
    n = next(iter(mean.values())).size
    dec = _decades(n)
    first = {k: float(v[0]) for k, v in mean.items()}
    ratio_first = {(o, g): first[o, g] / first["A", g] for o in ("H", "A∪H") for g in ("G1", "G2")}
    sooner = all(r <= 0.5 for r in ratio_first.values())
    by_dec = {k: [float(v[lo:hi].mean()) for lo, hi in dec] for k, v in mean.items()}
    g1_adv = all(
        by_dec[o, "G1"][i] < by_dec["A", "G1"][i] for o in ("H", "A∪H") for i in range(len(dec))
    )
    last = {o: by_dec[o, "G2"][-1] for o in OPTION_SETS}
    h_worst = last["H"] > last["A"] and last["H"] > last["A∪H"]
    r_first = by_dec["A∪H", "G2"][0] / by_dec["A", "G2"][0]
    r_last = by_dec["A∪H", "G2"][-1] / by_dec["A", "G2"][-1]
    shrinks = r_last > r_first
    return {
        "first-episode ratio to A": ratio_first,
        "decades": [(lo + 1, hi) for lo, hi in dec],
        "mean steps by decade": by_dec,
        "much sooner in the first episode": bool(sooner),
        "G1: advantage throughout": bool(g1_adv),
        "G2: H worst in the long term": bool(h_worst),
        "G2: A∪H/A ratio, first and last decade": (r_first, r_last),
        "G2: A∪H's advantage shrinks": bool(shrinks),
        "holds": bool(sooner and g1_adv and h_worst and shrinks),
    }


# --- tables for the chapter -----------------------------------------------------------------
def _yes(b) -> str:
    return "holds" if b else "does not hold"


def readings_table(results: dict):
    """Which readings make claims 1-3 hold: one row a reading of :data:`READINGS`
    (``results`` maps its names to :func:`planning_claims`)."""
    import pandas as pd

    rows = []
    for name, pc in results.items():
        r = READINGS[name]
        rows.append(
            {
                "reading": name,
                "accurate": _ACC_LABEL[r.accuracy],
                "V₀(G)": f"{r.v0_goal:g}",
                "moves": "2/3 slip" if r.action_success < 1 else "deterministic",
                "hallway policy": r.policy_rule.replace("_", " "),
                "option started in a hallway": r.hallway_start,
                "G2 models": "know the goal" if r.goal_aware else "blind to it",
                "claim 1": _yes(pc["claim1"]["holds"]),
                "claim 2": _yes(pc["claim2"]["holds"]),
                "claim 3": _yes(pc["claim3"]["holds"]),
            }
        )
    return pd.DataFrame(rows)


# --- the paper's methods in four rooms ------------------------------------------------------
#: The learners of the four-rooms comparison: the paper's three (the proposed method with each
#: skill set) and the skills as macro-actions in the reading :data:`MACRO_VARIANT`.
FOUR_ROOMS_LEARNERS = (
    ("q_learning", None), ("options", None),
    ("macro_actions", "down_right"), ("macro_actions", "up_right"),
    ("proposed", "down_right"), ("proposed", "up_right"),
)  # fmt: skip
#: The skill sets: acquired for the four-rooms task's direction (a 5 x 5 room from its
#: upper-left to its lower-right corner) and the paper's own (lower-left to upper-right).
SKILL_SETS = {"down_right": "skills for the task's direction (↘)",
              "up_right": "the paper's skills (↗, misfit)"}  # fmt: skip
FOUR_ROOMS_CASES = tuple((g, p) for g in ("G1", "G2") for p in (1.0, 2 / 3))
#: The macro-action rival of the four-rooms study: the strongest of the readings of
#: :data:`skillpaper.analysis.rival.MACRO_VARIANTS` over the default room and the ten goal placements
#: (:func:`skillpaper.analysis.rival.strongest_variant`, chosen in the rival chapter): the max over
#: all choices and the primitive updates inside macro-actions.
MACRO_VARIANT = "max over all, primitive updates"


def macro_changes(variant: str = MACRO_VARIANT) -> dict:
    """The config changes of a reading of the macro-action rival (a key of
    :data:`skillpaper.analysis.rival.MACRO_VARIANTS`)."""
    from .rival import MACRO_VARIANTS

    if variant not in MACRO_VARIANTS:
        raise ValueError(f"variant={variant!r} is not one of {tuple(MACRO_VARIANTS)}")
    return dict(MACRO_VARIANTS[variant])


def four_rooms_config(goal: str = "G1", action_success: float = 1.0, episodes: int = 300):
    """The paper's settings (Sec. IV-A) in the four-rooms layout, from the upper-left corner
    to G1 or G2."""
    from skillpaper.config import PaperConfig

    gx, gy = {"G1": G1, "G2": G2}[goal]
    return PaperConfig(layout="four_rooms", room_size=11, n_obstacles=0, start_x=START[0],
                       start_y=START[1], goal_x=gx, goal_y=gy, action_success=action_success,
                       episodes=episodes)  # fmt: skip


def mirrored_skills(skills):
    """The skills mirrored top to bottom (up and down swapped, M_Lambda kept): the skills of
    the same acquisitions in the mirrored acquisition rooms, i.e. acquired from the upper-left
    to the lower-right corner. Mirroring leaves every sensor reading, hence M_Lambda, as it
    was (the obstacle distribution is symmetric, so the mirrored rooms are as likely)."""
    from dataclasses import replace as _replace

    swap = np.array([2, 1, 0, 3], dtype=np.int64)
    return tuple(_replace(sk, actions=swap[np.asarray(sk.actions)]) for sk in skills)


def four_rooms_study_request(scale=None, seed: int = 0, macro_variant: str = MACRO_VARIANT):
    """The request that keys :func:`four_rooms_study`'s cache file, and the file's path
    (:func:`_task_file`)."""
    from skillpaper.runs.scale import current_scale

    return _task_file("four-rooms", current_scale(scale).name, seed, "four_rooms_study",
                      macro_variant)  # fmt: skip


def four_rooms_study(scale=None, seed: int = 0, workers: int | None = None,
                     macro_variant: str = MACRO_VARIANT):  # fmt: skip
    """Steps per episode of every learner of :data:`FOUR_ROOMS_LEARNERS` in every case of
    :data:`FOUR_ROOMS_CASES` (goal, action_success), at the book's scale (trials x
    experiments x episodes of Sec. IV-B): ``{(goal, p, method, skills): int32[trials,
    experiments, episodes]}``, the macro-actions in the reading ``macro_variant``. Trials share
    their skills across the cases; skills are acquired with the paper's deterministic moves.
    Cached on disk, written atomically."""
    from concurrent.futures import ThreadPoolExecutor
    from dataclasses import replace as _replace

    from skillpaper.engine.protocol import prepare_trial, run_experiment
    from skillpaper.runs.scale import current_scale

    sc = current_scale(scale)
    changes = macro_changes(macro_variant)
    req, path = four_rooms_study_request(sc.name, seed, macro_variant)
    keys = [(g, p, m, k) for g, p in FOUR_ROOMS_CASES for m, k in FOUR_ROOMS_LEARNERS]
    name = lambda k: f"{k[0]}|{k[1]:.6f}|{k[2]}|{k[3]}"  # noqa: E731
    held = _read_task(path, req, [name(k) for k in keys])
    if held is not None:
        return {k: held[name(k)] for k in keys}
    base = four_rooms_config("G1", 1.0, sc.episodes)
    trials = [prepare_trial(base, seed, t) for t in range(sc.trials)]
    rooms = {g: four_rooms(START, {"G1": G1, "G2": G2}[g]) for g in ("G1", "G2")}
    tasks = []
    for g, p, m, k in keys:
        cfg = four_rooms_config(g, p, sc.episodes)
        if m == "macro_actions":
            cfg = cfg.replace(**changes)
        for t, tr in enumerate(trials):
            skills = tr.skills if k != "down_right" else mirrored_skills(tr.skills)
            trial = _replace(tr, room=rooms[g], skills=skills)
            for x in range(sc.experiments):
                tasks.append(((g, p, m, k), t, x, cfg, trial))
    out = {k: np.zeros((sc.trials, sc.experiments, sc.episodes), dtype=np.int32) for k in keys}

    def run(task):
        k, t, x, cfg, trial = task
        out[k][t, x] = run_experiment(k[2], cfg, trial, seed, x)["steps"]

    with ThreadPoolExecutor(max_workers=workers or 2) as pool:
        list(pool.map(run, tasks))
    _write_task(path, req, {name(k): v for k, v in out.items()})
    return out


def paper_ordering(q, options, proposed, alpha: float = 0.001) -> dict:
    """The paper's ordering on a trial statistic (a trial's mean steps, Sec. IV-B): proposed
    < options < Q-learning in the means, each of the three paired t-tests over trials (Holm
    adjusted) below ``alpha``. Arguments: the statistic per trial of each method."""
    from .stats import holm, paired_t

    q, o, pr = (np.asarray(v, dtype=np.float64) for v in (q, options, proposed))
    p_raw = [paired_t(pr, o)[1], paired_t(o, q)[1], paired_t(pr, q)[1]]
    p_adj = holm(p_raw)
    order = pr.mean() < o.mean() < q.mean()
    return {
        "means": (float(q.mean()), float(o.mean()), float(pr.mean())),
        "p (proposed-options, options-Q, proposed-Q)": tuple(float(v) for v in p_adj),
        "holds": bool(order and all(v < alpha for v in p_adj)),
    }


def four_rooms_orderings(study: dict) -> list[dict]:
    """Per case of :data:`FOUR_ROOMS_CASES` and skill set of :data:`SKILL_SETS`, on a trial's
    mean steps (over its experiments and episodes): ``goal``, ``p`` (action success),
    ``skills``, the ``means`` of each learner, ``ordering`` (:func:`paper_ordering`) and
    ``macro`` (whether the proposed method leads the macro-action rival, paired over trials,
    p < 0.001, :func:`skillpaper.analysis.rival.rival_comparison`)."""
    from .rival import rival_comparison

    stat = {k: v.mean(axis=(1, 2)) for k, v in study.items()}
    out = []
    for g, p in FOUR_ROOMS_CASES:
        for sk in SKILL_SETS:
            q, o = stat[g, p, "q_learning", None], stat[g, p, "options", None]
            pr, mac = stat[g, p, "proposed", sk], stat[g, p, "macro_actions", sk]
            out.append({
                "goal": g, "p": p, "skills": sk,
                "means": {"q_learning": float(q.mean()), "options": float(o.mean()),
                          "macro_actions": float(mac.mean()), "proposed": float(pr.mean())},
                "ordering": paper_ordering(q, o, pr), "macro": rival_comparison(pr, mac),
            })  # fmt: skip
    return out


def moves_label(p: float) -> str:
    """The kind of moves of an action success ``p``: deterministic or the 2/3 slip."""
    return "deterministic" if p == 1 else "2/3 slip"


#: The p-value columns of :func:`four_rooms_table`.
FOUR_ROOMS_P_COLUMNS = ("p proposed vs options", "p options vs Q", "p proposed vs macro")


def four_rooms_table(study: dict):
    """One row per case and skill set of :func:`four_rooms_orderings`: mean over trials of a
    trial's mean steps for each learner, the Holm-adjusted paired p-values (numbers, the
    columns of :data:`FOUR_ROOMS_P_COLUMNS`, for the book to format), whether the paper's
    ordering holds and whether the proposed method leads the macro-action rival."""
    import pandas as pd

    rows = []
    for c in four_rooms_orderings(study):
        res, lead, m = c["ordering"], c["macro"], c["means"]
        pa = res["p (proposed-options, options-Q, proposed-Q)"]
        rows.append({
            "goal": c["goal"], "moves": moves_label(c["p"]),
            "skills": SKILL_SETS[c["skills"]], "Q-learning": m["q_learning"],
            "options (hallway)": m["options"], "macro-actions": m["macro_actions"],
            "proposed": m["proposed"],
            "p proposed vs options": float(pa[0]), "p options vs Q": float(pa[1]),
            "paper's ordering": "holds" if res["holds"] else "does not hold",
            "p proposed vs macro": float(lead["p"]),
            "proposed leads macro": "yes" if lead["lead_holds"] else "no",
        })  # fmt: skip
    return pd.DataFrame(rows)


# --- claim 5: intra-option learning of option values -------------------------------------
#: Steps of random behaviour per scale for claim 5 (our [choice]; the text gives none).
INTRA_STEPS = {"paper": 300_000, "smoke": 30_000}


def intra_option_values(steps: int, seed: int = 0, reading: Reading | None = None,
                        checkpoints: int = 10) -> dict:  # fmt: skip
    """Intra-option Q-learning of the option values Q(s, o) of A ∪ H at G2 under random
    behaviour (Sutton, Precup & Singh (1999), their intra-option value learning in the rooms
    example): uniformly random primitive actions with
    the reading's slip, episodes from a uniformly random free cell; after each step (s, a,
    r, s') every option o available in s whose policy takes a in s is updated,
    Q(s, o) += alpha [r + gamma U(s', o) - Q(s, o)], U(s', o) = (1 - beta_o(s')) Q(s', o) +
    beta_o(s') max_o' Q(s', o') (0 at the terminal state), with alpha = n(s, o)^-0.6 (our
    [choice]). Returns the learned ``Q``, the correct values ``Qstar`` (backed up from the
    exact option models, :mod:`skillpaper.engine.planning`), and ``errors``: the mean
    |Q - Q*| relative to the mean |Q*| over the available (state, option) pairs, at
    ``checkpoints`` evenly spaced steps."""
    if steps < checkpoints or checkpoints < 2:
        raise ValueError(f"steps={steps} must be at least checkpoints={checkpoints} >= 2")
    reading = READINGS["pinned"] if reading is None else reading
    _, mdp, models = _models("A∪H", G2, reading)
    Qstar = backup(models, converged_values(models))
    opts, avail = models.options, models.available
    n, term = mdp.P.shape[1], mdp.terminal
    starts = np.flatnonzero(mdp.free & (np.arange(n) != mdp.goal))
    mask = avail & mdp.free[None, :]
    cum = np.cumsum(mdp.P, axis=2)
    beta = opts.termination
    Q = np.zeros_like(Qstar)
    count = np.zeros_like(Qstar)
    rng = np.random.default_rng(seed)
    every = steps // checkpoints
    errors = []
    # per (action, state): the available options whose policy takes the action there; per
    # state: the available options (looked up, not recomputed, at every step)
    takes = [[np.flatnonzero((opts.policy[:, x] == a) & avail[:, x]) for x in range(n)]
             for a in range(4)]  # fmt: skip
    avail_at = [np.flatnonzero(avail[:, x]) for x in range(n)]
    s = int(rng.choice(starts))
    for t in range(steps):
        a = int(rng.integers(4))
        s2 = int(np.searchsorted(cum[a, s], rng.random() * cum[a, s, -1], side="right"))
        idx = takes[a][s]
        if s2 == term:
            U = np.zeros(idx.size)
        else:
            top = Q[avail_at[s2], s2].max()
            U = (1.0 - beta[idx, s2]) * Q[idx, s2] + beta[idx, s2] * top
        count[idx, s] += 1
        Q[idx, s] += count[idx, s] ** -0.6 * (mdp.r[a, s] + GAMMA * U - Q[idx, s])
        s = s2 if s2 != term else int(rng.choice(starts))
        if (t + 1) % every == 0 and len(errors) < checkpoints:
            errors.append(float(np.abs(Q - Qstar)[mask].mean() / np.abs(Qstar[mask]).mean()))
    return {"Q": Q, "Qstar": Qstar, "errors": np.array(errors), "steps": every * np.arange(
        1, checkpoints + 1)}  # fmt: skip


#: The arrays of :func:`intra_option_values`' result, as :func:`intra_option_run` caches them.
INTRA_ARRAYS = ("Q", "Qstar", "errors", "steps")


def intra_option_request(scale=None, seed: int = 0):
    """The request that keys :func:`intra_option_run`'s cache file, and the file's path
    (:func:`_task_file`)."""
    from skillpaper.runs.scale import current_scale

    name = current_scale(scale).name
    if name not in INTRA_STEPS:
        raise ValueError(f"scale={name!r} has no intra-option run; scales: {tuple(INTRA_STEPS)}")
    return _task_file("intra", name, seed, "intra_option_values", INTRA_STEPS[name])


def intra_option_run(scale=None, seed: int = 0) -> dict:
    """:func:`intra_option_values` of the steps of :data:`INTRA_STEPS` at ``scale`` (the
    pinned reading, 10 checkpoints), the chapter's claim 5. Cached on disk (key: code,
    scale, seed), written atomically; the book computes it with its runs, in parallel
    (300,000 steps of Python at paper scale)."""
    from skillpaper.runs.scale import current_scale

    req, path = intra_option_request(scale, seed)
    held = _read_task(path, req, INTRA_ARRAYS)
    if held is None:
        held = intra_option_values(INTRA_STEPS[current_scale(scale).name], seed)
        _write_task(path, req, {k: held[k] for k in INTRA_ARRAYS})
    return held


def claim5_holds(errors, tol: float = 0.05) -> dict:
    """Claim 5: intra-option learning under random behaviour converges to the correct
    values. Our rule: the relative error (:func:`intra_option_values`) falls at every
    checkpoint but at most one, and ends within ``tol`` (5 %)."""
    e = np.asarray(errors, dtype=float)
    rises = int(np.sum(np.diff(e) > 0))
    final = float(e[-1])
    falls, close = rises <= 1, final <= tol
    return {"final error": final, "rises": rises, "falls": bool(falls),
            "ends within tol": bool(close), "holds": bool(falls and close)}  # fmt: skip
