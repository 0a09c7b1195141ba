"""All settings of a reproduction in one frozen, validated dataclass.

Every field carries a docstring naming where it comes from: a section of the paper
("Sec. IV-A") or an item of the project's specification ("SPEC §2", tagged [paper] or
[choice]). Variants are made with :func:`dataclasses.replace`, which re-runs validation::

    from dataclasses import replace
    cfg = replace(PaperConfig(), beta=0.0)

Invalid values raise :class:`ValueError` naming the field and what is allowed; nothing is
clamped.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, fields

__all__ = ["PaperConfig", "CHOICES", "SettingError", "corner_path_length"]

#: Allowed values of every string-valued [choice] field.
CHOICES: dict[str, tuple[str, ...]] = {
    "reward_rule": ("additive", "exclusive"),
    "odometer_origin": ("episode_start", "skill_start"),
    "odometer_metric": ("euclidean", "manhattan"),
    "singular_handling": ("pinv", "ridge"),
    "feature_split": ("floor", "ceil"),
    "skill_execution": ("fixed_length", "until_deviation"),
    "cut_short_intrinsic": ("partial", "zero"),
    "skill_acceptance": ("optimal", "no_revisit", "shortest"),
    "option_termination": ("area_or_goal", "area_exit"),
    "skill_source": ("acquired", "random", "other_goal"),
    "goal_placement": ("fixed", "random"),
    "feature_form": ("sqrt", "squared"),
}
#: Allowed values of ``layout`` (validated on their own: the four-rooms layout needs its own
#: room size, so it is not one of the drop-in alternatives of :data:`CHOICES`).
LAYOUTS = ("random_obstacles", "four_rooms")

#: The 13 x 13 map of the rooms example (Sutton, Precup & Singh 1999), rows from the
#: top, ``w`` a wall: 104 free cells in rooms of 25, 30, 25 and 20 cells and 4 hallways. The
#: same map as public reimplementations (e.g. jeanharb/option_critic ``fourrooms.py``).
FOUR_ROOMS_MAP = (
    "wwwwwwwwwwwww",
    "w     w     w",
    "w     w     w",
    "w           w",
    "w     w     w",
    "w     w     w",
    "ww wwww     w",
    "w     www www",
    "w     w     w",
    "w     w     w",
    "w           w",
    "w     w     w",
    "wwwwwwwwwwwww",
)
#: The hallways as (row, column) of :data:`FOUR_ROOMS_MAP`, counted from the top-left wall
#: cell: upper (3, 6), left (6, 2), right (7, 9), lower (10, 6).
FOUR_ROOMS_HALLWAYS = ((3, 6), (6, 2), (7, 9), (10, 6))


def corner_path_length(size: int) -> int:
    """Moves of a shortest path from (1, 1) to (size, size) with no obstacle in the way:
    2 (size - 1). In the acquisition room the cells along the wall are never obstacles
    (SPEC §1), so this is the length T_Lambda of an optimal skill
    (:attr:`PaperConfig.skill_length`); in the test room it is the Manhattan distance from
    the start to the far corner."""
    return 2 * (int(size) - 1)


def four_rooms_cell(row: int, column: int) -> tuple[int, int]:
    """The engine's cell (x, y) of (row, column) of :data:`FOUR_ROOMS_MAP`.

    Convention: the map's row 0 is its top wall and column 0 its left wall, as printed (and
    as in the map of Sutton, Precup & Singh 1999); the engine counts x = column to the right and
    y = 12 - row upwards, so the interior is 1..11 on both axes, (1, 1) the lower-left free
    cell and (1, 11) the upper-left corner, where the rooms example starts."""
    n = len(FOUR_ROOMS_MAP)
    if not (0 <= row < n and 0 <= column < n):
        raise ValueError(f"(row, column)={(row, column)} is outside the 13 x 13 map")
    return int(column), int(n - 1 - row)


def four_rooms_wall(cell: tuple[int, int]) -> bool:
    """Whether the engine cell (x, y) is a wall (or outside) of :data:`FOUR_ROOMS_MAP`."""
    x, y = cell
    n = len(FOUR_ROOMS_MAP)
    return not (0 <= x < n and 0 <= y < n) or FOUR_ROOMS_MAP[n - 1 - y][x] == "w"


@dataclass(frozen=True)
class PaperConfig:
    """Settings of the paper's experiment (Sec. IV-A) and of every interpretation (SPEC).

    Defaults are the paper's values where it gives them and the project's documented
    choice where it does not.
    """

    # --- 1. Grid world -------------------------------------------------------------
    room_size: int = 15
    """Interior cells per side of the test room; start (1,1), goal (room_size, room_size).
    Sec. IV-A, SPEC §1 [paper]."""
    n_obstacles: int = 30
    """Obstacles in the test room, on cells 2..room_size-1 of both axes. SPEC §1 [choice]
    (the paper says "multiple")."""
    goal_reward: float = 5.0
    """Extrinsic reward at the destination. Sec. IV-A [paper]."""
    collision_reward: float = -1.0
    """Extrinsic reward for a collision with a wall or obstacle. Sec. IV-A [paper]."""
    step_reward: float = -0.1
    """Extrinsic reward for each action execution. Sec. IV-A [paper]."""
    reward_rule: str = "additive"
    """How the three rewards combine. ``"additive"``: every action costs ``step_reward``, a
    collision adds ``collision_reward``, entering the goal adds ``goal_reward``;
    ``"exclusive"``: a step earns exactly one of them (goal, else collision, else step).
    SPEC §1 [choice]."""

    start_x: int = 1
    """x of the test room's initial cell, in 1..room_size. Sec. IV-A [paper]: (1,1). Beyond
    the paper (SPEC §10) it can move; skills are still acquired from (1,1) to (5,5)."""
    start_y: int = 1
    """y of the test room's initial cell, in 1..room_size. Sec. IV-A [paper]: (1,1)."""
    goal_x: int = 0
    """x of the destination s_d, in 1..room_size; 0 means room_size (Sec. IV-A [paper]:
    (15,15) in the 15 x 15 room). SPEC §10."""
    goal_y: int = 0
    """y of the destination s_d, in 1..room_size; 0 means room_size. SPEC §10."""
    goal_placement: str = "fixed"
    """``"fixed"``: the destination is (goal_x, goal_y); ``"random"``: each trial draws it
    uniformly from the free cells that the start can reach (other than the start), after its
    obstacles. Beyond the paper (goal-placement study), SPEC §10."""
    # --- 2. Sensors and feature vector ------------------------------------------------
    sensor_range: int = 2
    """Cells each of the four range sensors detects. Sec. IV-A [paper]."""
    odometer_origin: str = "episode_start"
    """Origin of the odometer xi_1: the episode's initial cell or the cell where the current
    skill started. SPEC §2 [choice]."""
    odometer_metric: str = "euclidean"
    """Metric of the odometer xi_1: ``"euclidean"`` or ``"manhattan"``. SPEC §2 [choice]."""

    # --- 3. Affine invariant feature ------------------------------------------------
    singular_handling: str = "pinv"
    """Inverse of Sigma_a + Sigma_b in eq. (1): Moore-Penrose ``"pinv"`` or ``"ridge"``
    (Sigma_a + Sigma_b + ridge_eps * I). SPEC §3 [choice]."""
    ridge_eps: float = 1e-3
    """Ridge added to the covariance when ``singular_handling == "ridge"``. SPEC §3
    [choice]; the sensitivity chapter sweeps 1e-6, 1e-3, 1e-1."""
    feature_split: str = "floor"
    """Where "the half point of the skill" (Sec. IV-A) cuts the T+1 readings of an execution:
    Xi_a = the first floor(T/2) (``"floor"``) or the first T+1-floor(T/2) (``"ceil"``).
    SPEC §3 [choice]."""
    feature_form: str = "sqrt"
    """The invariant feature the proposed method compares (M of an execution and M_Lambda of
    a skill): eq. (1) as printed, a square root (``"sqrt"``), or its square, the quadratic form
    without the root (``"squared"``): a hypothesis about the magnitudes the paper prints
    (M = -70.47, -31.25 and -39.85), never a fix. SPEC §3, §10."""
    pinv_rcond: float = 1e-10
    """Eigenvalues below ``pinv_rcond * largest`` count as zero in the pseudo-inverse.
    SPEC §3 [choice]."""

    # --- 4. Skills --------------------------------------------------------------------
    n_skills: int = 5
    """Skills (and option policies) acquired per trial. Sec. IV-A [paper]."""
    skill_room_size: int = 5
    """Interior cells per side of an acquisition room; goal (5,5). Sec. IV-A [paper],
    size SPEC §4 [choice]."""
    skill_room_obstacles: int = 5
    """Obstacles in an acquisition room. Sec. IV-A [paper]."""
    skill_episodes: int = 300
    """Q-learning budget per acquisition room before a fresh room is drawn. SPEC §4
    [choice]."""
    skill_acceptance: str = "optimal"
    """When acquisition stops: the greedy policy is optimal in every free cell that can reach
    the goal, checked against the room's BFS distances (``"optimal"``, Sec. IV-A: "optimal
    policy"); or earlier, at the first greedy rollout that reaches the goal without revisiting
    a cell (``"no_revisit"``) or along a shortest path (``"shortest"``). SPEC §4 [choice]."""
    skill_source: str = "acquired"
    """Where skills come from: ``"acquired"`` (Sec. IV-A), ``"random"`` (random action
    sequences of the acquired lengths, M_Lambda kept) or ``"other_goal"`` (acquired for the
    goal (skill_room_size, 1) instead). Ablation, SPEC §4 [choice]."""

    # --- 5. Options baseline ------------------------------------------------------------
    option_termination: str = "area_or_goal"
    """An option stops on leaving its area or reaching the area's local goal
    (``"area_or_goal"``), or only on leaving its area (``"area_exit"``). SPEC §5 [choice]."""
    options_share_rooms: bool = True
    """Options are built from the same acquisition rooms as the skills. SPEC §5 [choice]."""
    option_interruption: bool = True
    """Interruption of options (Sec. IV-A [paper]: "interruption ... applied"): a running
    option stops when another choice is worth more. False runs every option to its
    termination (an ablation beyond the paper, SPEC §10)."""

    # --- 6. Proposed method ----------------------------------------------------------
    beta: float = 0.5
    """Intensity of the bias of eq. (8). Sec. IV-A [paper]."""
    rho: float = 10.0
    """Scale of the intrinsic reward, eq. (7). Sec. IV-A [paper]."""
    r_p: float = 2.0
    """Peak intrinsic reward r_p^int of eq. (7). Sec. IV-A [paper]; 0 removes r_int."""
    skill_value_init: float = 1.0
    """Initial Q_Lambda(s, Lambda) for every state-skill pair. Sec. IV-A [paper]."""
    skill_execution: str = "fixed_length"
    """A skill runs its T_Lambda steps whatever actions are chosen (``"fixed_length"``), or
    its execution ends after the first step whose chosen action is not a_Lambda(t_Lambda)
    (``"until_deviation"``, then updated as a cut-short execution). SPEC §6 [choice]."""
    cut_short_intrinsic: str = "partial"
    """r_int of an execution cut short (destination, step limit, deviation): from the partial
    sequence when both halves are non-empty (``"partial"``) or always 0 (``"zero"``).
    SPEC §6 [choice]."""
    skill_value_extrinsic: bool = True
    """Include R_Lambda of eq. (6) in the target of eq. (5). Ablation switch; True is the
    paper."""
    skill_value_bootstrap: bool = True
    """Include gamma^T max Q(s'', a'') in the target of eq. (5). Ablation switch; True is
    the paper."""

    # --- 7. Shared learning settings ----------------------------------------------------
    alpha: float = 0.2
    """Learning rate of eqs. (4) and (5). Sec. IV-A [paper]."""
    gamma: float = 0.95
    """Discount rate of eqs. (4)-(6) and (8). Sec. IV-A [paper]."""
    tau0: float = 0.2
    """Softmax temperature at episode 0: tau = tau0 * exp(-e / tau_decay). Sec. IV-A
    [paper]."""
    tau_decay: float = 200.0
    """Decay constant of the temperature schedule. Sec. IV-A [paper]."""
    tau_episode_origin: int = 0
    """Index e of the first episode in the temperature schedule (0 or 1). SPEC §7
    [choice]."""
    episodes: int = 300
    """Episodes per experiment. Sec. IV-B [paper]."""
    max_steps: int = 300
    """Step limit of an episode. Sec. IV-A [paper]."""

    # --- 10. The macro-action rival (beyond the paper) -----------------------------------
    macro_max_over_macros: bool = True
    """Macro-action rival: the SMDP max of every bootstrap, max_c Q(s', c), ranges over the
    four primitives and the trial's macro-actions (True) or over the primitives only (False).
    SPEC §10 [choice]; the book compares the method with the strongest combination of this
    and ``macro_primitive_updates``."""
    macro_primitive_updates: bool = False
    """Macro-action rival: each primitive step inside a macro-action also updates that
    primitive's value by eq. (4), as Macro-Q-learning is usually described (True), or only
    the macro-action is updated (False). SPEC §10 [choice]."""

    # --- 11. Remedies for ill-fitting skills (beyond the paper) --------------------------
    intrinsic_centred: bool = False
    """Remedy for skills that do not fit the task: the r_int entering eq. (5) is r_int minus
    its running mean over the experiment's skill executions, so that it adds no constant to
    Q_Lambda. Beyond the paper, SPEC §11 [choice]; False is the paper's method."""
    bias_tempered: bool = False
    """Remedy for skills that do not fit the task: the bias of eq. (8) times tau / tau0, so
    that its weight b / tau in the soft-max stays at its first-episode size as tau falls.
    Beyond the paper, SPEC §11 [choice]; False is the paper's method."""

    # --- 12. The rooms example (beyond the paper) ----------------------------------------
    layout: str = "random_obstacles"
    """The test room: ``"random_obstacles"``, the paper's walled square with ``n_obstacles``
    random obstacles (Sec. IV-A), or ``"four_rooms"``, the fixed layout of the rooms example
    of Sutton, Precup & Singh (1999), 11 x 11 interior cells (room_size=11, n_obstacles=0;
    its interior walls are fixed; x = map column, y = 12 - map row, so the upper-left corner
    is (1,11) and the right hallway G1 is (9,5)). Beyond the paper, SPEC §12 [choice]."""
    action_success: float = 1.0
    """Probability that an action moves the agent in its own direction; otherwise it moves
    in one of the other three, each with probability (1 - action_success) / 3 (Sutton,
    Precup & Singh 1999: 2/3, the 1/9 split). 1.0 is the paper's deterministic room
    (Sec. IV-A) and draws no random number. Beyond the paper, SPEC §12 [choice]."""

    def __post_init__(self) -> None:
        for f in fields(self):
            # numpy scalars become Python ones and a real-valued field stores a float, so
            # that beta=1 and beta=1.0 are one config (and one cache key)
            object.__setattr__(self, f.name, _normalise(f.name, getattr(self, f.name), f.type))
        for f in fields(self):
            if f.type == "int" and getattr(self, f.name) > INT_LIMIT:
                raise ValueError(
                    f"{f.name}={getattr(self, f.name)!r} must be <= {INT_LIMIT} (2**31 - 1: "
                    "counts are stored as 32-bit integers)"
                )
        _positive_int("room_size", self.room_size, minimum=3)
        eligible = max(self.room_size - 2, 0) ** 2
        _count("n_obstacles", self.n_obstacles, eligible, "room_size")
        for name in ("goal_reward", "collision_reward", "step_reward", "beta", "ridge_eps"):
            _finite(name, getattr(self, name))
        for name, allowed in CHOICES.items():
            value = getattr(self, name)
            if value not in allowed:
                raise ValueError(f"{name}={value!r} is not one of {allowed}")
        _positive_int("sensor_range", self.sensor_range, minimum=1)
        if not self.ridge_eps > 0:
            raise ValueError(f"ridge_eps={self.ridge_eps!r} must be > 0")
        if not 0 < self.pinv_rcond < 1:
            raise ValueError(f"pinv_rcond={self.pinv_rcond!r} must be in (0, 1)")
        _positive_int("n_skills", self.n_skills, minimum=0)
        _positive_int("skill_room_size", self.skill_room_size, minimum=3)
        if (
            self.room_size % self.skill_room_size != 0
            and self.n_skills > 0
            and self.layout == "random_obstacles"
        ):
            # Fig. 8: the test room is cut into areas of the acquisition room's size (nine in
            # the paper's 15 x 15 room; (room_size / skill_room_size)^2 in larger rooms).
            raise ValueError(
                f"skill_room_size={self.skill_room_size} must divide room_size="
                f"{self.room_size} so that the room splits into areas of the acquisition "
                f"room's size (Fig. 8: nine areas of 5 x 5 in the 15 x 15 room)"
            )
        _count(
            "skill_room_obstacles",
            self.skill_room_obstacles,
            (self.skill_room_size - 2) ** 2,
            "skill_room_size",
        )
        _positive_int("skill_episodes", self.skill_episodes, minimum=1)
        if not (math.isfinite(self.rho) and self.rho > 0):
            raise ValueError(f"rho={self.rho!r} must be a finite number > 0")
        if not (math.isfinite(self.r_p) and self.r_p >= 0):
            raise ValueError(f"r_p={self.r_p!r} must be a finite number >= 0")
        _finite("skill_value_init", self.skill_value_init)
        if not 0 <= self.alpha <= 1:
            raise ValueError(f"alpha={self.alpha!r} must be in [0, 1]")
        if not 0 < self.gamma <= 1:
            raise ValueError(f"gamma={self.gamma!r} must be in (0, 1]")
        if not (math.isfinite(self.tau0) and self.tau0 > 0):
            raise ValueError(f"tau0={self.tau0!r} must be a finite number > 0")
        if not self.tau_decay > 0:
            raise ValueError(f"tau_decay={self.tau_decay!r} must be > 0 (inf: constant tau)")
        if self.tau_episode_origin not in (0, 1):
            raise ValueError(f"tau_episode_origin={self.tau_episode_origin!r} must be 0 or 1")
        _positive_int("episodes", self.episodes, minimum=1)
        _positive_int("max_steps", self.max_steps, minimum=1)
        _room_fits("room_size", self.room_size)
        _room_fits("skill_room_size", self.skill_room_size)
        self._check_schedule("episodes", self.episodes)
        if self.n_skills > 0:
            self._check_schedule("skill_episodes", self.skill_episodes)
            # An acquisition episode can reach the goal (skill_room_size, skill_room_size)
            # from (1, 1) only if max_steps allows the 2 (skill_room_size - 1) moves of a
            # shortest path in an empty room; otherwise acquisition never succeeds.
            least = self.skill_length
            if self.max_steps < least:
                raise ValueError(
                    f"max_steps={self.max_steps} is too small for skill acquisition: an "
                    f"acquisition room of skill_room_size={self.skill_room_size} needs at "
                    f"least {least} steps from start to goal (or set n_skills=0)"
                )
        self._check_start_goal()
        self._check_layout()

    def _check_layout(self) -> None:
        if not (math.isfinite(self.action_success) and 0 < self.action_success <= 1):
            raise ValueError(f"action_success={self.action_success!r} must be in (0, 1]")
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout={self.layout!r} is not one of {LAYOUTS}")
        if self.layout != "four_rooms":
            return
        if self.room_size != 11 or self.n_obstacles != 0:
            raise ValueError(
                f"layout='four_rooms' is the fixed 11 x 11 map of the rooms example: set "
                f"room_size=11 (got {self.room_size}) and n_obstacles=0 (got "
                f"{self.n_obstacles})"
            )
        if self.goal_placement != "fixed":
            raise ValueError("layout='four_rooms' needs goal_placement='fixed'")
        for name, cell in (("start", self.start), ("goal", self.goal)):
            if four_rooms_wall(cell):
                raise ValueError(f"layout='four_rooms': the {name} {cell} is a wall cell")

    def _check_schedule(self, field_name: str, count: int) -> None:
        """tau = tau0 exp(-e / tau_decay) must stay > 0 over the ``count`` episodes (a
        temperature that underflows to 0 would divide by zero in the soft-max)."""
        last = self.tau(count - 1)
        if not last > 0:
            # the first episode index at which tau underflows to 0
            low, high = 0, count - 1
            while low < high:
                mid = (low + high) // 2
                if self.tau(mid) > 0:
                    low = mid + 1
                else:
                    high = mid
            raise ValueError(
                f"tau0={self.tau0!r}, tau_decay={self.tau_decay!r}: the temperature "
                f"tau0 * exp(-e / tau_decay) underflows to 0 at episode {low}, within "
                f"{field_name}={count}; raise tau_decay or lower {field_name}"
            )

    def _check_start_goal(self) -> None:
        n = self.room_size
        for name in ("start_x", "start_y"):
            if not 1 <= getattr(self, name) <= n:
                raise ValueError(f"{name}={getattr(self, name)!r} must be in [1, {n}] (room_size)")
        for name in ("goal_x", "goal_y"):
            if not 0 <= getattr(self, name) <= n:
                raise ValueError(
                    f"{name}={getattr(self, name)!r} must be in [1, {n}] (room_size), or 0 for "
                    f"room_size"
                )
        if self.goal_placement == "fixed" and self.start == self.goal:
            raise ValueError(f"the start {self.start} and the goal {self.goal} must differ")
        if self.goal_placement == "random" and (self.goal_x, self.goal_y) != (0, 0):
            raise ValueError(
                f"goal_placement='random' draws the goal; goal_x={self.goal_x} and "
                f"goal_y={self.goal_y} must be left at 0"
            )

    @property
    def start(self) -> tuple[int, int]:
        """The test room's initial cell (x, y)."""
        return (int(self.start_x), int(self.start_y))

    @property
    def skill_length(self) -> int:
        """T_Lambda of an optimal skill: the 2 (skill_room_size - 1) moves from (1, 1) to the
        acquisition room's goal (:func:`corner_path_length`)."""
        return corner_path_length(self.skill_room_size)

    @property
    def goal(self) -> tuple[int, int]:
        """The destination (x, y) under ``goal_placement="fixed"`` (0 read as room_size)."""
        n = self.room_size
        return (int(self.goal_x) or n, int(self.goal_y) or n)

    # ------------------------------------------------------------------------------
    def replace(self, **changes) -> PaperConfig:
        """A validated copy with ``changes`` applied (same as :func:`dataclasses.replace`)."""
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise ValueError(f"unknown config field(s) {unknown}; known: {field_names()}")
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """The settings as a plain ``dict`` (JSON-serialisable), in field order: the same
        dict as :func:`dataclasses.asdict` (every field is an int, float, str or bool, which
        it would copy as they are), without its recursive deep copy, which cost 0.6 ms a call
        where the cache keys every run request by it."""
        return {name: getattr(self, name) for name in _FIELD_NAMES}

    @classmethod
    def from_dict(cls, data: dict) -> PaperConfig:
        """Inverse of :meth:`to_dict`; unknown keys raise ``ValueError``."""
        return cls().replace(**data)

    def tau(self, episode: int) -> float:
        """Softmax temperature of episode ``episode`` (0-based index in the run),
        tau = tau0 * exp(-(e + origin) / tau_decay), Sec. IV-A, with origin the index of the
        first episode (SPEC §7). The settings' statement of the schedule, used to check it and
        to describe runs; the kernels compute it with the engine's
        :func:`skillpaper.engine.softmax.temperature`, which a test holds equal to this bit
        for bit."""
        origin = self.tau_episode_origin
        return self.tau0 * math.exp(-(int(episode) + origin) / self.tau_decay)


#: The field names of :class:`PaperConfig`, in order (read by :meth:`PaperConfig.to_dict`).
_FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(PaperConfig))


def field_names() -> list[str]:
    """Names of every field of :class:`PaperConfig`."""
    return list(_FIELD_NAMES)


def field_doc(name: str) -> str:
    """The docstring of field ``name`` (read from the source), for ``skillpaper config``."""
    docs = _field_docs()
    if name not in docs:
        raise ValueError(f"unknown config field {name!r}; known: {field_names()}")
    return docs[name]


@functools.cache
def _field_docs() -> dict[str, str]:
    """Field name -> its docstring, from one parse of the class's source (the source of a
    running process does not change)."""
    import ast
    import inspect

    body = ast.parse(inspect.getsource(PaperConfig)).body[0].body
    docs = {}
    for node, nxt in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(nxt, ast.Expr)
            and isinstance(nxt.value, ast.Constant)
        ):
            docs.setdefault(node.target.id, " ".join(str(nxt.value.value).split()))
    return docs


#: Largest value of an integer field: per-episode counts are stored as int32.
INT_LIMIT = 2**31 - 1

#: Largest number of cells (walls included) of a room: a state index and the tables over
#: states (Q, visits) must stay addressable; the memory they need is checked per run
#: (:func:`skillpaper.runs.resources.check_run_memory`).
ROOM_CELL_LIMIT = 2**31 - 1


def _normalise(name: str, value, annotation: str):
    """``value`` as the Python type of a field annotated ``annotation`` (numpy scalars
    converted, an int stored as float in a real-valued field); ValueError otherwise."""
    import numpy as np

    is_bool = isinstance(value, bool | np.bool_)
    if annotation == "bool":
        if is_bool:
            return bool(value)
    elif annotation == "str":
        if isinstance(value, str):
            return str(value)
    elif annotation == "int":
        if isinstance(value, int | np.integer) and not is_bool:
            return int(value)
    elif annotation == "float":
        if isinstance(value, int | float | np.integer | np.floating) and not is_bool:
            try:
                return float(value) + 0.0  # -0.0 + 0.0 is 0.0: equal configs, one cache key
            except OverflowError:
                raise ValueError(f"{name}={value!r} is too large for a float") from None
    raise ValueError(f"{name}={value!r} must be of type {annotation}")


def _room_fits(name: str, size: int) -> None:
    if (size + 2) ** 2 > ROOM_CELL_LIMIT:
        raise ValueError(
            f"{name}={size!r} is too large: a room of (size + 2)**2 cells must have at most "
            f"{ROOM_CELL_LIMIT} cells"
        )


def _positive_int(name: str, value: int, minimum: int) -> None:
    if value < minimum:
        raise ValueError(f"{name}={value!r} must be an integer >= {minimum}")


def _count(name: str, value: int, eligible: int, size_field: str) -> None:
    if not 0 <= value <= eligible:
        raise ValueError(
            f"{name}={value!r} must be in [0, {eligible}]: obstacles go only on cells not "
            f"bounding the wall, of which the room set by {size_field} has {eligible}"
        )


def _finite(name: str, value: float) -> None:
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} must be a finite number")


class SettingError(ValueError):
    """A run that its settings cannot carry out, found only while running: a skill
    acquisition that fails within ``skill_episodes``, a run too large for the memory. The
    user's settings, not a fault of skillpaper, are to change; the command line reports it
    in one line with exit status 2. A subclass of ``ValueError``, so ``except ValueError``
    still catches it."""
