"""The remedies of SPEC §11 and the diagnostics path of the proposed kernel: every value of
each remedy through the kernel against Algorithm 1 written out here with the remedy, the
diagnostics' sums against the same reference, and the defaults the paper's method bit for
bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skillpaper import PaperConfig, invariant_feature, prepare_trial
from skillpaper.analysis.failure import corner_region
from skillpaper.engine.environment import _reward, reward_params
from skillpaper.engine.proposed import DIAGNOSTICS
from skillpaper.engine.protocol import (
    _ACTION_STREAM,
    _LEARNING,
    _SKILL_STREAM,
    run_experiment,
    stream,
)
from skillpaper.engine.softmax import softmax_probabilities

SEED = 0
#: Short runs whose temperature falls fast, so that tau / tau0 is far from 1.
BASE = PaperConfig(episodes=6, max_steps=80, tau0=0.5, tau_decay=3.0, goal_x=15, goal_y=1)


def choice(values, tau, u):
    p = softmax_probabilities(values, tau)
    return int(min(np.searchsorted(np.cumsum(p), u, side="right"), len(p) - 1))


def reference(cfg, trial, experiment, region):
    """Algorithm 1 with the two remedies and the diagnostics' per-episode sums, in Python
    (fixed-length executions, the partial-sequence r_int and the floor split: BASE's
    settings)."""
    room, skills = trial.room, trial.skills
    rewards = reward_params(cfg.step_reward, cfg.collision_reward, cfg.goal_reward, cfg.reward_rule)
    rng_a = stream(SEED, trial.index, _LEARNING, experiment, _ACTION_STREAM)
    rng_k = stream(SEED, trial.index, _LEARNING, experiment, _SKILL_STREAM)
    g, alpha = cfg.gamma, cfg.alpha
    Q = np.zeros((room.blocked.size, 4))
    QL = np.full((room.blocked.size, len(skills)), cfg.skill_value_init)
    diag = np.zeros((cfg.episodes, len(DIAGNOSTICS)))
    col = {name: i for i, name in enumerate(DIAGNOSTICS)}
    steps, rints = [], []
    history = []  # every r_int of the experiment so far (centring)

    def update(e, s_lam, lam, k, R, s_end, readings, complete):
        r_int = 0.0
        split = (k + 1 - 1) // 2
        if 1 <= split <= k:
            M = invariant_feature(np.array(readings), split=split)
            r_int = cfg.r_p * math.exp(-abs(M - skills[lam].M) / cfg.rho)
        history.append(r_int)
        used = r_int - np.mean(history) if cfg.intrinsic_centred else r_int
        boot = g**k * Q[s_end].max()
        QL[s_lam, lam] = (1 - alpha) * QL[s_lam, lam] + alpha * (used + R + boot)
        diag[e, col["updates"]] += 1
        diag[e, col["r_int"]] += used
        diag[e, col["extrinsic"]] += R
        diag[e, col["bootstrap"]] += boot
        return r_int

    for e in range(cfg.episodes):
        tau = cfg.tau0 * math.exp(-e / cfg.tau_decay)
        s = room.start_state
        lam = choice(QL[s], tau, rng_k.random())
        s_lam, k, R, readings = s, 0, 0.0, [room.xi(s, origin=s)]
        t, r_ep, reached = 0, [], False
        while t < cfg.max_steps:
            a_lam = skills[lam].actions[k]
            b = cfg.beta * g**-k * QL[s_lam, lam]
            if cfg.bias_tempered:
                b *= tau / cfg.tau0
            values = Q[s].copy()
            values[a_lam] += b
            a = choice(values, tau, rng_a.random())
            diag[e, col["bias"]] += b
            diag[e, col["bias_over_tau"]] += b / tau
            diag[e, col["favoured"]] += a == a_lam
            diag[e, col["in_region"]] += region[s]
            s2, collided = room.step(s, a)
            done = s2 == room.goal_state
            r = _reward(collided, done, rewards)
            Q[s, a] = (1 - alpha) * Q[s, a] + alpha * (r + g * Q[s2].max())
            R += g**k * r
            k += 1
            readings.append(room.xi(s2, origin=room.start_state))
            t += 1
            complete = k == skills[lam].length
            if complete or done:
                r_ep.append(update(e, s_lam, lam, k, R, s2, readings, complete))
                k, R = 0, 0.0
                if not done:
                    lam = choice(QL[s2], tau, rng_k.random())
                    s_lam = s2
                    readings = [room.xi(s2, origin=room.start_state)]
            s = s2
            if done:
                reached = True
                break
        if k > 0:
            r_ep.append(update(e, s_lam, lam, k, R, s, readings, False))
        diag[e, col["steps"]] = t
        diag[e, col["reached"]] = reached
        steps.append(t)
        rints.append(np.mean(r_ep) if r_ep else np.nan)
    return {"steps": np.array(steps), "intrinsic": np.array(rints), "Q": Q, "Q_skill": QL,
            "diagnostics": diag}  # fmt: skip


@pytest.fixture(scope="module")
def trial():
    return prepare_trial(BASE, SEED, 1)


@pytest.mark.parametrize("centred", [False, True])
@pytest.mark.parametrize("tempered", [False, True])
def test_every_remedy_value_through_the_kernel(trial, centred, tempered):
    """The kernel (through run_experiment's diagnostics path) against the reference, for
    each value of each remedy; the diagnostics' sums agree too."""
    cfg = BASE.replace(intrinsic_centred=centred, bias_tempered=tempered)
    region = corner_region(trial.room)
    got = run_experiment("proposed", cfg, trial, SEED, 0, diagnostics=region)
    ref = reference(cfg, trial, 0, region)
    assert np.array_equal(got["steps"], ref["steps"])
    np.testing.assert_allclose(got["intrinsic"], ref["intrinsic"], rtol=1e-9, atol=1e-12)
    for key in ("Q", "Q_skill", "diagnostics"):
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-9, atol=1e-9, err_msg=key)
    fast = run_experiment("proposed", cfg, trial, SEED, 0)  # the fast path: the same run
    for key in ("steps", "returns", "collisions", "intrinsic", "executions", "visits", "Q"):
        assert np.array_equal(fast[key], got[key], equal_nan=True), key
    if centred or tempered:  # the remedy changes the run, so a kernel ignoring it fails
        paper = run_experiment("proposed", BASE, trial, SEED, 0)
        assert not np.array_equal(paper["Q_skill"], got["Q_skill"])


def test_the_remedies_default_to_the_paper():
    cfg = PaperConfig()
    assert (cfg.intrinsic_centred, cfg.bias_tempered) == (False, False)
    assert (cfg.macro_max_over_macros, cfg.macro_primitive_updates) == (True, False)


def test_diagnostics_only_for_the_proposed_method(trial):
    region = corner_region(trial.room)
    with pytest.raises(ValueError, match="proposed method only"):
        run_experiment("q_learning", BASE, trial, SEED, 0, diagnostics=region)
    with pytest.raises(ValueError, match="mask of shape"):
        run_experiment("proposed", BASE, trial, SEED, 0, diagnostics=region[:-1])
