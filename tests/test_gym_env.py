"""The Gymnasium environment (skillpaper.gym_env): API conformance and the room's rules.

The environment must follow the same rules as the learners (Sec. IV-A; SPEC §1-2): the moves
of :meth:`Room.step`, the rewards of the ``_reward`` kernel, xi of :meth:`Room.xi`, the end of an
episode at the destination or after ``max_steps`` actions.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from skillpaper import DOWN, LEFT, RIGHT, UP, PaperConfig, prepare_trial
from skillpaper.engine.environment import _reward, reward_params
from skillpaper.gym_env import ENV_ID, SelectiveExplorationGridEnv, render_room


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"layout_seed": 0},
        {"layout_seed": 3, "trial": 2, "render_mode": "rgb_array"},
        {"room_size": 5, "n_obstacles": 4, "max_steps": 20, "render_mode": "rgb_array"},
    ],
)
def test_check_env_passes(kwargs):
    env = gym.make(ENV_ID, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a checker warning fails the test too
        check_env(env.unwrapped)
    env.close()


def test_registered_spaces_and_make():
    env = gym.make(ENV_ID)
    assert ENV_ID in gym.registry
    assert env.action_space == gym.spaces.Discrete(4)
    obs_space = env.observation_space
    assert set(obs_space.spaces) == {"cell", "xi"}
    assert obs_space["cell"].low.tolist() == [1, 1]
    assert obs_space["cell"].high.tolist() == [15, 15]
    # xi_1 at most the distance to the far corner, xi_2 at most 4 sensors x range 2
    assert obs_space["xi"].high.tolist() == pytest.approx([np.hypot(14, 14), 8.0])
    obs, info = env.reset(seed=0)
    assert obs["cell"].tolist() == [1, 1]
    assert obs["xi"][0] == 0.0
    assert info["shortest_path"] >= 28  # 14 + 14 moves at least


def test_hand_computed_episode_in_an_empty_room():
    """3 x 3 room without obstacles: start (1, 1), goal (3, 3)."""
    env = SelectiveExplorationGridEnv(room_size=3, n_obstacles=0, max_steps=10)
    obs, _ = env.reset(seed=0)
    # at (1,1): up 2 and right 2 free cells, down and left the wall -> xi_2 = 4
    assert obs["xi"].tolist() == [0.0, 4.0]
    obs, r, term, trunc, info = env.step(DOWN)  # into the wall: stays, -0.1 - 1
    assert obs["cell"].tolist() == [1, 1] and info["collided"]
    assert r == pytest.approx(-1.1) and not term and not trunc
    for action, cell in ((RIGHT, [2, 1]), (RIGHT, [3, 1]), (UP, [3, 2])):
        obs, r, term, trunc, info = env.step(action)
        assert obs["cell"].tolist() == cell and r == pytest.approx(-0.1)
        assert not (term or trunc or info["collided"])
    assert obs["xi"][0] == pytest.approx(np.hypot(2, 1))  # Euclidean odometer from (1,1)
    obs, r, term, trunc, info = env.step(UP)
    assert obs["cell"].tolist() == [3, 3] and r == pytest.approx(4.9)  # -0.1 + 5
    assert term and not trunc and info["steps"] == 5
    with pytest.raises(RuntimeError):
        env.step(LEFT)


def test_exclusive_reward_rule():
    cfg = PaperConfig(reward_rule="exclusive")
    env = SelectiveExplorationGridEnv(room_size=3, n_obstacles=0, config=cfg)
    env.reset(seed=0)
    assert env.step(DOWN)[1] == pytest.approx(-1.0)
    assert env.step(RIGHT)[1] == pytest.approx(-0.1)
    env.step(RIGHT)
    env.step(UP)
    assert env.step(UP)[1] == pytest.approx(5.0)


def test_truncation_after_max_steps():
    env = SelectiveExplorationGridEnv(room_size=3, n_obstacles=0, max_steps=3)
    env.reset(seed=0)
    flags = [env.step(LEFT)[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def test_goal_on_the_last_allowed_step_terminates():
    """Reaching the destination with the 300th action ends the episode as a success, as in
    the learners' loops (the step limit is checked before the next action)."""
    env = SelectiveExplorationGridEnv(room_size=3, n_obstacles=0, max_steps=4)
    env.reset(seed=0)
    for a in (RIGHT, RIGHT, UP):
        env.step(a)
    _, _, term, trunc, _ = env.step(UP)
    assert term and not trunc


def test_steps_match_room_and_reward_kernel():
    """A random walk through the env equals the same walk through Room.step + _reward."""
    cfg = PaperConfig()
    env = SelectiveExplorationGridEnv(layout_seed=0, config=cfg)
    obs, info = env.reset(seed=11)
    room = env.unwrapped.room
    rewards = reward_params(cfg.step_reward, cfg.collision_reward, cfg.goal_reward, "additive")
    rng = np.random.default_rng(5)
    s = room.start_state
    assert info["state"] == s
    for t in range(1, cfg.max_steps + 1):
        a = int(rng.integers(4))
        s2, collided = room.step(s, a)
        obs, r, term, trunc, info = env.step(a)
        assert info["state"] == s2 and info["collided"] == collided
        assert tuple(obs["cell"]) == room.cell(s2)
        np.testing.assert_array_equal(obs["xi"], room.xi(s2))
        assert r == _reward(collided, s2 == room.goal_state, rewards)
        assert term == (s2 == room.goal_state)
        assert trunc == (not term and t == cfg.max_steps)
        s = s2
        if term or trunc:
            break
    assert term or trunc


def test_fixed_layout_is_the_protocol_trial_room():
    cfg = PaperConfig()
    env = SelectiveExplorationGridEnv(layout_seed=7, trial=3)
    env.reset(seed=0)
    first = env.room.obstacles.copy()
    env.reset(seed=1)  # a seed does not change a fixed layout
    expected = prepare_trial(cfg, 7, 3, with_skills=False).room
    np.testing.assert_array_equal(env.room.obstacles, expected.obstacles)
    np.testing.assert_array_equal(first, expected.obstacles)


def test_layout_from_reset_seed():
    env = SelectiveExplorationGridEnv()
    env.reset(seed=5)
    a = env.room.obstacles.copy()
    env.reset()  # unseeded: same room, a new episode of the same trial
    np.testing.assert_array_equal(env.room.obstacles, a)
    env.reset(seed=5)
    np.testing.assert_array_equal(env.room.obstacles, a)
    env.reset(seed=6)
    assert not np.array_equal(env.room.obstacles, a)
    assert len(env.room.obstacles) == 30


def test_render_rgb_array():
    env = SelectiveExplorationGridEnv(layout_seed=0, render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    px = env.cell_pixels
    w = env.room.width
    assert img.shape == (w * px, w * px, 3) and img.dtype == np.uint8
    centre = px // 2

    def pixel(x, y):  # centre of cell (x, y); y up, so row from the bottom
        return img[(w - 1 - y) * px + centre, x * px + centre].tolist()

    assert pixel(1, 1) == [220, 50, 50]  # the agent at the start
    assert pixel(15, 15) == [120, 200, 120]  # destination
    ox, oy = env.room.obstacles[0]
    assert pixel(ox, oy) == [30, 30, 30]
    assert pixel(0, 5) == [90, 90, 90]  # wall
    env.step(RIGHT)
    after = env.render()
    assert not np.array_equal(img, after)
    # the same drawing without an agent
    assert render_room(env.room).shape == img.shape


def test_render_without_mode_returns_none():
    env = SelectiveExplorationGridEnv(layout_seed=0)
    env.reset(seed=0)
    with pytest.warns(UserWarning):
        assert env.render() is None


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"room_size": 2}, "room_size"),
        ({"room_size": 5, "n_obstacles": 10}, "n_obstacles"),
        ({"max_steps": 0}, "max_steps"),
        ({"layout_seed": -1}, "layout_seed"),
        ({"render_mode": "human"}, "render_mode"),
    ],
)
def test_bad_arguments_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SelectiveExplorationGridEnv(**kwargs)


def test_bad_action():
    env = SelectiveExplorationGridEnv(layout_seed=0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(4)
