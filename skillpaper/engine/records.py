"""The records the kernels take, and the kernel code of every option string.

A kernel takes a handful of typed records (:class:`typing.NamedTuple`, which numba passes
as plain tuples, so ``cache=True`` works) instead of a long list of loose scalars:

- :class:`Grid`: the room (blocked cells, width, start, goal, rewards, xi_2 of every cell);
- :class:`Schedule`: episodes, step limit, alpha, gamma and the temperature schedule;
- :class:`SkillRule`: the proposed method's settings (beta, rho, r_p, Q_Lambda's initial
  value, the ablation switches and the [choice] codes of the skill update);
- :class:`SkillTable`: the skills of a trial (actions, lengths, M_Lambda);
- :class:`MacroRule`: the two open details of the macro-action rival (SPEC §10);
- :class:`OptionTable`: the options of a trial (action per state, areas, local goals);
- :class:`EpisodeLog`: the per-episode output arrays, the visit counts and the episode in
  which each state-action pair was first tried (:func:`_count_action` keeps both).

Each record has one constructor from the config (or the trial). :func:`kernel_code` turns
an option string into the integer a kernel branches on; :data:`KERNEL_CODES` is the one
table of those codes, so a kernel never sees a string and two codes cannot be swapped
silently: tests and callers build records by field name.

The control array
    Every experiment kernel also takes ``control``, an ``int64[2]`` array (see
    :func:`new_control`): ``control[STOP]`` is read once at the start of every episode and,
    when non-zero, the kernel returns at once (the episodes not run keep the values the
    output arrays had); ``control[EPISODES_DONE]`` is incremented after every episode. A
    caller that runs kernels on threads can give each experiment a row of one
    ``(n_experiments, 2)`` array: setting column ``STOP`` to 1 stops every running and
    every not yet started kernel within one episode, and the sum of column
    ``EPISODES_DONE`` is the number of episodes completed so far (each kernel writes only
    its own row, so the counts need no lock). A zero control array changes no result.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = [
    "METRICS",
    "DTYPES",
    "KERNEL_CODES",
    "kernel_code",
    "Grid",
    "reward_params",
    "Schedule",
    "SkillRule",
    "SkillTable",
    "MacroRule",
    "OptionTable",
    "EpisodeLog",
    "VISIT_DTYPES",
    "STOP",
    "EPISODES_DONE",
    "new_control",
]

#: The per-episode metrics of a run, in the order of every results file, and their dtypes:
#: the one home of both (the engine allocates the arrays; the results container, its file
#: checks and the memory estimate read them here).
METRICS = ("steps", "returns", "collisions", "intrinsic", "executions")
DTYPES = {
    "steps": np.int32,
    "returns": np.float64,
    "collisions": np.int32,
    "intrinsic": np.float64,
    "executions": np.int32,
}
#: The dtypes of :class:`EpisodeLog`'s two ``[state, action]`` tables: the one home of both
#: (the engine allocates them; the results container and its file checks read them here).
VISIT_DTYPES = {"visits": np.int64, "first_tried": np.int32}

# --- kernel codes (module constants, frozen into the compiled kernels) ---------------------
REWARD_ADDITIVE, REWARD_EXCLUSIVE = 0, 1
METRIC_EUCLIDEAN, METRIC_MANHATTAN = 0, 1
PINV, RIDGE = 0, 1
SPLIT_FLOOR, SPLIT_CEIL = 0, 1
ORIGIN_EPISODE, ORIGIN_SKILL = 0, 1
FIXED_LENGTH, UNTIL_DEVIATION = 0, 1
PARTIAL_SEQUENCE, PARTIAL_ZERO = 0, 1
TERM_AREA_OR_GOAL, TERM_AREA_EXIT = 0, 1
ACCEPT_NO_REVISIT, ACCEPT_SHORTEST, ACCEPT_OPTIMAL = 0, 1, 2
FORM_SQRT, FORM_SQUARED = 0, 1

#: The kernel code of every value of every config field a kernel branches on.
KERNEL_CODES: dict[str, dict[str, int]] = {
    "reward_rule": {"additive": REWARD_ADDITIVE, "exclusive": REWARD_EXCLUSIVE},
    "odometer_origin": {"episode_start": ORIGIN_EPISODE, "skill_start": ORIGIN_SKILL},
    "odometer_metric": {"euclidean": METRIC_EUCLIDEAN, "manhattan": METRIC_MANHATTAN},
    "singular_handling": {"pinv": PINV, "ridge": RIDGE},
    "feature_split": {"floor": SPLIT_FLOOR, "ceil": SPLIT_CEIL},
    "skill_execution": {"fixed_length": FIXED_LENGTH, "until_deviation": UNTIL_DEVIATION},
    "cut_short_intrinsic": {"partial": PARTIAL_SEQUENCE, "zero": PARTIAL_ZERO},
    "option_termination": {"area_or_goal": TERM_AREA_OR_GOAL, "area_exit": TERM_AREA_EXIT},
    "feature_form": {"sqrt": FORM_SQRT, "squared": FORM_SQUARED},
    "skill_acceptance": {
        "no_revisit": ACCEPT_NO_REVISIT,
        "shortest": ACCEPT_SHORTEST,
        "optimal": ACCEPT_OPTIMAL,
    },
}


def kernel_code(field: str, value: str) -> int:
    """The kernel code of ``value`` for config field ``field``; an unknown value raises
    ``ValueError`` naming the allowed ones."""
    table = KERNEL_CODES[field]
    if value not in table:
        raise ValueError(f"{field}={value!r} is not one of {tuple(table)}")
    return table[value]


# --- control array --------------------------------------------------------------------
STOP, EPISODES_DONE = 0, 1


def new_control(rows: int | None = None) -> np.ndarray:
    """A zeroed control array: ``int64[2]``, or ``int64[rows, 2]`` (one row an experiment)."""
    return np.zeros(2 if rows is None else (rows, 2), dtype=np.int64)


# --- records --------------------------------------------------------------------------
def reward_params(step_reward: float, collision_reward: float, goal_reward: float, rule: str):
    """Pack the reward settings for the kernels: ``[step, collision, goal, rule_code]``."""
    code = kernel_code("reward_rule", rule)
    return np.array([step_reward, collision_reward, goal_reward, code], dtype=np.float64)


class Grid(NamedTuple):
    """A room as the kernels see it.

    Fields
        blocked: ``uint8[n_states]``, 1 on walls and obstacles.
        width: cells per side including the walls; state ``s = y * width + x``.
        start, goal: flat states of the initial cell and the destination.
        rewards: ``float64[4]``, ``[step, collision, goal, reward_rule code]``.
        range_sum: ``float64[n_states]``, xi_2 of every cell (0 on blocked cells).
        action_success: probability that an action moves in its own direction (SPEC §10);
            1.0, the paper's deterministic moves, makes no random draw.
    """

    blocked: np.ndarray
    width: int
    start: int
    goal: int
    rewards: np.ndarray
    range_sum: np.ndarray
    action_success: float = 1.0

    @classmethod
    def from_room(cls, room, config) -> Grid:
        """The grid of ``room`` with the rewards of ``config``."""
        return cls(
            room.blocked,
            int(room.width),
            int(room.start_state),
            int(room.goal_state),
            reward_params(
                config.step_reward, config.collision_reward, config.goal_reward,
                config.reward_rule,
            ),
            room.range_sum,
            float(getattr(config, "action_success", 1.0)),
        )  # fmt: skip


class Schedule(NamedTuple):
    """How long and how fast a learner learns.

    Fields
        episodes: episodes of the run (of an acquisition room: its budget).
        max_steps: step limit of an episode.
        alpha, gamma: learning and discount rates of eqs. (4)-(6).
        tau0, tau_decay, tau_origin: the temperature tau = tau0 exp(-(e + tau_origin) /
            tau_decay) of episode e (Sec. IV-A; origin SPEC §7).
    """

    episodes: int
    max_steps: int
    alpha: float
    gamma: float
    tau0: float
    tau_decay: float
    tau_origin: int

    @classmethod
    def from_config(cls, config, episodes: int | None = None) -> Schedule:
        """The schedule of ``config``; ``episodes`` overrides ``config.episodes`` (the skill
        acquisition passes ``config.skill_episodes``)."""
        return cls(
            int(config.episodes if episodes is None else episodes),
            int(config.max_steps),
            float(config.alpha),
            float(config.gamma),
            float(config.tau0),
            float(config.tau_decay),
            int(config.tau_episode_origin),
        )


class SkillRule(NamedTuple):
    """The settings of the proposed method (Sec. III, eqs. (5)-(8); SPEC §2, §3, §6).

    Fields
        beta: bias intensity of eq. (8).
        rho, r_p: scale and peak of the intrinsic reward, eq. (7).
        qlam_init: initial Q_Lambda(s, Lambda).
        use_extrinsic, use_bootstrap: R_Lambda and gamma^T max Q in the target of eq. (5).
        odo_origin, odo_metric: codes of ``odometer_origin`` and ``odometer_metric``.
        singular_mode, ridge_eps, rcond: inverse of eq. (1) (``singular_handling``).
        split_rule: code of ``feature_split``.
        exec_rule: code of ``skill_execution``.
        partial_rule: code of ``cut_short_intrinsic``.
        form: code of ``feature_form`` (eq. (1) as printed, or its square; SPEC §10).
        centre_intrinsic: remedy ``intrinsic_centred`` (SPEC §11): r_int in eq. (5) minus
            its running mean over the experiment's skill executions.
        temper_bias: remedy ``bias_tempered`` (SPEC §11): the bias of eq. (8) times
            tau / tau0.
    """

    beta: float
    rho: float
    r_p: float
    qlam_init: float
    use_extrinsic: bool
    use_bootstrap: bool
    odo_origin: int
    odo_metric: int
    singular_mode: int
    ridge_eps: float
    rcond: float
    split_rule: int
    exec_rule: int
    partial_rule: int
    form: int = FORM_SQRT
    centre_intrinsic: bool = False
    temper_bias: bool = False

    @classmethod
    def from_config(cls, config) -> SkillRule:
        """The rule of ``config``: the only place its option strings become codes."""
        return cls(
            float(config.beta),
            float(config.rho),
            float(config.r_p),
            float(config.skill_value_init),
            bool(config.skill_value_extrinsic),
            bool(config.skill_value_bootstrap),
            kernel_code("odometer_origin", config.odometer_origin),
            kernel_code("odometer_metric", config.odometer_metric),
            kernel_code("singular_handling", config.singular_handling),
            float(config.ridge_eps),
            float(config.pinv_rcond),
            kernel_code("feature_split", config.feature_split),
            kernel_code("skill_execution", config.skill_execution),
            kernel_code("cut_short_intrinsic", config.cut_short_intrinsic),
            kernel_code("feature_form", config.feature_form),
            bool(config.intrinsic_centred),
            bool(config.bias_tempered),
        )


class SkillTable(NamedTuple):
    """The skills of a trial in kernel form.

    Fields
        actions: ``int64[n_skills, max T]``; ``actions[k, :lengths[k]]`` is A_Lambda of
            skill k (zero-padded).
        lengths: ``int64[n_skills]``, T_Lambda.
        M: ``float64[n_skills]``, M_Lambda.
    """

    actions: np.ndarray
    lengths: np.ndarray
    M: np.ndarray

    @classmethod
    def from_skills(cls, skills) -> SkillTable:
        """The table of a sequence of :class:`~skillpaper.engine.skills.Skill` (or of any
        objects with ``actions`` and ``M``)."""
        lengths = np.array([len(sk.actions) for sk in skills], dtype=np.int64)
        actions = np.zeros((len(skills), lengths.max()), dtype=np.int64)
        for i, sk in enumerate(skills):
            actions[i, : lengths[i]] = sk.actions
        M = np.array([sk.M for sk in skills], dtype=np.float64)
        return cls(actions, lengths, M)


class MacroRule(NamedTuple):
    """The two details of the macro-action rival that SPEC §10 leaves open.

    Fields
        max_over_macros: the SMDP max of every bootstrap ranges over the primitives and the
            macro-actions (True) or over the four primitives only (``macro_max_over_macros``).
        primitive_updates: every primitive step inside a macro-action also updates its own
            value by eq. (4) (``macro_primitive_updates``).
    """

    max_over_macros: bool = True
    primitive_updates: bool = False

    @classmethod
    def from_config(cls, config) -> MacroRule:
        """The rule of ``config``."""
        return cls(bool(config.macro_max_over_macros), bool(config.macro_primitive_updates))


class OptionTable(NamedTuple):
    """The options of a trial in kernel form (SPEC §5).

    Fields
        action: ``int64[n_states, n_policies]``, the action option k takes in state s (the
            option of the area of s); -1 on walls.
        area: ``int64[n_states]``, area index of each interior state (-1 on walls).
        local_goal: ``uint8[n_states]``, 1 on each area's local goal.
        termination: code of ``option_termination``.
        interruption: ``option_interruption`` (SPEC §5, §10): stop an option when another
            choice is worth more; False runs every option to its termination.
    """

    action: np.ndarray
    area: np.ndarray
    local_goal: np.ndarray
    termination: int
    interruption: bool = True

    @classmethod
    def from_options(cls, options) -> OptionTable:
        """The table of an :class:`~skillpaper.engine.options.Options`."""
        return cls(options.by_state, options.area, options.local_goal, int(options.termination))


class EpisodeLog(NamedTuple):
    """The output arrays an experiment kernel fills, one entry per episode.

    Fields
        steps: int32, steps of the episode.
        returns: float64, undiscounted extrinsic return.
        collisions: int32, collisions.
        intrinsic: float64, mean r_int per skill execution (NaN if none; proposed only).
        executions: int32, skill executions (proposed) or steps inside options (options).
        visits: ``int64[n_states, 4]``, primitive actions taken in each state (summed over
            the experiment).
        first_tried: ``int32[n_states, 4]``, the episode (1-based) in which each primitive
            action was first taken in each state, 0 if never: the pairs tried in the first
            e episodes are those with ``1 <= first_tried <= e``.
    """

    steps: np.ndarray
    returns: np.ndarray
    collisions: np.ndarray
    intrinsic: np.ndarray
    executions: np.ndarray
    visits: np.ndarray
    first_tried: np.ndarray

    @classmethod
    def allocate(cls, episodes: int, n_states: int) -> EpisodeLog:
        """Zeroed arrays (``intrinsic`` NaN) for ``episodes`` episodes in a room of
        ``n_states`` flat states."""
        return cls(
            np.zeros(episodes, dtype=np.int32),
            np.zeros(episodes, dtype=np.float64),
            np.zeros(episodes, dtype=np.int32),
            np.full(episodes, np.nan, dtype=np.float64),
            np.zeros(episodes, dtype=np.int32),
            np.zeros((n_states, 4), dtype=VISIT_DTYPES["visits"]),
            np.zeros((n_states, 4), dtype=VISIT_DTYPES["first_tried"]),
        )


@njit(cache=True, nogil=True, inline="always")
def _count_action(visits, first_tried, s, a, e):
    """Count primitive action ``a`` taken in state ``s`` in episode ``e`` (0-based):
    ``visits[s, a] += 1``, and ``first_tried[s, a] = e + 1`` the first time (the tables of
    :class:`EpisodeLog`, zeroed at the start of the experiment). Changes nothing else: the
    learning is the same with or without it.

    Branch-free on purpose: ``first_tried[s, a]`` is 0 while ``visits[s, a]`` is, so adding
    (e + 1) exactly when ``visits[s, a] == 0`` sets it the first time and never again (the
    same numbers as an ``if``). With the ``if``, the calling loops ran about 25 % slower per
    step (Q-learning, measured against no counting at all; likely numba then keeps the two
    arrays' reference counting inside the loop); branch-free, the counting costs a few %."""
    v = visits[s, a]
    first_tried[s, a] += (v == 0) * (e + 1)
    visits[s, a] = v + 1
