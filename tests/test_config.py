"""PaperConfig: the paper's defaults (Sec. IV-A, SPEC §1-§7) and every validation error."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from skillpaper import CHOICES, PaperConfig
from skillpaper.config import field_doc, field_names


def test_defaults_are_the_papers_values():
    c = PaperConfig()
    # Sec. IV-A
    assert (c.room_size, c.goal_reward, c.collision_reward, c.step_reward) == (15, 5.0, -1.0, -0.1)
    assert (c.sensor_range, c.n_skills, c.skill_room_obstacles) == (2, 5, 5)
    assert (c.alpha, c.gamma, c.beta, c.rho, c.r_p) == (0.2, 0.95, 0.5, 10.0, 2.0)
    assert (c.tau0, c.tau_decay, c.skill_value_init) == (0.2, 200.0, 1.0)
    assert (c.episodes, c.max_steps) == (300, 300)
    # SPEC [choice] defaults
    assert c.n_obstacles == 30 and c.skill_room_size == 5
    assert c.reward_rule == "additive" and c.singular_handling == "pinv"
    assert c.odometer_origin == "episode_start" and c.odometer_metric == "euclidean"
    assert c.skill_acceptance == "optimal" and c.option_termination == "area_or_goal"
    assert c.tau_episode_origin == 0


def test_temperature_schedule():
    """tau = 0.2 exp(-e / 200), e from 0 (Sec. IV-A, SPEC §7)."""
    c = PaperConfig()
    assert c.tau(0) == pytest.approx(0.2)
    assert c.tau(200) == pytest.approx(0.2 / math.e)
    assert PaperConfig(tau_episode_origin=1).tau(0) == pytest.approx(0.2 * math.exp(-1 / 200))


@pytest.mark.parametrize("origin", [0, 1])
@pytest.mark.parametrize("tau0, tau_decay", [(0.2, 200.0), (0.35, 37.5), (1.0, 1e4)])
def test_the_settings_schedule_is_the_kernels_bit_for_bit(origin, tau0, tau_decay):
    """PaperConfig.tau (the settings' statement, used to check a schedule) and the kernels'
    temperature (engine.softmax) give the same floats at every episode."""
    from skillpaper.engine.softmax import temperature

    c = PaperConfig(tau0=tau0, tau_decay=tau_decay, tau_episode_origin=origin)
    e = np.arange(0, 3000)
    assert np.array_equal(np.array([c.tau(i) for i in e]), temperature(e, tau0, tau_decay, origin))


def test_every_field_is_documented_with_its_source():
    for name in field_names():
        doc = field_doc(name)
        assert len(doc) > 20, name
        assert any(tag in doc for tag in ("Sec.", "SPEC", "eq.", "Fig.")), (name, doc)


def test_frozen_and_replace_round_trip():
    c = PaperConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.alpha = 0.3  # type: ignore[misc]
    d = c.replace(beta=0.0, reward_rule="exclusive")
    assert (d.beta, d.reward_rule, c.beta) == (0.0, "exclusive", 0.5)
    assert dataclasses.replace(c, beta=0.0) == d.replace(reward_rule="additive")
    assert PaperConfig.from_dict(d.to_dict()) == d
    assert PaperConfig(room_size=np.int64(15)).room_size == 15


def test_to_dict_is_asdict_of_plain_values_in_field_order():
    for c in (PaperConfig(), PaperConfig().replace(beta=0.0, goal_placement="random",
                                                    feature_form="squared")):  # fmt: skip
        d = c.to_dict()
        assert d == dataclasses.asdict(c) and list(d) == field_names()
        assert {type(v) for v in d.values()} <= {int, float, str, bool}
        assert PaperConfig.from_dict(d) == c


@pytest.mark.parametrize(
    "changes",
    [
        {"alpha": 0.0},
        {"alpha": 1.0},
        {"gamma": 1.0},
        {"n_obstacles": 0},
        {"n_obstacles": 169},
        {"skill_room_obstacles": 9},
        {"n_skills": 0},
        {"r_p": 0.0},
        {"tau_decay": math.inf},
        {"room_size": 12, "skill_room_size": 4, "skill_room_obstacles": 4},
        {"room_size": 7, "n_skills": 0, "n_obstacles": 25},
    ],
)
def test_boundary_values_are_accepted_unchanged(changes):
    c = PaperConfig().replace(**changes)
    for name, value in changes.items():
        assert getattr(c, name) == value  # nothing is clamped


BAD = [
    # ranges of the learning settings (Sec. IV-A)
    ("alpha", -0.1, r"alpha=-0\.1 must be in \[0, 1\]"),
    ("alpha", 1.5, r"alpha=1\.5 must be in \[0, 1\]"),
    ("alpha", math.nan, r"alpha=nan must be in \[0, 1\]"),
    ("gamma", 0.0, r"gamma=0\.0 must be in \(0, 1\]"),
    ("gamma", 1.01, r"gamma=1\.01 must be in \(0, 1\]"),
    ("gamma", -0.5, r"gamma=-0\.5 must be in \(0, 1\]"),
    ("rho", 0.0, r"rho=0\.0 must be a finite number > 0"),
    ("rho", math.inf, r"rho=inf must be a finite number > 0"),
    ("r_p", -1.0, r"r_p=-1\.0 must be a finite number >= 0"),
    ("tau0", 0.0, r"tau0=0\.0 must be a finite number > 0"),
    ("tau_decay", 0.0, r"tau_decay=0\.0 must be > 0"),
    ("tau_episode_origin", 2, r"tau_episode_origin=2 must be 0 or 1"),
    ("beta", math.nan, r"beta=nan must be a finite number"),
    ("goal_reward", math.inf, r"goal_reward=inf must be a finite number"),
    ("collision_reward", -math.inf, r"collision_reward=-inf must be a finite number"),
    ("step_reward", math.nan, r"step_reward=nan must be a finite number"),
    ("skill_value_init", math.inf, r"skill_value_init=inf must be a finite number"),
    ("ridge_eps", 0.0, r"ridge_eps=0\.0 must be > 0"),
    ("ridge_eps", -1e-3, r"ridge_eps=-0\.001 must be > 0"),
    ("pinv_rcond", 0.0, r"pinv_rcond=0\.0 must be in \(0, 1\)"),
    ("pinv_rcond", 1.0, r"pinv_rcond=1\.0 must be in \(0, 1\)"),
    # counts
    ("n_obstacles", -1, r"n_obstacles=-1 must be in \[0, 169\]"),
    ("n_obstacles", 170, r"n_obstacles=170 must be in \[0, 169\].*room_size"),
    ("skill_room_obstacles", -1, r"skill_room_obstacles=-1 must be in \[0, 9\]"),
    ("skill_room_obstacles", 10, r"skill_room_obstacles=10 must be in \[0, 9\].*skill_room_size"),
    ("n_skills", -1, r"n_skills=-1 must be an integer >= 0"),
    ("skill_episodes", 0, r"skill_episodes=0 must be an integer >= 1"),
    ("episodes", 0, r"episodes=0 must be an integer >= 1"),
    ("episodes", -5, r"episodes=-5 must be an integer >= 1"),
    ("max_steps", 0, r"max_steps=0 must be an integer >= 1"),
    ("room_size", 2, r"room_size=2 must be an integer >= 3"),
    ("sensor_range", 0, r"sensor_range=0 must be an integer >= 1"),
    ("skill_room_size", 2, r"skill_room_size=2 must be an integer >= 3"),
    ("skill_room_size", 4, r"skill_room_size=4 must divide room_size=15"),
    # wrong types
    ("room_size", 15.0, r"room_size=15\.0 must be of type int"),
    ("room_size", True, r"room_size=True must be of type int"),
    ("episodes", "300", r"episodes='300' must be of type int"),
    ("alpha", "0.2", r"alpha='0\.2' must be of type float"),
    ("alpha", True, r"alpha=True must be of type float"),
    ("reward_rule", 1, r"reward_rule=1 must be of type str"),
    ("options_share_rooms", 1, r"options_share_rooms=1 must be of type bool"),
    ("skill_value_extrinsic", "yes", r"skill_value_extrinsic='yes' must be of type bool"),
]


@pytest.mark.parametrize(("name", "value", "message"), BAD, ids=[f"{b[0]}={b[1]!r}" for b in BAD])
def test_invalid_value_names_field_and_range(name, value, message):
    with pytest.raises(ValueError, match=message):
        PaperConfig(**{name: value})
    with pytest.raises(ValueError, match=message):
        PaperConfig().replace(**{name: value})
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(PaperConfig(), **{name: value})


@pytest.mark.parametrize("name", sorted(CHOICES))
def test_unknown_choice_names_field_and_allowed_values(name):
    allowed = CHOICES[name]
    with pytest.raises(ValueError, match=rf"{name}='bogus' is not one of") as info:
        PaperConfig().replace(**{name: "bogus"})
    assert all(repr(v) in str(info.value) for v in allowed)
    for value in allowed:  # every listed alternative is accepted
        assert getattr(PaperConfig().replace(**{name: value}), name) == value


def test_unknown_field():
    with pytest.raises(ValueError, match=r"unknown config field\(s\) \['learning_rate'\]"):
        PaperConfig().replace(learning_rate=0.1)
    with pytest.raises(ValueError, match=r"unknown config field"):
        PaperConfig.from_dict({**PaperConfig().to_dict(), "extra": 1})
    with pytest.raises(ValueError, match=r"unknown config field 'nope'"):
        field_doc("nope")
