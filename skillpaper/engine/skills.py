"""Skills Lambda = (A_Lambda, M_Lambda) and their acquisition (Sec. III, IV-A; SPEC §4).

A skill is acquired in a small room with destination (5, 5) and five random obstacles:
Q-learning solves the room, the learned greedy policy is executed from (1, 1), and the action
sequence A_Lambda with the invariant feature M_Lambda observed along it is stored. Five fresh
rooms give the five skills of a trial. The greedy policy of each room is kept as well: the
options baseline uses the same policies (SPEC §5 [choice]).

SPEC §4 [choice]: Q-learning (same alpha, gamma, rewards and temperature schedule as the test
task) runs until its greedy rollout reaches the goal without revisiting a cell
(``skill_acceptance="no_revisit"``) or along a shortest path (``"shortest"``), checked after
every episode, within ``skill_episodes`` episodes; otherwise a fresh room is drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..config import PaperConfig
from .environment import Room, _odometer, generate_room
from .invariant_feature import half_split, invariant_feature
from .q_learning import _greedy_policy, _greedy_rollout, _q_learning_episode
from .records import Grid, Schedule, kernel_code
from .softmax import _temperature

__all__ = ["Skill", "acquire_skill", "feature_sequence", "MAX_ROOM_DRAWS"]

#: Fresh acquisition rooms tried before acquisition gives up with an error.
MAX_ROOM_DRAWS = 100


@dataclass(frozen=True, eq=False)
class Skill:
    """A skill Lambda = (A_Lambda, M_Lambda), Sec. III.

    Attributes
        actions: ``int64[T_Lambda]``, the ordered action set A_Lambda.
        M: M_Lambda, the invariant feature observed when A_Lambda was executed in ``room``.
        room: the acquisition room.
        policy: ``int64[room.width ** 2]``, the greedy policy learned in ``room`` (ties broken
            at random once; random actions on obstacle cells).
        episodes: Q-learning episodes the acquisition took in ``room``.
    """

    actions: np.ndarray
    M: float
    room: Room
    policy: np.ndarray
    episodes: int

    @property
    def length(self) -> int:
        """T_Lambda, the number of actions."""
        return int(len(self.actions))


def feature_sequence(room: Room, states, metric: str = "euclidean", origin=None) -> np.ndarray:
    """xi = [xi_1; xi_2] along visited ``states`` (shape (n, 2)), Sec. IV-A.

    ``origin`` is the odometer's origin state (default: the room's start)."""
    origin = room.start_state if origin is None else int(origin)
    code = kernel_code("odometer_metric", metric)
    return np.array(
        [[_odometer(int(s), origin, room.width, code), room.range_sum[int(s)]] for s in states],
        dtype=np.float64,
    ).reshape(-1, 2)


def skill_feature(room: Room, actions, config: PaperConfig) -> float:
    """M of executing ``actions`` from the room's start (eqs. (1)-(3), split of SPEC §3)."""
    states, _ = room.walk(actions)
    xi = feature_sequence(room, states, config.odometer_metric)
    if len(xi) < 3:  # a one-move skill has an empty first half: no M (SPEC §6)
        return 0.0
    return invariant_feature(
        xi,
        split=half_split(len(xi), config.feature_split),
        singular_handling=config.singular_handling,
        ridge_eps=config.ridge_eps,
        rcond=config.pinv_rcond,
    )


@njit(cache=True, nogil=True)
def _acquire_in_room(grid, schedule, target_len, rng, actions):
    """Q-learning in one acquisition room (``grid``) for at most ``schedule.episodes``
    episodes, until the greedy rollout is accepted.

    ``target_len`` > 0 demands a rollout of exactly that many moves (a shortest path).
    Returns (episodes used, rollout length, accepted, greedy policy); the rollout's actions
    are written into ``actions``."""
    blocked = grid.blocked
    Q = np.zeros((blocked.size, 4))
    buf = np.empty(4)
    visits = np.zeros((blocked.size, 4), dtype=np.int64)
    policy = np.zeros(blocked.size, dtype=np.int64)
    for e in range(schedule.episodes):
        tau = _temperature(e, schedule)
        _q_learning_episode(Q, grid, schedule, tau, rng, buf, visits)
        policy = _greedy_policy(Q, blocked, rng)
        n, ok = _greedy_rollout(
            policy, blocked, grid.width, grid.start, grid.goal, blocked.size, actions
        )
        if ok and (target_len <= 0 or n == target_len):
            return e + 1, n, True, policy
    return schedule.episodes, 0, False, policy


def acquire_skill(
    rng: np.random.Generator, config: PaperConfig, goal: tuple[int, int] | None = None
) -> Skill:
    """Acquire one skill in a fresh acquisition room (Sec. IV-A, SPEC §4).

    ``goal`` defaults to (skill_room_size, skill_room_size); every random draw (rooms,
    softmax, tie-breaking) comes from ``rng``."""
    schedule = Schedule.from_config(config, episodes=config.skill_episodes)
    for _ in range(MAX_ROOM_DRAWS):
        room = generate_room(
            rng, config.skill_room_size, config.skill_room_obstacles, config.sensor_range, goal
        )
        target = room.shortest_path_length() if config.skill_acceptance == "shortest" else 0
        actions = np.zeros(room.blocked.size, dtype=np.int64)
        episodes, n, ok, policy = _acquire_in_room(
            Grid.from_room(room, config), schedule, target, rng, actions
        )
        if ok:
            acts = actions[:n].copy()
            return Skill(
                actions=acts,
                M=skill_feature(room, acts, config),
                room=room,
                policy=policy,
                episodes=int(episodes),
            )
    from ..config import SettingError  # the settings, not the code, are to change

    raise SettingError(
        f"skill acquisition failed: no acquisition room of skill_room_size="
        f"{config.skill_room_size} was solved within skill_episodes={config.skill_episodes} "
        f"(max_steps={config.max_steps}) in {MAX_ROOM_DRAWS} rooms; raise skill_episodes"
    )


def random_skill(rng: np.random.Generator, like: Skill) -> Skill:
    """An ill-fitting skill: a uniformly random action sequence of ``like``'s length, with
    ``like``'s M_Lambda (ablation ``skill_source="random"``)."""
    acts = rng.integers(0, 4, size=like.length).astype(np.int64)
    return Skill(actions=acts, M=like.M, room=like.room, policy=like.policy, episodes=0)
