"""skillpaper.analysis.rooms_example, the rooms example of Sutton, Precup & Singh (1999): the
four-rooms layout, the slip, the claim rules and their pinned counts, and that the defaults
leave every learner's bits unchanged. (The option models, value iteration, the hallway
options and learner and SMDP Q-learning: test_planning, test_hallway_options,
test_hallway_learner, test_smdp_q_learning.)"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from numba import njit

from skillpaper import PaperConfig
from skillpaper.analysis import rooms_example as rx
from skillpaper.analysis.rooms_example import (
    G1,
    G2,
    READINGS,
    START,
    claim1_holds,
    claim4_holds,
    iteration_table,
    planning_claims,
    smoothed_curve,
)
from skillpaper.engine.environment import (
    FOUR_ROOMS_MAP,
    Room,
    _slip,
    four_rooms,
    four_rooms_cell,
    slip_probabilities,
)
from skillpaper.engine.hallway_options import room_cells
from skillpaper.engine.protocol import prepare_trial, run_experiment
from skillpaper.runs.protocol import run_protocol


# --- layout -------------------------------------------------------------------------------
def test_four_rooms_layout_matches_the_map():
    room = four_rooms()
    assert int((room.blocked == 0).sum()) == 104
    for r, row in enumerate(FOUR_ROOMS_MAP):
        for c, ch in enumerate(row):
            x, y = four_rooms_cell(r, c)
            assert room.blocked[room.state(x, y)] == (ch == "w")
    label, names = room_cells(room)
    sizes = {n: int((label == i).sum()) for i, n in enumerate(names)}
    assert sizes == {"upper-left": 25, "upper-right": 30, "lower-left": 25, "lower-right": 20}
    assert START == (1, 11) and G1 == (9, 5) and G2 == (9, 3)


def test_four_rooms_config_validation():
    cfg = PaperConfig(layout="four_rooms", room_size=11, n_obstacles=0, start_y=11, goal_x=9,
                      goal_y=5, n_skills=0)  # fmt: skip
    trial = prepare_trial(cfg, 0, 0, with_skills=False)
    assert trial.room.layout == "four_rooms" and trial.shortest_path == 8 + 6
    with pytest.raises(ValueError, match="room_size=11"):
        PaperConfig(layout="four_rooms")
    with pytest.raises(ValueError, match="wall cell"):
        cfg.replace(goal_x=6, goal_y=1)
    with pytest.raises(ValueError, match="action_success"):
        PaperConfig(action_success=0.0)
    with pytest.raises(ValueError, match="layout"):
        PaperConfig(layout="rooms")


# --- slip ---------------------------------------------------------------------------------
@njit(cache=False)
def _draw_slips(a, p, rng, n):
    out = np.zeros(4, dtype=np.int64)
    for _ in range(n):
        out[_slip(a, p, rng)] += 1
    return out


def test_slip_splits_one_third_into_ninths():
    counts = _draw_slips(1, 2 / 3, np.random.default_rng(0), 90_000) / 90_000
    assert counts == pytest.approx([1 / 9, 2 / 3, 1 / 9, 1 / 9], abs=0.005)


@pytest.mark.parametrize("p", [2 / 3, 0.25, 0.9, 1.0])
@pytest.mark.parametrize("a", range(4))
def test_slip_kernel_draws_from_slip_probabilities(a, p):
    """One source of truth: the ``_slip`` kernel (which cannot call Python) draws with the
    frequencies of ``slip_probabilities``, the distribution every table of the slip uses."""
    n = 400_000  # 5 standard errors of a 1/9 are 0.0025: a 3 % error of one direction shows
    counts = _draw_slips(a, p, np.random.default_rng(a), n) / n
    expected = slip_probabilities(a, p)
    assert expected[a] == p and expected.sum() == pytest.approx(1.0, abs=1e-15)
    assert np.all(np.abs(counts - expected) <= 5 * np.sqrt(expected * (1 - expected) / n) + 1e-12)


@pytest.mark.parametrize("bad", [0.0, 1.5, float("nan"), True, "2/3"])
def test_slip_probabilities_refuses_what_the_config_refuses(bad):
    with pytest.raises(ValueError, match="action_success"):
        slip_probabilities(0, bad)
    with pytest.raises(ValueError, match="action_success"):
        PaperConfig(action_success=bad)


def test_no_slip_draws_nothing():
    rng = np.random.default_rng(5)
    assert (_draw_slips(2, 1.0, rng, 1000) == [0, 0, 1000, 0]).all()
    assert rng.random() == np.random.default_rng(5).random()


@pytest.mark.parametrize("method", ["q_learning", "options", "proposed", "macro_actions"])
def test_slip_runs_through_every_learner(method):
    cfg = PaperConfig(episodes=5, action_success=2 / 3, skill_episodes=300)
    base = PaperConfig(episodes=5)
    trial = prepare_trial(base, 0, 0)
    slip = run_experiment(method, cfg, trial, 0, 0)["steps"]
    plain = run_experiment(method, base, trial, 0, 0)["steps"]
    assert not np.array_equal(slip, plain)


# --- the defaults give today's bits ---------------------------------------------------------
#: SHA-256 of the five per-episode arrays of this small run of all four learners, recorded
#: with the engine before ``layout`` and ``action_success`` existed.
BITS_BEFORE = "e5ec47a103012725a536069c68122bcfc8dd2b695e521b953f2e44118d0ab426"


def test_defaults_give_the_bits_of_before():
    res = run_protocol(PaperConfig(episodes=60), methods=("q_learning", "options", "proposed",
                       "macro_actions"), trials=2, experiments=2, seed=3, workers=1)  # fmt: skip
    h = hashlib.sha256()
    for name in ("steps", "returns", "collisions", "intrinsic", "executions"):
        h.update(np.ascontiguousarray(getattr(res, name)).tobytes())
    assert h.hexdigest() == BITS_BEFORE


# --- the claims: pinned per-iteration counts for the pinned reading -------------------------
def test_pinned_reading_per_iteration_counts():
    """Pinned reading: accurate = within 1 %, V_0(G) = 1, slip 2/3, subgoal-optimal hallway
    policies, an option ends at once in a hallway, goal-aware models, G2 = (row 9, col 9)."""
    c = planning_claims(READINGS["pinned"], iterations=6)
    got = {k: iteration_table(run) for k, run in c["runs"].items()}
    t = got["A", "G1"]
    assert t["non-zero"].tolist() == [1, 3, 9, 19, 29, 38, 46]
    assert t["within 1 %"].tolist() == [1] * 7
    assert t["within 5 %"].tolist() == [1, 1, 1, 1, 1, 1, 3]
    assert not t["greedy optimal"].any()
    t = got["H", "G1"]
    assert t["non-zero"].tolist() == [1, 53, 104, 104, 104, 104, 104]
    assert t["within 1 %"].tolist() == [1, 40, 49, 49, 51, 51, 53]
    assert t["within 5 %"].tolist() == [1, 49, 51, 51, 53, 103, 104]
    assert t["greedy optimal"].tolist() == [False] + [True] * 6
    t = got["A∪H", "G2"]
    assert t["non-zero"].tolist() == [1, 22, 79, 104, 104, 104, 104]
    assert t["within 1 %"].tolist() == [1] * 7
    assert t["within 5 %"].tolist() == [1, 1, 1, 2, 3, 6, 12]
    assert not t["greedy optimal"].any()
    assert not c["claim1"]["holds"] and not c["claim2"]["holds"] and not c["claim3"]["holds"]
    assert c["claim2"]["greedy optimal after 2"] and c["claim3"]["corner overwritten at 4"]


def test_claims_hold_under_their_generous_readings():
    nz1 = planning_claims(READINGS["nonzero"])
    assert nz1["claim1"]["holds"] and nz1["claim2"]["holds"] and not nz1["claim3"]["holds"]
    nz0 = planning_claims(READINGS["V0(G)=0, nonzero"])
    assert nz0["claim3"]["holds"] and not nz0["claim2"]["holds"]


def test_claim1_rule_sees_a_frontier_that_jumps():
    run = planning_claims(READINGS["nonzero"])["runs"]["A", "G1"]
    assert claim1_holds(run)["steps"][:3] == [1, 1, 1]
    V = run.V.copy()
    V[2] = V[3]  # iteration 2 valued as far as iteration 3: the frontier jumps by two
    from dataclasses import replace

    assert not claim1_holds(replace(run, V=V))["holds"]


def test_claim4_rule_and_smoothing():
    rng = np.random.default_rng(0)
    n = 1000
    e = np.arange(1, n + 1)
    base = {("A", g): 500 / e + 30 for g in ("G1", "G2")}
    curves = {
        **base,
        ("H", "G1"): 50 / e + 28, ("A∪H", "G1"): 80 / e + 29,
        ("H", "G2"): 200 / e + 60, ("A∪H", "G2"): 200 / e + 31,
    }  # fmt: skip
    curves = {k: v[None, :] + rng.normal(0, 0.01, (2, n)) for k, v in curves.items()}
    assert claim4_holds(curves)["holds"]
    bad = dict(curves)
    bad["H", "G2"] = curves["A", "G2"] - 1  # H no longer worst
    assert not claim4_holds(bad)["holds"]
    x, y = smoothed_curve(np.ones((2, 300)))
    assert x.size == 100 + 20 and x[100] == 105.5 and np.all(y == 1)


def test_mirrored_skills_see_the_same_readings():
    from skillpaper.analysis.rooms_example import mirrored_skills
    from skillpaper.engine.skills import Skill

    obstacles = np.array([[2, 2], [3, 4], [4, 3]])
    room = Room(size=5, obstacles=obstacles)
    acts = np.array([1, 1, 1, 1, 0, 0, 0, 0])  # right x 4, up x 4: to the goal (5, 5)
    flipped = Room(size=5, obstacles=np.c_[obstacles[:, 0], 6 - obstacles[:, 1]], start=(1, 5),
                   goal=(5, 1))  # fmt: skip
    (sk,) = mirrored_skills([Skill(actions=acts, M=1.5, room=room, policy=None, episodes=0)])
    assert sk.M == 1.5 and list(sk.actions) == [1, 1, 1, 1, 2, 2, 2, 2]
    s_a, xi_a = room.walk(acts)
    s_b, xi_b = flipped.walk(sk.actions)
    np.testing.assert_allclose(xi_a, xi_b)
    assert s_a[-1] == room.goal_state and s_b[-1] == flipped.goal_state


def test_paper_ordering_rule():
    from skillpaper.analysis.rooms_example import paper_ordering

    rng = np.random.default_rng(0)
    q = 100 + rng.normal(0, 1, 30)
    o = q - 20 + rng.normal(0, 1, 30)
    pr = o - 20 + rng.normal(0, 1, 30)
    assert paper_ordering(q, o, pr)["holds"]
    assert not paper_ordering(q, pr, o)["holds"]  # options better than proposed
    assert not paper_ordering(q, o, o - 0.01 + rng.normal(0, 1, 30))["holds"]  # no clear gap


# --- the macro-action rival of the four-rooms study -----------------------------------------
def test_the_study_runs_the_strongest_macro_reading():
    """The four-rooms macro-actions are the rival chapter's strongest reading: the max over
    all choices with primitive updates inside macro-actions, both config fields set."""
    from skillpaper.analysis.rival import MACRO_VARIANTS
    from skillpaper.engine.records import MacroRule

    assert rx.MACRO_VARIANT in MACRO_VARIANTS
    cfg = rx.four_rooms_config("G2", 2 / 3).replace(**rx.macro_changes())
    assert MacroRule.from_config(cfg) == MacroRule(True, True)
    with pytest.raises(ValueError, match="variant"):
        rx.macro_changes("max over everything")


def test_four_rooms_table_orders_and_compares_with_the_macro_rival():
    """A synthetic study: proposed 10, options 20, Q 30, macro 15 (+ noise per trial) at every
    case: the ordering holds and the method leads the macro rival in every row."""
    rng = np.random.default_rng(0)
    level = {"proposed": 10, "options": 20, "q_learning": 30, "macro_actions": 15}
    study = {
        (g, p, m, k): level[m] + rng.normal(0, 0.5, (12, 2, 5))
        for g, p in rx.FOUR_ROOMS_CASES for m, k in rx.FOUR_ROOMS_LEARNERS
    }  # fmt: skip
    t = rx.four_rooms_table(study)
    assert len(t) == 8 and t["macro-actions"].notna().all()
    assert (t["paper's ordering"] == "holds").all() and (t["proposed leads macro"] == "yes").all()
    study[("G1", 1.0, "macro_actions", "up_right")] -= 7.0  # now faster than the method
    t = rx.four_rooms_table(study)
    assert (t["proposed leads macro"] == "no").sum() == 1


# --- which readings make claims 1-3 hold, and by how much -----------------------------------
def test_greedy_reading_is_optimal_choice_per_state():
    """At the converged values every greedy choice is optimal; at V_0 (only the goal valued)
    with the slip, not every one is; ``accurate`` refuses the greedy reading."""
    run = rx.planning_run("H", rx.G1, rx.with_reading(), iterations=30)
    assert run.greedy_ok[-1][run.free].all() and not run.greedy_ok[0][run.free].all()
    assert (rx.run_accurate(run, "greedy") == run.greedy_ok).all()
    with pytest.raises(ValueError, match="run_accurate"):
        rx.accurate(run.V, run.Vstar, "greedy")


def test_claim_margins_deterministic_and_slip():
    """Deterministic moves, V_0(G) = 1: claim 1 holds under every reading, all ten radius
    steps of one cell, and claim 2 at 1 % with all 104 states; with the 2/3 slip claim 1
    holds only read as non-zero."""
    det = rx.planning_claims(rx.with_reading(action_success=1.0))
    for a in rx.ACCURACIES:
        assert rx.claim_margins(det, a)["1"] == (True, 10, 10)
    assert rx.claim_margins(det, "1%")["2"] == (True, 104, 104)
    slip = rx.planning_claims(rx.with_reading())
    held = {a: rx.claim_margins(slip, a)["1"][0] for a in rx.ACCURACIES}
    assert held == {"nonzero": True, "1%": False, "5%": False, "greedy": False}


def _fake_margins(holds):
    """Margins where claim c holds exactly at the (setting, accuracy) pairs in holds[c]."""
    return {
        (i, a): {c: ((i, a) in holds.get(c, ()), 1, 2) for c in ("1", "2", "3")}
        for i in range(len(rx.SETTINGS)) for a in rx.ACCURACIES
    }  # fmt: skip


def test_wording_stronger_rule():
    """Setting 0 is the text's (slip, V_0(G) = 1, goal-aware); setting 4 is deterministic. A
    claim holding at 5 % in the text's setting is not 'stronger'; one holding only when
    deterministic or non-zero is."""
    m = _fake_margins({"1": {(0, "5%")}, "2": {(4, "1%"), (0, "nonzero")}, "3": set()})
    w = rx.wording_stronger(m)
    assert (w["1"], w["2"], w["3"]) == (False, True, True)
    assert len(w["holds_under"]["2"]) == 2 and w["holds_under"]["3"] == []
    t = rx.margins_table(m)
    assert len(t) == len(rx.SETTINGS) and "5 % ✓ 1/2" in t.loc[0, "claim 1"]
    assert "1 % ✗ 1/2" in t.loc[0, "claim 1"]


# --- claim 5: intra-option learning ---------------------------------------------------------
def test_intra_option_learning_approaches_the_option_models():
    """Random behaviour, 20 000 steps: the error to the exact option values falls from the
    first checkpoint to the last by a quarter at least; bad arguments are refused."""
    out = rx.intra_option_values(20_000, seed=1, checkpoints=4)
    e = out["errors"]
    assert e.shape == (4,) and e[-1] < 0.75 * e[0]
    assert (out["steps"] == [5_000, 10_000, 15_000, 20_000]).all()
    with pytest.raises(ValueError, match="checkpoints"):
        rx.intra_option_values(5, checkpoints=10)


def test_intra_option_run_is_the_values_at_the_scales_steps_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path))
    monkeypatch.setitem(rx.INTRA_STEPS, "smoke", 400)
    calls = []
    values = rx.intra_option_values
    monkeypatch.setattr(rx, "intra_option_values", lambda *a: calls.append(a) or values(*a))
    first = rx.intra_option_run("smoke", seed=2)
    assert calls == [(400, 2)] and set(first) == set(rx.INTRA_ARRAYS)
    again = rx.intra_option_run("smoke", seed=2)  # read from its file
    assert len(calls) == 1
    expected = values(400, 2)
    for name in rx.INTRA_ARRAYS:
        assert (
            np.array_equal(again[name], expected[name])
            and again[name].dtype == expected[name].dtype
        )
    path = rx.intra_option_request("smoke", 2)[1]
    assert path.parent == tmp_path and path.name.startswith("rooms-intra-")
    assert rx.intra_option_request("smoke", 3)[1] != path
    path.write_bytes(b"damaged")
    rx.intra_option_run("smoke", seed=2)  # a corrupt file is recomputed and replaced
    assert len(calls) == 2 and rx.intra_option_run("smoke", seed=2)["errors"].size == 10
    monkeypatch.delitem(rx.INTRA_STEPS, "paper")
    with pytest.raises(ValueError, match="scale='paper' has no intra-option run"):
        rx.intra_option_request("paper")


def test_claim5_rule():
    assert rx.claim5_holds([0.5, 0.2, 0.1, 0.04])["holds"]
    assert not rx.claim5_holds([0.5, 0.2, 0.1, 0.06])["holds"]  # not close enough
    assert not rx.claim5_holds([0.5, 0.6, 0.1, 0.2, 0.04])["holds"]  # rises twice


def test_a_planning_run_is_computed_once_and_cannot_be_changed():
    reading = rx.with_reading()
    run = rx.planning_run("H", rx.G1, reading, iterations=3)
    assert rx.planning_run("H", list(rx.G1), reading, iterations=3) is run
    assert rx.planning_run("H", rx.G1, reading, iterations=4) is not run
    assert run.V.shape[0] == 4
    with pytest.raises(ValueError, match="read-only"):
        run.V[0, 0] = 1.0
    with pytest.raises(ValueError, match="option_set='B' is not one of"):
        rx.planning_run("B", rx.G1, reading)
