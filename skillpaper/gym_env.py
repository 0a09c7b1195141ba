"""The test room of Sec. IV-A as a Gymnasium environment.

Importing the package (``import skillpaper``) registers ``skillpaper/SelectiveExplorationGrid-v0``
(:mod:`skillpaper.gym_registration`)::

    import gymnasium as gym
    import skillpaper  # noqa: F401  (registers the id)

    env = gym.make("skillpaper/SelectiveExplorationGrid-v0", layout_seed=0)
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(1)  # RIGHT

``gym.make("skillpaper:skillpaper/SelectiveExplorationGrid-v0")`` imports the package itself,
so it needs no import. The environment calls the same rules as the learners: :meth:`Room.step` (the
``_move`` kernel) for the dynamics, the ``_reward`` kernel with the rewards of
:class:`~skillpaper.config.PaperConfig`, and :meth:`Room.xi` for the feature vector.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .config import PaperConfig
from .engine.environment import ACTION_NAMES, Room, _reward, generate_room, reward_params
from .engine.protocol import prepare_trial
from .gym_registration import ENV_ID
from .resources import check_fits, room_bytes

__all__ = ["ENV_ID", "InvalidAction", "SelectiveExplorationGridEnv", "render_room"]


class InvalidAction(ValueError, AssertionError):
    """An action outside the action space. An ``AssertionError``, as Gymnasium's own
    environments raise (``assert self.action_space.contains(action)``), and a
    ``ValueError``; raised explicitly, so it holds under ``python -O`` too."""


# Colours of :meth:`SelectiveExplorationGridEnv.render` (RGB).
_FREE = (255, 255, 255)
_WALL = (90, 90, 90)
_OBSTACLE = (30, 30, 30)
_START = (170, 200, 240)
_GOAL = (120, 200, 120)
_AGENT = (220, 50, 50)
_GRID = (210, 210, 210)


class SelectiveExplorationGridEnv(gym.Env):
    """The grid world of Sec. IV-A: reach the destination of a walled room with obstacles.

    Description
        A square room of ``room_size x room_size`` interior cells (15 in the paper) with
        ``n_obstacles`` single-cell obstacles that never lie on cells bounding the wall
        (Sec. IV-A; SPEC §1). The agent starts in (1, 1) and must reach (room_size,
        room_size). Coordinates are (x, y), x to the right and y up (SPEC §1 [choice]).
    Action Space
        ``Discrete(4)``: ``0`` up (y+1), ``1`` right (x+1), ``2`` down (y-1), ``3`` left (x-1),
        one cell per move (Sec. II).
    Observation Space
        ``Dict`` with
        ``"cell"``: ``Box(1, room_size, (2,), int64)``, the agent's cell (x, y);
        ``"xi"``: ``Box((2,), float64)``, the sensor vector xi = [xi_1; xi_2] of Sec. IV-A:
        xi_1 the odometer (distance from the start cell (1, 1), metric
        ``config.odometer_metric``, SPEC §2), xi_2 the sum of the four range readings, each
        capped at ``config.sensor_range`` (so xi_2 is in 0..4 * sensor_range).
    Starting State
        Cell (1, 1) of the current layout.
    Layout
        With ``layout_seed=None`` the obstacles are drawn (uniformly, without replacement,
        :func:`~skillpaper.engine.environment.generate_room`) from the environment's generator at
        the first ``reset`` and at every ``reset(seed=...)``; a ``reset()`` without a seed
        keeps the room, so successive episodes are episodes of one trial (Sec. IV-B). With
        an integer ``layout_seed`` the room is fixed: it is the test room of trial ``trial``
        of :func:`~skillpaper.engine.protocol.run_protocol` with master seed ``layout_seed``
        (bit for bit, as :func:`~skillpaper.engine.protocol.prepare_trial` draws it).
    Reward
        Sec. IV-A: +5 at the destination, -1 for a collision with a wall or obstacle, -0.1
        for each action, combined by ``config.reward_rule`` (``"additive"``: every action
        costs -0.1, a collision adds -1 and leaves the agent in place, entering the
        destination adds +5; SPEC §1 [choice]).
    Episode End
        ``terminated`` when the destination is reached; ``truncated`` after ``max_steps``
        actions (300 in the paper, Sec. IV-A) without reaching it.
    Info
        ``reset``: ``state`` (flat index), ``shortest_path`` (BFS moves start -> goal);
        ``step``: ``state``, ``collided``, ``steps`` (actions taken this episode).
    Arguments
        ``room_size``, ``n_obstacles``, ``max_steps``: default ``config``'s (15, 30, 300).
        ``layout_seed``: ``None`` (layout from the ``reset`` seed) or a fixed master seed.
        ``trial``: which trial's room ``layout_seed`` selects (default 0).
        ``config``: a :class:`~skillpaper.config.PaperConfig` for the rewards, sensor range
        and odometer metric (default the paper's).
        ``render_mode``: ``None`` or ``"rgb_array"`` (an ``uint8[H, W, 3]`` image).
    References
        Masuyama, Yamashita, Asama, "Selective Exploration Exploiting Skills in Hierarchical
        Reinforcement Learning Framework", Sec. IV-A and Fig. 8.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    #: Pixels per cell in :meth:`render`.
    cell_pixels = 16

    def __init__(
        self,
        room_size: int | None = None,
        n_obstacles: int | None = None,
        layout_seed: int | None = None,
        max_steps: int | None = None,
        trial: int = 0,
        config: PaperConfig | None = None,
        render_mode: str | None = None,
    ):
        config = PaperConfig() if config is None else config
        if not isinstance(config, PaperConfig):
            raise ValueError(f"config must be a PaperConfig, got {type(config).__name__}")
        changes = {
            name: value
            for name, value in (
                ("room_size", room_size),
                ("n_obstacles", n_obstacles),
                ("max_steps", max_steps),
            )
            if value is not None
        }
        size = changes.get("room_size", config.room_size)
        if 3 * config.skill_room_size != size:
            # The environment has no skills; drop the Fig. 8 nine-area constraint.
            changes["n_skills"] = 0
        self.config = config.replace(**changes)  # validates every field (ValueError)
        check_fits(
            room_bytes(self.config.room_size),
            f"a room of room_size={self.config.room_size}",
            "choose a smaller room_size",
        )
        if layout_seed is not None and (
            isinstance(layout_seed, bool)
            or not isinstance(layout_seed, int | np.integer)
            or layout_seed < 0
        ):
            raise ValueError(f"layout_seed={layout_seed!r} must be None or an integer >= 0")
        if isinstance(trial, bool) or not isinstance(trial, int | np.integer) or trial < 0:
            raise ValueError(f"trial={trial!r} must be an integer >= 0")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode={render_mode!r} is not one of {self.metadata['render_modes']}"
            )
        self.layout_seed = None if layout_seed is None else int(layout_seed)
        self.trial = int(trial)
        self.render_mode = render_mode

        c = self.config
        self._rewards = reward_params(
            c.step_reward, c.collision_reward, c.goal_reward, c.reward_rule
        )
        self.action_space = spaces.Discrete(4)
        empty = Room(size=c.room_size, obstacles=np.zeros((0, 2)), sensor_range=c.sensor_range)
        odometer_max = empty.xi(empty.goal_state, metric=c.odometer_metric)[0]  # far corner
        self.observation_space = spaces.Dict(
            {
                "cell": spaces.Box(1, c.room_size, shape=(2,), dtype=np.int64),
                "xi": spaces.Box(
                    low=np.zeros(2),
                    high=np.array([odometer_max, 4.0 * c.sensor_range]),
                    dtype=np.float64,
                ),
            }
        )
        self.room: Room | None = None
        if self.layout_seed is not None:
            self.room = self._fixed_room()
        self._state: int | None = None
        self._steps = 0
        self._done = False

    # --- layout -----------------------------------------------------------------------
    def _fixed_room(self) -> Room:
        """Trial ``trial``'s test room of the protocol with master seed ``layout_seed``."""
        return prepare_trial(self.config, self.layout_seed, self.trial, with_skills=False).room

    def _observation(self) -> dict[str, np.ndarray]:
        x, y = self.room.cell(self._state)
        xi = self.room.xi(self._state, metric=self.config.odometer_metric)
        return {"cell": np.array([x, y], dtype=np.int64), "xi": xi.astype(np.float64)}

    # --- Gymnasium API --------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode in (1, 1); draw a new layout on a seeded (or the first) reset
        unless ``layout_seed`` fixes it."""
        super().reset(seed=seed)
        if self.layout_seed is None and (seed is not None or self.room is None):
            c = self.config
            self.room = generate_room(self.np_random, c.room_size, c.n_obstacles, c.sensor_range)
        self._state = self.room.start_state
        self._steps = 0
        self._done = False
        info = {"state": int(self._state), "shortest_path": self.room.shortest_path_length()}
        return self._observation(), info

    def step(self, action) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """One action: the move (:meth:`Room.step`), its reward (Sec. IV-A) and the end flags."""
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode has ended; call reset()")
        if not self.action_space.contains(action):  # refuses 2.7, "1", 4
            raise InvalidAction(
                f"{action!r} ({type(action)}) invalid: the action must be an integer in "
                f"{self.action_space}: 0 (up), 1 (right), 2 (down), 3 (left)"
            )
        s2, collided = self.room.step(self._state, int(action))
        at_goal = s2 == self.room.goal_state
        reward = float(_reward(collided, at_goal, self._rewards))
        self._state = s2
        self._steps += 1
        terminated = bool(at_goal)
        truncated = bool(not terminated and self._steps >= self.config.max_steps)
        self._done = terminated or truncated
        info = {"state": int(s2), "collided": bool(collided), "steps": self._steps}
        return self._observation(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """``rgb_array``: the room as an ``uint8[H, W, 3]`` image, (1, 1) at the lower left;
        walls grey, obstacles black, start blue, destination green, agent red."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self.room is None:
            raise RuntimeError("call reset() before render()")
        return render_room(self.room, self._state, self.cell_pixels)

    def action_name(self, action: int) -> str:
        """The name of ``action`` ("up", "right", "down", "left")."""
        return ACTION_NAMES[int(action)]


def render_room(room: Room, state: int | None = None, cell_pixels: int = 16) -> np.ndarray:
    """The room drawn with numpy as ``uint8[(size+2)*px, (size+2)*px, 3]``, y up."""
    w = room.width
    px = int(cell_pixels)
    colours = np.empty((w, w, 3), dtype=np.uint8)  # [y, x]
    blocked = room.blocked.reshape(w, w)
    colours[:] = _FREE
    colours[blocked == 1] = _OBSTACLE
    colours[0, :] = colours[-1, :] = colours[:, 0] = colours[:, -1] = _WALL
    for (x, y), colour in ((room.start, _START), (room.goal, _GOAL)):
        colours[y, x] = colour
    image = np.repeat(np.repeat(colours[::-1], px, axis=0), px, axis=1)  # row 0 = top
    image[::px, :] = _GRID
    image[:, ::px] = _GRID
    if state is not None:
        x, y = room.cell(state)
        row, col = (w - 1 - y) * px, x * px
        yy, xx = np.mgrid[0:px, 0:px]
        centre = (px - 1) / 2
        disc = (yy - centre) ** 2 + (xx - centre) ** 2 <= (0.35 * px) ** 2
        image[row : row + px, col : col + px][disc] = _AGENT
    return image
