"""The three learners together: equivalences that must hold bit for bit, and each kernel
against a slow reference written from SPEC §5-§6 for every value of every [choice]. (Each
learner's own cases are in its module's mirror: test_q_learning, test_options,
test_proposed, test_skills.)"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from conftest import softmax_choice

from skillpaper import (
    CHOICES,
    METHODS,
    PaperConfig,
    Skill,
    Trial,
    build_options,
    generate_room,
    invariant_feature,
)
from skillpaper.engine.environment import _reward, reward_params
from skillpaper.engine.protocol import (
    _ACTION_STREAM,
    _LEARNING,
    _SKILL_STREAM,
    prepare_trial,
    run_experiment,
    stream,
)
from skillpaper.engine.records import TERM_AREA_OR_GOAL

SEED = 0


def ref_tau(cfg, episode):
    """The temperature of Sec. IV-A written out here (not the engine's): tau0 exp(-e/decay)
    with e counted from ``tau_episode_origin`` (SPEC §7)."""
    if cfg.tau_episode_origin not in (0, 1):
        raise AssertionError(f"unknown tau_episode_origin {cfg.tau_episode_origin}")
    return cfg.tau0 * math.exp(-(episode + cfg.tau_episode_origin) / cfg.tau_decay)


def learning_streams(trial, experiment, seed=SEED):
    """Copies of the action and skill streams ``run_experiment`` uses (SPEC §8)."""
    return (
        stream(seed, trial.index, _LEARNING, experiment, _ACTION_STREAM),
        stream(seed, trial.index, _LEARNING, experiment, _SKILL_STREAM),
    )


def assert_same_bits(a, b, keys=("steps", "returns", "collisions", "Q")):
    for key in keys:
        assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, key
        assert np.array_equal(a[key], b[key]), key


# --- equivalences --------------------------------------------------------------------------
@pytest.mark.parametrize("experiment", [0, 3])
def test_proposed_with_beta_zero_is_q_learning(paper_config, paper_trial, experiment):
    """SPEC §6: separate action and skill streams make beta = 0 exactly Q-learning."""
    cfg = paper_config.replace(beta=0.0)
    prop = run_experiment("proposed", cfg, paper_trial, SEED, experiment)
    q = run_experiment("q_learning", cfg, paper_trial, SEED, experiment)
    assert_same_bits(prop, q)
    assert prop["executions"].sum() > 0  # skills were still executed and valued
    assert not np.all(prop["Q_skill"] == cfg.skill_value_init)


def test_proposed_with_beta_differs_from_q_learning(paper_config, paper_trial):
    prop = run_experiment("proposed", paper_config, paper_trial, SEED, 0)
    q = run_experiment("q_learning", paper_config, paper_trial, SEED, 0)
    assert not np.array_equal(prop["steps"], q["steps"])


def test_options_learner_without_options_is_q_learning(paper_config, paper_trial):
    """SPEC §5 check: with no options the options learner is Q-learning bit for bit, both with
    n_skills = 0 and with an Options object holding zero policies."""
    cfg0 = paper_config.replace(n_skills=0)
    trial0 = prepare_trial(cfg0, SEED, 0)
    assert trial0.options is not None and trial0.options.n_policies == 0
    assert np.array_equal(trial0.room.blocked, paper_trial.room.blocked)  # same layout stream
    for x in (0, 1):
        assert_same_bits(
            run_experiment("options", cfg0, trial0, SEED, x),
            run_experiment("q_learning", cfg0, trial0, SEED, x),
        )
    empty = build_options(paper_trial.room, [], paper_config.skill_room_size)
    bare = dataclasses.replace(paper_trial, options=empty)
    opt = run_experiment("options", paper_config, bare, SEED, 2)
    assert_same_bits(opt, run_experiment("q_learning", paper_config, paper_trial, SEED, 2))
    assert opt["executions"].sum() == 0
    full = run_experiment("options", paper_config, paper_trial, SEED, 2)
    assert full["executions"].sum() > 0 and not np.array_equal(full["steps"], opt["steps"])


# --- the Q-learning kernel against eq. (4) written out ---------------------------------------
def q_learning_reference(cfg, trial, experiment):
    """Tabular Q-learning with soft-max selection, eq. (4), step by step in Python."""
    room = trial.room
    rewards = reward_params(cfg.step_reward, cfg.collision_reward, cfg.goal_reward, cfg.reward_rule)
    rng, _ = learning_streams(trial, experiment)
    Q = np.zeros((room.blocked.size, 4))
    out = {k: [] for k in ("steps", "returns", "collisions")}
    for e in range(cfg.episodes):
        tau = ref_tau(cfg, e)
        s, t, ret, coll = room.start_state, 0, 0.0, 0
        while t < cfg.max_steps:
            a = softmax_choice(Q[s], tau, rng.random())
            s2, collided = room.step(s, a)
            r = _reward(collided, s2 == room.goal_state, rewards)
            Q[s, a] = (1 - cfg.alpha) * Q[s, a] + cfg.alpha * (r + cfg.gamma * Q[s2].max())
            s, t, ret, coll = s2, t + 1, ret + r, coll + collided
            if s == room.goal_state:
                break
        for key, v in zip(out, (t, ret, coll), strict=True):
            out[key].append(v)
    return {k: np.array(v) for k, v in out.items()} | {"Q": Q}


# --- the options kernel against SPEC §5 written out -----------------------------------------
def options_reference(cfg, trial, experiment):
    """Intra-option Q-learning with interruption, SPEC §5, step by step in Python."""
    room, opts = trial.room, trial.options
    act, area, goal_cell = opts.by_state, opts.area, opts.local_goal
    n_pol = act.shape[1]
    rewards = reward_params(cfg.step_reward, cfg.collision_reward, cfg.goal_reward, cfg.reward_rule)
    rng, _ = learning_streams(trial, experiment)
    Q = np.zeros((room.blocked.size, 4 + n_pol))
    if cfg.option_termination not in ("area_or_goal", "area_exit"):
        raise AssertionError(f"unknown option_termination {cfg.option_termination!r}")
    area_or_goal = cfg.option_termination == "area_or_goal"
    assert (opts.termination == TERM_AREA_OR_GOAL) == area_or_goal

    def n_choices(s):  # the 4 primitives, then the area's options unless s is its local goal
        return 4 if n_pol == 0 or (area_or_goal and goal_cell[s]) else 4 + n_pol

    def beta(s, s2):  # an option of the area of s stops in s2
        return area[s2] != area[s] or (area_or_goal and goal_cell[s2] == 1)

    out = {k: [] for k in ("steps", "returns", "collisions", "executions")}
    for e in range(cfg.episodes):
        tau = ref_tau(cfg, e)
        s, option, t, ret, coll, inside = room.start_state, None, 0, 0.0, 0, 0
        while t < cfg.max_steps:
            n = n_choices(s)
            interrupt = cfg.option_interruption
            if interrupt and option is not None and Q[s, option] < Q[s, :n].max():
                option = None  # interruption (none under option_interruption=False)
            if option is None:
                c = softmax_choice(Q[s, :n], tau, rng.random())
                option = c if c >= 4 else None
            a = act[s, option - 4] if option is not None else c
            inside += option is not None
            s2, collided = room.step(s, a)
            r = _reward(collided, s2 == room.goal_state, rewards)
            best2 = Q[s2, : n_choices(s2)].max()
            Q[s, a] = (1 - cfg.alpha) * Q[s, a] + cfg.alpha * (r + cfg.gamma * best2)
            if n > 4:
                for k in np.flatnonzero(act[s] == a):
                    u = best2 if beta(s, s2) else Q[s2, 4 + k]
                    Q[s, 4 + k] = (1 - cfg.alpha) * Q[s, 4 + k] + cfg.alpha * (r + cfg.gamma * u)
            if option is not None and beta(s, s2):
                option = None
            s, t, ret, coll = s2, t + 1, ret + r, coll + collided
            if s == room.goal_state:
                break
        for key, v in zip(out, (t, ret, coll, inside), strict=True):
            out[key].append(v)
    return {k: np.array(v) for k, v in out.items()} | {"Q": Q}


@pytest.mark.parametrize("termination", ["area_or_goal", "area_exit"])
@pytest.mark.parametrize("seed", [1, 2])
def test_options_kernel_matches_the_reference(termination, seed):
    cfg = PaperConfig(
        room_size=9, skill_room_size=3, skill_room_obstacles=1, n_obstacles=12, episodes=60,
        max_steps=80, option_termination=termination, tau0=0.3,
    )  # fmt: skip
    rng = np.random.default_rng(seed)
    room = generate_room(rng, 9, 12)
    policies = [rng.integers(0, 4, size=25) for _ in range(3)]  # acquisition room width 5
    trial = Trial(index=seed, room=room, options=build_options(room, policies, 3, termination))
    got = run_experiment("options", cfg, trial, SEED, 0)
    ref = options_reference(cfg, trial, 0)
    for key in ("steps", "collisions", "executions"):
        assert np.array_equal(got[key], ref[key]), key
    np.testing.assert_allclose(got["returns"], ref["returns"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got["Q"], ref["Q"], rtol=1e-12, atol=1e-12)
    assert ref["executions"].sum() > 0


# --- the proposed kernel against Algorithm 1 written out ------------------------------------
def ref_split(cfg, n):
    """Readings in Xi_a of n readings (SPEC §3), written out."""
    if cfg.feature_split == "floor":
        return (n - 1) // 2
    if cfg.feature_split == "ceil":
        return n - (n - 1) // 2
    raise AssertionError(f"unknown feature_split {cfg.feature_split!r}")


def skill_value_update(cfg, QL, Q, s_lam, lam, M_lam, k, R, s_end, readings, complete):
    """eq. (5) after k steps of skill ``lam`` begun in ``s_lam``, with R_L of eq. (6) and
    r_int of eq. (7) from the k + 1 readings (0 if a half is empty, or for an execution cut
    short under ``cut_short_intrinsic="zero"``, SPEC §6)."""
    if cfg.cut_short_intrinsic not in ("partial", "zero"):
        raise AssertionError(f"unknown cut_short_intrinsic {cfg.cut_short_intrinsic!r}")
    r_int = 0.0
    split = ref_split(cfg, k + 1)
    if 1 <= split <= k and (complete or cfg.cut_short_intrinsic == "partial"):
        M = invariant_feature(
            np.array(readings), split=split, singular_handling=cfg.singular_handling,
            ridge_eps=cfg.ridge_eps, rcond=cfg.pinv_rcond,
        )  # fmt: skip
        if cfg.feature_form == "squared":  # SPEC §10: the square of eq. (1)
            M = M * M
        elif cfg.feature_form != "sqrt":
            raise AssertionError(f"unknown feature_form {cfg.feature_form!r}")
        r_int = cfg.r_p * math.exp(-abs(M - M_lam) / cfg.rho)
    target = r_int
    target += R if cfg.skill_value_extrinsic else 0.0
    target += cfg.gamma**k * Q[s_end].max() if cfg.skill_value_bootstrap else 0.0
    QL[s_lam, lam] = (1 - cfg.alpha) * QL[s_lam, lam] + cfg.alpha * target
    return r_int


def proposed_reference(cfg, trial, experiment):
    """Algorithm 1 with eqs. (4)-(8) and SPEC §6's interpretations, step by step in Python."""
    room, skills = trial.room, trial.skills
    rewards = reward_params(cfg.step_reward, cfg.collision_reward, cfg.goal_reward, cfg.reward_rule)
    rng_a, rng_k = learning_streams(trial, experiment)
    g, alpha = cfg.gamma, cfg.alpha
    Q = np.zeros((room.blocked.size, 4))
    QL = np.full((room.blocked.size, len(skills)), cfg.skill_value_init)
    out = {k: [] for k in ("steps", "returns", "collisions", "intrinsic", "executions")}

    def xi(s, origin):
        return room.xi(s, origin=origin, metric=cfg.odometer_metric)

    for e in range(cfg.episodes):
        tau = ref_tau(cfg, e)
        s = room.start_state
        lam = softmax_choice(QL[s], tau, rng_k.random())
        s_lam, k, R = s, 0, 0.0
        origin = s
        readings = [xi(s, origin)]
        t, ret, coll, r_ints = 0, 0.0, 0, []

        while t < cfg.max_steps:
            values = Q[s].copy()
            a_lam = skills[lam].actions[k]
            values[a_lam] += cfg.beta * g**-(k) * QL[s_lam, lam]  # eq. (8), t_L = k + 1
            a = softmax_choice(values, tau, rng_a.random())
            s2, collided = room.step(s, a)
            done = s2 == room.goal_state
            r = _reward(collided, done, rewards)
            Q[s, a] = (1 - alpha) * Q[s, a] + alpha * (r + g * Q[s2].max())  # eq. (4)
            R += g**k * r  # eq. (6)
            k += 1
            readings.append(xi(s2, origin))
            t, ret, coll = t + 1, ret + r, coll + collided
            complete = k == skills[lam].length
            if cfg.skill_execution == "fixed_length":
                deviated = False
            elif cfg.skill_execution == "until_deviation":
                deviated = a != a_lam
            else:
                raise AssertionError(f"unknown skill_execution {cfg.skill_execution!r}")
            if complete or done or deviated:
                r_ints.append(
                    skill_value_update(
                        cfg, QL, Q, s_lam, lam, skills[lam].M, k, R, s2, readings, complete
                    )
                )
                k, R = 0, 0.0
                if not done:
                    lam = softmax_choice(QL[s2], tau, rng_k.random())
                    s_lam = s2
                    if cfg.odometer_origin == "skill_start":
                        origin = s2
                    readings = [xi(s2, origin)]
            s = s2
            if done:
                break
        if k > 0:  # Algorithm 1's last update, for an execution cut short
            r_ints.append(
                skill_value_update(
                    cfg, QL, Q, s_lam, lam, skills[lam].M, k, R, s, readings, complete=False
                )
            )
        mean_rint = np.mean(r_ints) if r_ints else np.nan
        for key, v in zip(out, (t, ret, coll, mean_rint, len(r_ints)), strict=True):
            out[key].append(v)
    return {k: np.array(v) for k, v in out.items()} | {"Q": Q, "Q_skill": QL}


def compare_proposed(cfg, trial, experiment=0):
    got = run_experiment("proposed", cfg, trial, SEED, experiment)
    ref = proposed_reference(cfg, trial, experiment)
    for key in ("steps", "collisions", "executions"):
        assert np.array_equal(got[key], ref[key]), key
    np.testing.assert_allclose(got["returns"], ref["returns"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got["intrinsic"], ref["intrinsic"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got["Q"], ref["Q"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got["Q_skill"], ref["Q_skill"], rtol=1e-9, atol=1e-12)
    return ref


def test_proposed_kernel_matches_algorithm_1(paper_config, paper_trial):
    ref = compare_proposed(paper_config.replace(episodes=3), paper_trial)
    assert ref["executions"].sum() > 20 and np.isfinite(ref["intrinsic"]).all()


@pytest.mark.parametrize(
    "changes",
    [
        {"odometer_origin": "skill_start", "odometer_metric": "manhattan"},
        {"singular_handling": "ridge", "skill_value_extrinsic": False, "beta": 2.0},
        {"skill_value_bootstrap": False, "r_p": 0.0, "reward_rule": "exclusive"},
    ],
)
def test_proposed_kernel_matches_algorithm_1_on_variants(changes):
    """Short random skills (lengths 1..4), so that skills switch and get cut short often."""
    cfg = PaperConfig(episodes=6, max_steps=70, tau0=0.5, **changes)
    rng = np.random.default_rng(7)
    room = generate_room(rng, 15, 30)
    skills = tuple(
        Skill(actions=rng.integers(0, 4, size=n), M=float(m), room=room, policy=None, episodes=0)
        for n, m in zip((1, 2, 3, 4), (0.5, 1.0, 2.0, 3.0), strict=True)
    )
    ref = compare_proposed(cfg, Trial(index=4, room=room, skills=skills))
    assert ref["executions"].sum() > 50


# --- every value of every [choice] and ablation field, through the kernels -----------------
#: The fields beyond CHOICES that the kernels, or the trial preparation feeding them, read.
SWITCHES = {
    "tau_episode_origin": (0, 1),
    "skill_value_extrinsic": (True, False),
    "skill_value_bootstrap": (True, False),
    "options_share_rooms": (True, False),
    "option_interruption": (True, False),
}
ALL_VALUES = [(f, v) for f, values in {**CHOICES, **SWITCHES}.items() for v in values]
#: A short run in which every rule shows: the step limit cuts executions short, and the
#: temperature decays fast enough that the index of the first episode changes the draws.
BASE = PaperConfig(episodes=5, max_steps=60, tau0=0.5, tau_decay=4.0)
#: A trial of BASE whose skills differ under skill_acceptance="shortest" (a 10-move skill).
BASE_TRIAL = 5
REFERENCES = {
    "q_learning": q_learning_reference,
    "options": options_reference,
    "proposed": proposed_reference,
}


def compare(method, cfg, trial, experiment=0):
    """The kernel of ``method`` (through run_experiment) against its Python reference."""
    got = run_experiment(method, cfg, trial, SEED, experiment)
    ref = REFERENCES[method](cfg, trial, experiment)
    for key in ("steps", "collisions", "executions"):
        if key in ref:
            assert np.array_equal(got[key], ref[key]), (method, key)
    np.testing.assert_allclose(got["returns"], ref["returns"], rtol=0, atol=1e-9)
    for key in ("Q", "Q_skill", "intrinsic"):
        if key in ref:
            np.testing.assert_allclose(got[key], ref[key], rtol=1e-9, atol=1e-12, err_msg=key)
    return got


@functools.cache
def base_runs():
    trial = prepare_trial(BASE, SEED, BASE_TRIAL)
    return {m: run_experiment(m, BASE, trial, SEED, 0) for m in METHODS}


def test_all_values_cover_every_choice():
    assert {f for f, _ in ALL_VALUES} >= set(CHOICES)
    for field, values in SWITCHES.items():
        assert getattr(PaperConfig(), field) in values


@pytest.mark.parametrize(("field", "value"), ALL_VALUES)
def test_every_choice_value_runs_through_the_kernels(field, value):
    """For every value of every [choice] and ablation field, each learner's kernel matches
    its reference written out in Python; and a value other than the default changes the run
    (so that a kernel ignoring it could not pass)."""
    cfg = BASE.replace(**{field: value})
    trial = prepare_trial(cfg, SEED, BASE_TRIAL)
    got = {m: compare(m, cfg, trial) for m in METHODS}
    if value != getattr(BASE, field):
        base = base_runs()
        changed = [
            m
            for m in METHODS
            for key in ("steps", "returns", "intrinsic", "Q", "Q_skill")
            if key in got[m] and not np.array_equal(got[m][key], base[m][key], equal_nan=True)
        ]
        assert changed, f"{field}={value!r} changes nothing in this run"
