"""The constructed paths of Figs. 3 and 4 (Sec. II) and the checks made on them.

The paper shows the affine invariant feature M of eqs. (1)-(3) on hand-made paths in a grid
world with obstacles, but gives neither the rooms nor the paths. This module builds paths in
the spirit of the two figures, from the same rules as every learner (``Room.step`` for the
moves, :func:`skillpaper.engine.skills.feature_sequence` for xi, :func:`invariant_feature` for M).

Fig. 3, "symmetric trajectories" (the red and the blue path)
    Both paths start at the same cell ``FIG3_START`` in open space and are mirror images of
    each other about the vertical line through it, so their odometer sequences xi_1 are equal
    (a mirror keeps the distance from the initial state). The obstacle layout is *nearly*
    mirror symmetric: wherever the red path passes an obstacle two cells away (a range reading
    of 1), the blue path passes the mirrored obstacle one cell away (a reading of 0). Every
    dip of xi_2 below its open-space value 8 is therefore twice as deep on the blue path:
    ``xi_2(blue) - 8 = 2 (xi_2(red) - 8)``, an affine map ``A = diag(1, 2)``, ``c = (0, -8)``.
    The xi_2 sequences differ, yet M_1 = M_2 (Sec. II). The start must be in open space: a
    wall within two cells would lower both paths' readings by the same amount, which the
    doubling cannot match.
Fig. 4, "asymmetric trajectories" (the "walk around" paths)
    Sec. II: "two paths are not symmetric, but have similar 'walk around' movement in the
    middle of traveling". We insert a rectangular loop (sideways ``width`` cells, ``height``
    cells along the direction of travel, back, and down to the same cell) at the half point
    of a Fig. 3 path: the shorter walk-around (red dashed, M_4) on the red path, the longer
    one (blue dashed, M_3) on the blue path, in the same room. M_1 is the no-walk-around
    path of Fig. 3. :func:`figure_4_relations` tests the paper's two inequalities, and
    :func:`figure_4_sweep` re-tests them over many variants of the loops.

Every path runs in a room of the package (:class:`skillpaper.engine.environment.Room`) and never
collides: a collision would leave the agent in place and is rejected when a path is built.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from skillpaper.engine.environment import (
    ACTION_ARROWS,
    DOWN,
    LEFT,
    RIGHT,
    UP,
    Room,
    action_arrows,
    generate_room,
)
from skillpaper.engine.invariant_feature import half_split, invariant_feature
from skillpaper.engine.skills import feature_sequence

__all__ = [
    "PAPER_M",
    "FIG3_ROOM_SIZE",
    "FIG3_START",
    "FIG3_ACTIONS",
    "FIG3_EVENTS",
    "GridPath",
    "make_path",
    "mirror_actions",
    "affine_fit",
    "random_affine",
    "figure_3_room",
    "figure_3_paths",
    "walk_around",
    "figure_4_paths",
    "figure_4_relations",
    "figure_4_sweep",
    "M_VARIANTS",
    "m_variant",
    "m_table",
    "random_paths",
    "singular_example",
]

#: The M values printed in Sec. II (Figs. 3 and 4), kept to compare with ours (SPEC §3 note).
PAPER_M = {"M1": -70.47, "M2": -70.47, "M3": -31.25, "M4": -39.85}

_DELTA = {UP: (0, 1), RIGHT: (1, 0), DOWN: (0, -1), LEFT: (-1, 0)}
_MIRROR = {UP: UP, DOWN: DOWN, RIGHT: LEFT, LEFT: RIGHT}

#: Interior cells per side of the Figs. 3-4 room (the test room's size, Sec. IV-A).
FIG3_ROOM_SIZE = 15
#: The shared initial state of the Fig. 3 paths: in open space, three cells from every wall
#: the paths come near.
FIG3_START = (8, 3)
#: The red path of Fig. 3: four cells left, then nine up. The blue path is its mirror image.
FIG3_ACTIONS = (LEFT,) * 4 + (UP,) * 9
#: Where the red path passes an obstacle two cells away: (reading index t, direction).
#: The red-side obstacle is at cell_t + 2 * direction, the blue-side one at
#: mirror(cell_t) + mirror(direction).
FIG3_EVENTS = ((1, UP), (5, LEFT), (6, LEFT), (9, RIGHT), (10, RIGHT), (11, RIGHT))


@dataclass(frozen=True, eq=False)
class GridPath:
    """A collision-free path: ``actions`` executed from ``start`` in ``room``.

    The odometer xi_1 is measured from the path's own ``start`` (Sec. II: "distance from
    current state to initial state"), Euclidean unless ``metric`` says otherwise (SPEC §2).

    Attributes
        name: a label for plots and tables.
        room: the room.
        start: the initial cell (x, y).
        actions: ``int64[T]``, the moves (UP=0, RIGHT=1, DOWN=2, LEFT=3).
        metric: odometer metric, ``"euclidean"`` (default, SPEC §2) or ``"manhattan"``.
    """

    name: str
    room: Room
    start: tuple[int, int]
    actions: np.ndarray = field(repr=False)
    metric: str = "euclidean"

    @cached_property
    def states(self) -> np.ndarray:
        """``int64[T + 1]``: flat states visited, the start first."""
        s = self.room.state(*self.start)
        states = [s]
        for t, a in enumerate(self.actions):
            s2, collided = self.room.step(s, int(a))
            if collided:
                raise ValueError(
                    f"path {self.name!r}: move {t} ({ACTION_ARROWS[int(a)]}) from "
                    f"{self.room.cell(s)} collides"
                )
            s = s2
            states.append(s)
        return np.array(states, dtype=np.int64)

    @property
    def cells(self) -> np.ndarray:
        """``int64[T + 1, 2]``: the visited cells (x, y)."""
        return np.array([self.room.cell(s) for s in self.states], dtype=np.int64)

    @cached_property
    def xi(self) -> np.ndarray:
        """``float64[T + 1, 2]``: xi = [xi_1; xi_2] at every visited cell (Sec. II); computed
        once per path, read-only."""
        xi = feature_sequence(self.room, self.states, self.metric, self.room.state(*self.start))
        xi.flags.writeable = False
        return xi

    @property
    def length(self) -> int:
        """T, the number of moves."""
        return int(len(self.actions))

    def M(self, **kwargs) -> float:
        """M of eqs. (1)-(3) on :attr:`xi`, split at the half point (SPEC §3); keyword
        arguments go to :func:`invariant_feature` (``singular_handling``, ``ridge_eps``)."""
        return invariant_feature(self.xi, **kwargs)

    @property
    def arrows(self) -> str:
        """The action sequence as arrows, e.g. ``"←←↑↑"``."""
        return action_arrows(self.actions)


def make_path(room: Room, start, actions, name: str = "path", metric: str = "euclidean"):
    """A :class:`GridPath`, checked to be collision free."""
    path = GridPath(
        name, room, (int(start[0]), int(start[1])), np.asarray(actions, np.int64), metric
    )
    path.states  # noqa: B018 - raises on a collision
    return path


def mirror_actions(actions) -> np.ndarray:
    """The mirror image of a move sequence about a vertical line: left and right swap."""
    return np.array([_MIRROR[int(a)] for a in actions], dtype=np.int64)


def _cells(start, actions) -> list[tuple[int, int]]:
    out = [tuple(start)]
    for a in actions:
        dx, dy = _DELTA[int(a)]
        out.append((out[-1][0] + dx, out[-1][1] + dy))
    return out


# ---------------------------------------------------------------------------------------
# Affine maps
# ---------------------------------------------------------------------------------------
def affine_fit(xi_from, xi_to) -> tuple[np.ndarray, np.ndarray, float]:
    """Least-squares affine map with ``xi_to ≈ xi_from @ A.T + c``.

    Returns ``(A, c, residual)``, the residual the largest absolute error; a residual of 0
    (to rounding) means the two sequences are exactly affinely related (Sec. II, Fig. 3)."""
    X = np.asarray(xi_from, dtype=np.float64)
    Y = np.asarray(xi_to, dtype=np.float64)
    design = np.c_[X, np.ones(len(X))]
    coef, *_ = np.linalg.lstsq(design, Y, rcond=None)
    A, c = coef[:-1].T, coef[-1]
    residual = float(np.abs(design @ coef - Y).max())
    return A, c, residual


def random_affine(rng: np.random.Generator, d: int = 2, min_singular: float = 0.1):
    """A random invertible ``A`` (``d x d``, entries N(0, 1), smallest singular value at least
    ``min_singular``) and offset ``c`` (N(0, 10^2)), for the invariance check of Sec. II."""
    while True:
        A = rng.normal(size=(d, d))
        if np.linalg.svd(A, compute_uv=False).min() >= min_singular:
            return A, rng.normal(scale=10.0, size=d)


# ---------------------------------------------------------------------------------------
# Fig. 3
# ---------------------------------------------------------------------------------------
def figure_3_room(events=FIG3_EVENTS, actions=FIG3_ACTIONS, start=FIG3_START) -> Room:
    """The room of Figs. 3 and 4: for each event (t, direction) an obstacle two cells from
    the red path's cell t, and its mirror image one cell from the blue path's cell t."""
    red = _cells(start, actions)
    blue = _cells(start, mirror_actions(actions))
    obstacles = []
    for t, d in events:
        dx, dy = _DELTA[d]
        obstacles.append((red[t][0] + 2 * dx, red[t][1] + 2 * dy))
        mx, my = _DELTA[_MIRROR[d]]
        obstacles.append((blue[t][0] + mx, blue[t][1] + my))
    if len(set(obstacles)) != len(obstacles) or set(obstacles) & set(red + blue):
        raise ValueError("the events put two obstacles on one cell or an obstacle on a path")
    return Room(FIG3_ROOM_SIZE, np.array(sorted(obstacles)), start=tuple(start))


def figure_3_paths(metric: str = "euclidean") -> tuple[Room, GridPath, GridPath]:
    """Fig. 3: the room and the two symmetric paths (red, blue).

    Their xi_1 sequences are equal and ``xi_2(blue) = 2 xi_2(red) - 8`` at every cell
    (checked here), so M_1 = M_2."""
    room = figure_3_room()
    red = make_path(room, FIG3_START, FIG3_ACTIONS, "red (Fig. 3)", metric)
    blue = make_path(room, FIG3_START, mirror_actions(FIG3_ACTIONS), "blue (Fig. 3)", metric)
    xr, xb = red.xi, blue.xi
    if not (np.allclose(xr[:, 0], xb[:, 0]) and np.allclose(xb[:, 1] - 8, 2 * (xr[:, 1] - 8))):
        raise AssertionError("the Fig. 3 construction lost its affine relation")
    return room, red, blue


# ---------------------------------------------------------------------------------------
# Fig. 4
# ---------------------------------------------------------------------------------------
def walk_around(actions, at: int, width: int, height: int, side: int) -> np.ndarray:
    """``actions`` with a rectangular loop inserted after move ``at``: ``width`` moves
    towards ``side`` (LEFT or RIGHT), ``height`` moves up, ``width`` back and ``height`` down,
    ending on the cell it left (a "walk around" in the middle of traveling, Sec. II)."""
    if side not in (LEFT, RIGHT):
        raise ValueError("side must be LEFT or RIGHT")
    if width < 1 or height < 1:
        raise ValueError("a walk-around needs width >= 1 and height >= 1")
    back = _MIRROR[side]
    loop = [side] * width + [UP] * height + [back] * width + [DOWN] * height
    acts = [int(a) for a in actions]
    return np.array(acts[:at] + loop + acts[at:], dtype=np.int64)


def figure_4_paths(
    shorter=(1, 1),
    longer=(2, 2),
    shift: int = 0,
    shorter_on: str = "red",
    longer_on: str = "blue",
    metric: str = "euclidean",
) -> tuple[Room, GridPath, GridPath]:
    """Fig. 4: the shorter (red dashed, M_4) and the longer (blue dashed, M_3) walk-around
    paths in the room of Fig. 3.

    ``shorter`` and ``longer`` are the loops' ``(width, height)``; each loop leaves its base
    path (``"red"`` or ``"blue"`` of Fig. 3) at the base path's half point moved by
    ``shift`` cells, towards the middle of the room."""
    room = figure_3_room()
    at = half_split(len(FIG3_ACTIONS) + 1) + shift
    out = []
    for name, (w, h), base in (
        ("shorter walk-around (Fig. 4)", shorter, shorter_on),
        ("longer walk-around (Fig. 4)", longer, longer_on),
    ):
        if base == "red":
            acts, side = FIG3_ACTIONS, RIGHT
        elif base == "blue":
            acts, side = mirror_actions(FIG3_ACTIONS), LEFT
        else:
            raise ValueError(f"base path {base!r} is not 'red' or 'blue'")
        out.append(make_path(room, FIG3_START, walk_around(acts, at, w, h, side), name, metric))
    return room, out[0], out[1]


def figure_4_relations(M1: float, M3: float, M4: float) -> dict[str, bool]:
    """The relations of Sec. II between M_1 (no walk-around), M_3 (longer) and M_4 (shorter).

    ``first``: |M1 - M3| > |M1 - M4| (the shorter walk-around is more like no walk-around).
    ``second_printed``: |M1 - M4| < |M3 - M4|, as printed. ``second_numbers``:
    |M1 - M4| > |M3 - M4|, the direction the paper's own printed values satisfy and its
    sentence ("existence of walk around movement makes greater distinction than the
    difference of length") describes."""
    return {
        "first": abs(M1 - M3) > abs(M1 - M4),
        "second_printed": abs(M1 - M4) < abs(M3 - M4),
        "second_numbers": abs(M1 - M4) > abs(M3 - M4),
    }


#: Loop sizes (width, height) tried by :func:`figure_4_sweep`.
SWEEP_LOOPS = ((1, 1), (1, 2), (2, 1), (2, 2), (1, 3), (3, 1), (2, 3), (3, 2), (3, 3))


def _ridge_label(eps: float) -> str:
    """``"ridge 1e-3"`` for eps = 10**-3 (powers of ten written as in SPEC §3)."""
    k = round(float(np.log10(eps)))
    return f"ridge 1e{k}" if np.isclose(eps, 10.0**k) else f"ridge {eps:g}"


def figure_4_sweep(
    shifts=(-2, -1, 0, 1, 2),
    loops=SWEEP_LOOPS,
    singular=(("pinv", 1e-3), ("ridge", 1e-6), ("ridge", 1e-3), ("ridge", 1e-1)),
):
    """Re-test the Fig. 4 relations over variants: every pair of loop sizes with the longer
    loop strictly longer (more moves), on the same or on the mirrored base path, at every
    ``shift`` of the half point, for each inverse of eq. (1) (pinv, ridge eps).

    Returns a :class:`pandas.DataFrame` with one row per variant: the loops, bases, shift,
    singular handling, M1, M3, M4 and the three relations of :func:`figure_4_relations`."""
    import pandas as pd

    _, red, _ = figure_3_paths()
    rows = []
    for shift in shifts:
        for s in loops:
            for lg in loops:
                if 2 * (lg[0] + lg[1]) <= 2 * (s[0] + s[1]):
                    continue
                for bases in (("red", "blue"), ("red", "red"), ("blue", "blue")):
                    try:
                        _, p4, p3 = figure_4_paths(s, lg, shift, *bases)
                        xi3, xi4 = p3.xi, p4.xi
                    except ValueError:  # a loop that would hit an obstacle or a wall
                        continue
                    for mode, eps in singular:
                        kw = {"singular_handling": mode, "ridge_eps": eps}
                        M1 = red.M(**kw)
                        M3 = invariant_feature(xi3, **kw)
                        M4 = invariant_feature(xi4, **kw)
                        rel = figure_4_relations(M1, M3, M4)
                        rows.append(
                            {
                                "shorter": f"{s[0]}x{s[1]}",
                                "longer": f"{lg[0]}x{lg[1]}",
                                "bases": "/".join(bases),
                                "shift": shift,
                                "inverse": "pinv" if mode == "pinv" else _ridge_label(eps),
                                "M1": M1,
                                "M3": M3,
                                "M4": M4,
                                **rel,
                            }
                        )
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------
# Variants of eq. (1), for the discussion of the printed magnitudes (SPEC §3 note)
# ---------------------------------------------------------------------------------------
#: Variants of eq. (1) tried against the paper's printed magnitudes.
M_VARIANTS = (
    "eq. (1), pinv",
    "eq. (1), ridge 1e-6",
    "eq. (1), ridge 1e-3",
    "eq. (1), ridge 1e-1",
    "unnormalised covariances, pinv",
    "no square root, pinv",
    "no square root, ridge 1e-3",
)


def m_variant(xi, variant: str) -> float:
    """M of ``xi`` under one of :data:`M_VARIANTS` (half-point split, SPEC §3).

    The eq. (1) variants call :func:`invariant_feature`. "unnormalised covariances" uses
    sum_t (xi_t - mu)(xi_t - mu)^T without the 1/k of eq. (3); "no square root" is M^2."""
    xi = np.asarray(xi, dtype=np.float64)
    if variant not in M_VARIANTS:
        raise ValueError(f"variant {variant!r} is not one of {M_VARIANTS}")
    inverse = variant.split(", ")[1]
    kw = {"singular_handling": "pinv"}
    if inverse.startswith("ridge"):
        kw = {"singular_handling": "ridge", "ridge_eps": float(inverse.split()[1])}
    if variant.startswith("unnormalised"):
        split = half_split(len(xi))
        a, b = xi[:split], xi[split:]
        S = (a - a.mean(0)).T @ (a - a.mean(0)) + (b - b.mean(0)).T @ (b - b.mean(0))
        delta = a.mean(0) - b.mean(0)
        return float(
            np.sqrt(max(delta @ np.linalg.pinv(S, rcond=1e-10, hermitian=True) @ delta, 0))
        )
    M = invariant_feature(xi, **kw)
    return M * M if variant.startswith("no square root") else M


def m_table(paths, variants=M_VARIANTS):
    """M of every path under every variant: a :class:`pandas.DataFrame` with columns path
    (index), length (moves), variant, M."""
    import pandas as pd

    rows = []
    for i, p in enumerate(paths):
        xi = p.xi
        for v in variants:
            rows.append({"path": i, "length": p.length, "variant": v, "M": m_variant(xi, v)})
    return pd.DataFrame(rows)


def random_paths(
    rng: np.random.Generator,
    n: int,
    lengths=(6, 30),
    size: int = FIG3_ROOM_SIZE,
    n_obstacles: int = 30,
) -> list[GridPath]:
    """``n`` random self-avoiding walks from (1, 1), each in a fresh random room of the test
    room's kind (``size``, ``n_obstacles``, Sec. IV-A), of a length drawn uniformly from
    ``lengths`` (inclusive); a walk that gets stuck is redrawn. For the range of M that
    eq. (1) gives on grid paths (SPEC §3 note)."""
    out = []
    while len(out) < n:
        room = generate_room(rng, size, n_obstacles)
        T = int(rng.integers(lengths[0], lengths[1] + 1))
        s = room.start_state
        seen = {s}
        acts = []
        for _ in range(T):
            moves = [a for a in range(4) if room.step(s, a)[0] not in seen]
            if not moves:
                break
            a = int(rng.choice(moves))
            s = room.step(s, a)[0]
            seen.add(s)
            acts.append(a)
        if len(acts) == T:
            out.append(make_path(room, room.start, acts, f"random walk {len(out)}"))
    return out


def singular_example() -> GridPath:
    """A straight path whose two halves each keep xi_2 constant (SPEC §3): ten moves right
    along y = 8 of an otherwise empty room, with obstacles right above the second half, so
    xi_2 = 8 on the first half and 6 on the second. Sigma_a + Sigma_b has rank 1 and
    mu_a - mu_b is *not* in its range: the pseudo-inverse ignores the xi_2 step, a ridge
    turns it into a term 2 / sqrt(eps)."""
    start, T = (3, 8), 10
    split = half_split(T + 1)
    obstacles = [(start[0] + t, 9) for t in range(split, T + 1)]
    room = Room(FIG3_ROOM_SIZE, np.array(obstacles), start=start)
    path = make_path(room, start, [RIGHT] * T, "straight path (singular covariance)")
    xi2 = path.xi[:, 1]
    if not (np.all(xi2[:split] == xi2[0]) and np.all(xi2[split:] == xi2[-1])):
        raise AssertionError("the singular example lost its constant halves")
    return path
