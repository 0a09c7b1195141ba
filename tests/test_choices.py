"""The [choice] alternatives of SPEC §3 and §6 that live in the proposed method's kernel:
where the half point splits an execution (``feature_split``), whether a skill ends at the
first deviating action (``skill_execution``), and the r_int of cut-short executions
(``cut_short_intrinsic``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import hand_M

from skillpaper import PaperConfig, prepare_trial, run_experiment
from skillpaper.engine.invariant_feature import half_split
from skillpaper.engine.proposed import _execution_reward
from skillpaper.engine.records import PARTIAL_SEQUENCE, PARTIAL_ZERO, SkillRule
from skillpaper.engine.skills import feature_sequence

READINGS = [[0.0, 4.0], [1.0, 3.0], [2.0, 4.0], [2.0, 2.0], [3.0, 4.0]]  # k = 4 actions


def update(split_rule, partial_rule, complete, m_skill=1.5):
    """r_int of an execution of 4 steps with READINGS, by the kernel of the skill update."""
    rule = SkillRule.from_config(PaperConfig())._replace(
        split_rule=split_rule, partial_rule=partial_rule
    )
    return _execution_reward(np.array(READINGS), 4, m_skill, rule, complete)


def test_half_split_rules():
    assert [half_split(n) for n in (3, 4, 9, 10)] == [1, 1, 4, 4]
    assert [half_split(n, "ceil") for n in (3, 4, 9, 10)] == [2, 3, 5, 6]
    with pytest.raises(ValueError, match="feature_split='middle'"):
        half_split(9, "middle")


@pytest.mark.parametrize(("rule", "split"), [(0, 2), (1, 3)])
def test_split_rule_reaches_eq1(rule, split):
    expected = 2.0 * math.exp(-abs(hand_M(READINGS, split) - 1.5) / 10.0)  # eq. (7)
    assert update(rule, PARTIAL_SEQUENCE, True) == pytest.approx(expected, rel=1e-12)


def test_cut_short_intrinsic_rule():
    partial = update(0, PARTIAL_SEQUENCE, complete=False)
    assert partial == pytest.approx(update(0, PARTIAL_SEQUENCE, complete=True))
    assert partial > 0
    assert update(0, PARTIAL_ZERO, complete=False) == 0.0
    assert update(0, PARTIAL_ZERO, complete=True) == pytest.approx(partial)  # complete: kept


def test_skill_M_follows_the_split_rule(paper_config):
    cfg = paper_config.replace(feature_split="ceil")
    trial = prepare_trial(cfg, 0, 0)
    sk = trial.skills[0]
    states, _ = sk.room.walk(sk.actions)
    xi = feature_sequence(sk.room, states)
    assert sk.M == pytest.approx(hand_M(xi, half_split(len(xi), "ceil")), rel=1e-9)


def _run(cfg, trial, experiment=0):
    return run_experiment("proposed", cfg, trial, seed=0, experiment=experiment)


def test_until_deviation_is_fixed_length_when_the_skill_is_always_followed():
    """With a bias so large that the skill's action is always drawn (a large r_p keeps every
    skill value positive), no execution deviates: the two rules give the same bits."""
    base = PaperConfig(episodes=20, beta=1e6, r_p=100.0)
    trial = prepare_trial(base, 0, 0)
    a = _run(base, trial)
    b = _run(base.replace(skill_execution="until_deviation"), trial)
    for key in ("steps", "returns", "collisions", "executions", "intrinsic"):
        np.testing.assert_array_equal(a[key], b[key])


def test_until_deviation_ends_executions_early():
    """At the paper's beta the agent deviates often, so executions end sooner and there are
    more of them per step."""
    base = PaperConfig(episodes=30)
    trial = prepare_trial(base, 0, 0)
    fixed = _run(base, trial)
    early = _run(base.replace(skill_execution="until_deviation"), trial)
    rate = lambda out: out["executions"].sum() / out["steps"].sum()  # noqa: E731
    assert rate(early) > 1.2 * rate(fixed)


def test_choice_validation():
    for name in ("feature_split", "skill_execution", "cut_short_intrinsic"):
        with pytest.raises(ValueError, match=name):
            PaperConfig(**{name: "nonsense"})
