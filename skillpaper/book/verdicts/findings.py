"""The book's findings beyond the paper, each registered as an entry of
:mod:`skillpaper.book.verdicts.registry`: a statistic read from named runs (this module) with a
rule of :mod:`skillpaper.book.verdicts.rules`, its thresholds, its consequence class and
constructed numbers for each outcome; the prose is in ``templates.md``."""

from __future__ import annotations

import numpy as np

from skillpaper.analysis import stats, sweep_stats
from skillpaper.book.presentation import format_p

from . import rules
from .registry import entry
from .runs import BookRuns, mean_steps, trial_means
from .stress_tables import LABELS, goal_table, goal_trials, macro_tests, size_table

#: Angle (degrees) beyond which a random goal counts as off the skills' direction.
OFF_ANGLE = 15.0


def p_label(p: float, n: int, adjusted: str = "unadjusted") -> str:
    """A p-value with its test, its runs and its adjustment, as every page prints it."""
    return f"{format_p(p)}, paired t-test over {n} trials, {adjusted}"


def p_short(p: float, n: int, adjusted: str = "unadjusted") -> str:
    """The p-value of a headline sentence: the words of :func:`p_label`, so that a p-value
    reads the same in the one-screen verdict as on every page."""
    return p_label(p, n, adjusted)


# --- class 1 and 2: the one-screen verdict --------------------------------------------------
@entry("advantage", "main_results", source="run base", consequence=2,
       rule=rules.fewer_significant, alpha=1e-3, outcomes=rules.GRADED,
       examples={"reproduced": dict(fast=30, slow=50, q=130, p=1e-9, p_text="p = 1e-09", p_short="p = 0.1"),
                 "partly": dict(fast=30, slow=50, q=130, p=0.2, p_text="p = 0.2", p_short="p = 0.1"),
                 "not reproduced": dict(fast=60, slow=50, q=130, p=1e-9, p_text="p = 1e-09", p_short="p = 0.1")},
       anchor=None)  # fmt: skip
def _advantage(runs: BookRuns):
    r = runs.results
    m = {k: mean_steps(r, k) for k in r.methods}
    p = stats.paired_t(trial_means(r, "proposed"), trial_means(r, "options"))[1]
    return dict(fast=m["proposed"], slow=m["options"], q=m["q_learning"], p=p,
                p_text=p_label(p, r.trials), p_short=p_short(p, r.trials))  # fmt: skip


_GOAL_EX = dict(n=10, n_slower=6, n_fixed=9, c151_proposed=299.7, c151_q=78.6, c151_options=160.0,
                random_proposed=128.6, random_q_learning=53.9, off_n=19, off_wins=2,
                off_angle=15, near_n=11, near_wins=9, mean_angle=22.0)  # fmt: skip


@entry("goal_fit", "stress_tests", source="runs goal:<placement> (10 goal placements)",
       consequence=1, rule=rules.fails_off_skills, share=0.5, outcomes=("fails", "holds"),
       examples={"fails": _GOAL_EX,
                 "holds": {**_GOAL_EX, "n_slower": 1, "random_proposed": 40.0}},
       anchor="sec-goal-placement")  # fmt: skip
def _goal_fit(runs: BookRuns):
    g, per = goal_table(runs), goal_trials(runs)
    P, Q, OPT = LABELS["proposed"], LABELS["q_learning"], LABELS["options"]
    slower = g[P] > g[[Q, OPT]].max(axis=1)
    rnd = per[per.placement == "random free cell per trial"]
    off = rnd["angle"] > OFF_ANGLE
    win = rnd["proposed"] < rnd["q_learning"]
    c = g.loc["corner (15,1)"]
    rl = g.loc["random free cell per trial"]
    return dict(n=len(g), n_slower=int(slower.sum()), c151_proposed=c[P], c151_q=c[Q],
                c151_options=c[OPT], random_proposed=rl[P], random_q_learning=rl[Q],
                off_n=int(off.sum()), off_wins=int((off & win).sum()), off_angle=OFF_ANGLE,
                near_n=int((~off).sum()), near_wins=int((~off & win).sum()),
                mean_angle=float(rnd["angle"].mean()), n_fixed=len(g) - 1)  # fmt: skip


_MECH_KEYS = ("positive_target", "bias_weight_grows", "trapped_in_corner", "goal_rarely_reached")
_MECH_EX = dict(w_first="0–9", w_last="250–299", rint_last=1.8, rint_over_rp=0.9, ext_last=-1.2,
                boot_last=0.6, target_last=1.2, target_first=1.5, share_last=50.0,
                btau_first=2.0, btau_last=20.0, tau_first=0.2, tau_last=0.05, fav_last=80.0,
                corner_last=70.0, reached_last=1.0, proposed=300.0, q=80.0, met=4, n_conditions=4,
                **dict.fromkeys(_MECH_KEYS, True))  # fmt: skip


@entry("failure_mechanism", "failure_remedy", source="diagnostic runs, goal (15,1)",
       consequence=1, rule=rules.all_true, keys=_MECH_KEYS, outcomes=("yes", "no"),
       examples={"yes": _MECH_EX, "no": {**_MECH_EX, "trapped_in_corner": False, "met": 3}},
       anchor="sec-failure-mechanism")  # fmt: skip
def _failure_mechanism(runs: BookRuns):
    from skillpaper.analysis.failure import mechanism_explains_failure, mechanism_table

    run = runs.diagnostics["paper"]
    mech = mechanism_table(run)
    cond = mechanism_explains_failure(mech)
    first, last = mech.iloc[0], mech.iloc[-1]
    corner = runs.run("goal:corner (15,1)")
    return dict(w_first=str(mech.index[0]), w_last=str(mech.index[-1]),
                rint_last=float(last["r_int"]), rint_over_rp=float(last["r_int"] / run["config"].r_p),
                ext_last=float(last["R_Lambda"]), boot_last=float(last["bootstrap"]),
                target_last=float(last["target"]), target_first=float(first["target"]),
                share_last=100 * float(last["r_int share"]),
                btau_first=float(first["b / tau"]), btau_last=float(last["b / tau"]),
                tau_first=float(first["tau"]), tau_last=float(last["tau"]),
                fav_last=100 * float(last["favoured"]), corner_last=100 * float(last["corner"]),
                reached_last=100 * float(last["reached"]),
                proposed=float(run["steps"].mean()), q=mean_steps(corner, "q_learning"),
                met=sum(bool(cond[k]) for k in _MECH_KEYS), n_conditions=len(_MECH_KEYS),
                **{k: bool(cond[k]) for k in _MECH_KEYS})  # fmt: skip


_REMEDY_EX = dict(picked=True, keeps_gain=True, no_worse_than_q=True, pick="tempered bias",
                  n_candidates=3, n_placements=10, keep_pct=90, kept_pct=95.0,
                  default_remedy=36.0, default_proposed=34.7, default_q=132.5,
                  random_remedy=50.0, random_proposed=128.6, random_q=53.9, test_seed=19019,
                  p_kept_text="p = 0.9", p_worse_text="p = 0.9", p_kept_short="p = 0.9",
                  p_worse_short="p = 0.9")  # fmt: skip


@entry("remedy", "failure_remedy", source="remedy development (seed 0) and test set",
       consequence=1, rule=rules.remedy_outcome,
       outcomes=("fixes", "loses_gain", "still_worse", "neither", "no_pick"),
       examples={"fixes": _REMEDY_EX, "loses_gain": {**_REMEDY_EX, "keeps_gain": False},
                 "still_worse": {**_REMEDY_EX, "no_worse_than_q": False},
                 "neither": {**_REMEDY_EX, "keeps_gain": False, "no_worse_than_q": False},
                 "no_pick": {**_REMEDY_EX, "picked": False}},
       anchor="sec-remedy")  # fmt: skip
def _remedy(runs: BookRuns):
    from skillpaper.analysis.remedy import (
        CANDIDATES,
        KEEP,
        TEST_SEED,
        development_table,
        pick_remedy,
        remedy_verdict,
    )

    dev = runs.development
    pick = pick_remedy(development_table(dev))["pick"]
    out = dict(picked=pick is not None, pick=pick or "none", n_candidates=len(CANDIDATES),
               n_placements=len(dev), keep_pct=100 * KEEP, test_seed=TEST_SEED)  # fmt: skip
    if pick is None:
        nan = float("nan")
        return {**out, "keeps_gain": False, "no_worse_than_q": False, "kept_pct": nan,
                **dict.fromkeys(("default_remedy", "default_proposed", "default_q",
                                 "random_remedy", "random_proposed", "random_q"), nan),
                **dict.fromkeys(("p_kept_text", "p_worse_text", "p_kept_short",
                                 "p_worse_short"), "p = n/a")}  # fmt: skip
    held = runs.held_out(pick)
    v = remedy_verdict(held)
    n = len(held["default room"]["remedy"])
    adj = "Holm-adjusted over the two tests of success"

    def one(key, what):
        return f"{format_p(v[key])}, one-sided paired t-test over {n} trials of {what}, {adj}"

    return {**out, "keeps_gain": v["keeps_gain"], "no_worse_than_q": v["no_worse_than_q"],
            "kept_pct": 100 * v["kept"],
            "default_remedy": v["mean_default_remedy"], "default_proposed": v["mean_default_proposed"],
            "default_q": v["mean_default_q_learning"], "random_remedy": v["mean_random_remedy"],
            "random_proposed": v["mean_random_proposed"], "random_q": v["mean_random_q_learning"],
            "p_kept_text": one("p_kept_holm", f"keeping less than {100 * KEEP:.0f} %"),
            "p_worse_text": one("p_worse_holm", "being worse than Q-learning"),
            "p_kept_short": p_short(v["p_kept_holm"], n, "one-sided, Holm-adjusted"),
            "p_worse_short": p_short(v["p_worse_holm"], n, "one-sided, Holm-adjusted")}  # fmt: skip


_MACRO_EX = dict(gap=0.98, q=132.5, macro=37.1, proposed=34.7, options=49.0, p=1e-20,
                 p_text="p = 1e-20", p_short="p = 1e-20", gap_pct=98.0, diff=2.4,
                 variant="max over all, primitive updates", n_variants=4, n_placements=10,
                 variant_all=60.0, default_variant="max over all, macro only",
                 default_macro=43.3, default_gap_pct=91.0)  # fmt: skip


@entry("macro_gap", "stress_tests", source="runs base, macro:strongest (the four readings of "
       "the macro-action rival at the ten goal placements)", consequence=1,
       rule=rules.gap_closed, most=0.5, alpha=1e-3,
       outcomes=("most_wins", "most_ties", "some_wins", "some_ties"),
       examples={"most_wins": _MACRO_EX, "most_ties": {**_MACRO_EX, "p": 0.3},
                 "some_wins": {**_MACRO_EX, "gap": 0.3},
                 "some_ties": {**_MACRO_EX, "gap": 0.3, "p": 0.3}},
       anchor="sec-macro-actions")  # fmt: skip
def _macro(runs: BookRuns):
    from skillpaper.analysis.rival import DEFAULT_VARIANT, MACRO_VARIANTS

    r, macro = runs.results, runs.run("macro:strongest")
    q, p, o = (mean_steps(r, m) for m in ("q_learning", "proposed", "options"))
    m = mean_steps(macro, "macro_actions")
    d = mean_steps(runs.run("macro"), "macro_actions")
    t = macro_tests(runs).set_index(["a", "b"]).loc[("macro_actions", "proposed")]
    gap = (q - m) / (q - p)
    table = runs.macro_variant_table
    return dict(gap=gap, gap_pct=100 * gap, q=q, macro=m, proposed=p, options=o, diff=m - p,
                variant=runs.strongest_variant, n_variants=len(MACRO_VARIANTS),
                n_placements=len(table) - 1,
                variant_all=float(table.loc["all placements", runs.strongest_variant]),
                default_variant=DEFAULT_VARIANT, default_macro=d,
                default_gap_pct=100 * (q - d) / (q - p),
                p=float(t["p_holm"]), p_short=p_short(float(t["p_holm"]), r.trials, "Holm-adjusted"),
                p_text=p_label(float(t["p_holm"]), r.trials, "Holm-adjusted over the 8 tests "
                               "of the macro-action table"))  # fmt: skip


_SIZE_EX = dict(q_over_p=[2.5, 3.5, 4.5], o_over_p=[1.3, 1.6, 2.0], sides="15, 25 and 35",
                q_text="2.5 → 3.5 → 4.5", o_text="1.3 → 1.6 → 2.0", big=35)  # fmt: skip


@entry("room_size", "stress_tests", source="runs size:15, size:25, size:35", consequence=2,
       rule=rules.grows, outcomes=("grows", "mixed"),
       examples={"grows": _SIZE_EX, "mixed": {**_SIZE_EX, "o_over_p": [1.3, 1.2, 2.0]}},
       anchor="sec-room-size")  # fmt: skip
def _room_size(runs: BookRuns):
    t = size_table(runs)["steps / shortest"]
    sides = sorted({s for s, _ in t.index})
    q = [t[(s, LABELS["q_learning"])] / t[(s, LABELS["proposed"])] for s in sides]
    o = [t[(s, LABELS["options"])] / t[(s, LABELS["proposed"])] for s in sides]
    return dict(q_over_p=q, o_over_p=o, big=max(sides),
                sides=", ".join(map(str, sides[:-1])) + f" and {sides[-1]}",
                q_text=" → ".join(f"{x:.1f}" for x in q),
                o_text=" → ".join(f"{x:.1f}" for x in o))  # fmt: skip


_DENSE_EX = dict(dense_holds=False, proposed=60.0, options=58.0, p_text="p = 0.3", n=60,
                 held="0, 15, 30 and 45")  # fmt: skip


@entry("obstacles_60", "sensitivity", source="sweep sensitivity (n_obstacles)", consequence=2,
       rule=rules.ordering_breaks, outcomes=("breaks", "holds"),
       examples={"breaks": _DENSE_EX, "holds": {**_DENSE_EX, "dense_holds": True}})  # fmt: skip
def _obstacles(runs: BookRuns):
    order = sweep_stats.ordering(runs.sweep("sensitivity"), "mean_steps").set_index("label")
    dense = order.loc["n_obstacles=60"]
    held = [n for n in (0, 15, 45) if order.loc[f"n_obstacles={n}", "holds"]]
    held = sorted(([30] if order.loc["base", "holds"] else []) + held)
    names = [str(n) for n in held]
    return dict(dense_holds=bool(dense["holds"]), proposed=float(dense["proposed"]),
                options=float(dense["options"]), n=60,
                p_text=p_label(float(dense["p_proposed_options"]), runs.results.trials),
                held=(", ".join(names[:-1]) + " and " + names[-1]) if len(names) > 1
                else "".join(names) or "none")  # fmt: skip


# --- class 3: detail ------------------------------------------------------------------------
@entry("head_start", "main_results", source="runs base, sweep intrinsic (skill_source)",
       consequence=3, rule=rules.below, key="proposed", than="other",
       outcomes=("yes", "no"),
       examples={"yes": dict(proposed=50, q=280, other=150, other_all=60),
                 "no": dict(proposed=200, q=280, other=150, other_all=60)})  # fmt: skip
def _head_start(runs: BookRuns):
    r = runs.results
    first = r.trial_curves("steps")[:, :, 0].mean(axis=1)
    other = runs.variant("intrinsic", skill_source="other_goal")
    return dict(proposed=float(first[r.index("proposed")]), q=float(first[r.index("q_learning")]),
                other=float(other.trial_curves("steps")[0, :, 0].mean()),
                other_all=mean_steps(other))  # fmt: skip


@entry("options_rise", "main_results", source="run base", consequence=3, rule=rules.below,
       key="start", than="peak", outcomes=("yes", "no"),
       examples={"yes": dict(start=100, peak=180, episode=12),
                 "no": dict(start=180, peak=180, episode=0)})  # fmt: skip
def _options_rise(runs: BookRuns):
    r = runs.results
    curve = r.trial_curves("steps")[r.index("options")].mean(axis=0)
    return dict(start=float(curve[0]), peak=float(curve.max()), episode=int(curve.argmax()))


@entry("improvement_certain", "main_results", source="run base", consequence=3,
       rule=rules.at_least, key="paired", limit=1.0, outcomes=("yes", "no"),
       examples={"yes": dict(pairs=3, paired=1.0, mw=1.0, low=1.0),
                 "no": dict(pairs=3, paired=0.9, mw=0.95, low=0.9)},
       anchor="sec-robust-statistics")  # fmt: skip
def _improvement(runs: BookRuns):
    t = stats.improvement_table(runs.results)
    paired, mw = float(t["paired"].min()), float(t["mann_whitney"].min())
    return dict(pairs=len(t), paired=paired, mw=mw, low=min(paired, mw))


@entry("constant_bonus", "ablation_intrinsic", source="runs base, sweep intrinsic (rho)",
       consequence=3, rule=rules.at_least, key="share", limit=0.8, outcomes=("yes", "no"),
       examples={"yes": dict(share=0.9, share_pct=90, blind=36, base=35, sharp=40),
                 "no": dict(share=0.5, share_pct=50, blind=36, base=35, sharp=40)})  # fmt: skip
def _constant_bonus(runs: BookRuns):
    from .claims import intrinsic_trend

    share = intrinsic_trend(runs.results)["peak_share"]
    return dict(share=share, share_pct=100 * share,
                base=mean_steps(runs.variant("intrinsic")),
                blind=mean_steps(runs.variant("intrinsic", rho=100.0)),
                sharp=mean_steps(runs.variant("intrinsic", rho=1.0)))  # fmt: skip


@entry("extrinsic_essential", "ablation_intrinsic", source="sweep intrinsic", consequence=3,
       rule=rules.below, key="q50", than="noext", outcomes=("yes", "no"),
       examples={"yes": dict(noext=90, q50=30, noboot=35, base=34),
                 "no": dict(noext=20, q50=30, noboot=35, base=34)})  # fmt: skip
def _extrinsic(runs: BookRuns):
    return dict(q50=mean_steps(runs.results, "q_learning", last=50),
                noext=mean_steps(runs.variant("intrinsic", skill_value_extrinsic=False), last=50),
                noboot=mean_steps(runs.variant("intrinsic", skill_value_bootstrap=False)),
                base=mean_steps(runs.variant("intrinsic")))  # fmt: skip


@entry("one_skill", "ablation_intrinsic", source="sweep skills (n_skills)", consequence=3,
       rule=rules.within, rel=0.1, outcomes=("same", "differs"),
       examples={"same": dict(value=36, base=35, counts="1, 3 and 10"),
                 "differs": dict(value=60, base=35, counts="1, 3 and 10")})  # fmt: skip
def _one_skill(runs: BookRuns):
    sk = runs.sweep("skills")
    counts = sorted(v["n_skills"] for v in sk.variants)
    one, ten = (mean_steps(sk.results[sk.index(n_skills=n)]) for n in (1, 10))
    return dict(value=one, base=ten,
                counts=", ".join(map(str, counts[:-1])) + f" and {counts[-1]}")  # fmt: skip


@entry("beta_saturates", "ablation_beta", source="sweep beta", consequence=3,
       rule=rules.below, key="best", than="limit", outcomes=("yes", "no"),
       examples={"yes": dict(best=0.5, limit=1.0, q=132, last4=40, last05=30),
                 "no": dict(best=2.0, limit=1.0, q=132, last4=40, last05=30)})  # fmt: skip
def _beta(runs: BookRuns):
    b = runs.sweep("beta")
    pairs = list(zip(b.variants, b.results, strict=True))
    means = {v["beta"]: mean_steps(res) for v, res in pairs}
    last = {v["beta"]: mean_steps(res, last=50) for v, res in pairs}
    return dict(best=min(means, key=means.get), limit=1.0, q=means[0.0], last4=last[4.0],
                last05=last[0.5])  # fmt: skip


@entry("deviation_stuck", "sensitivity", source="sweep sensitivity (skill_execution)",
       consequence=3, rule=rules.at_least, key="stuck", limit=1, outcomes=("yes", "no"),
       examples={"yes": dict(stuck=20, total=300, holds50="does not hold", executions=148),
                 "no": dict(stuck=0, total=300, holds50="holds", executions=148)})  # fmt: skip
def _deviation(runs: BookRuns):
    res = runs.variant("sensitivity", skill_execution="until_deviation")
    i = res.index("proposed")
    last = res.steps[i][:, :, -1]
    stuck = last == res.config.max_steps
    ok = sweep_stats.ordering(runs.sweep("sensitivity"), "last50_steps").set_index("label")
    held = bool(ok.loc["skill_execution=until_deviation", "holds"])
    execs = res.executions[i][:, :, -1][stuck]
    return dict(stuck=int(stuck.sum()), total=int(last.size),
                holds50="holds" if held else "does not hold",
                executions=float(np.median(execs)) if execs.size else 0.0)  # fmt: skip


@entry("robust", "sensitivity", source="sweep sensitivity", consequence=3,
       rule=rules.all_or_some, outcomes=("all", "some"),
       examples={"all": dict(held=20, total=20, fails="none"),
                 "some": dict(held=18, total=20, fails="n_obstacles=60")})  # fmt: skip
def _robust(runs: BookRuns):
    order = sweep_stats.ordering(runs.sweep("sensitivity"), "mean_steps")
    fails = order.loc[~order["holds"], "label"].tolist()
    return dict(held=int(order["holds"].sum()), total=len(order),
                fails=", ".join(fails) or "none")  # fmt: skip


@entry("acceptance_options", "sensitivity", source="sweep sensitivity (skill_acceptance)",
       consequence=3, rule=rules.at_least, key="cost", limit=0.0, outcomes=("yes", "no"),
       examples={"yes": dict(cost=5.0, early=55, base=50, early_p=35, base_p=34.7),
                 "no": dict(cost=-1.0, early=49, base=50, early_p=35, base_p=34.7)})  # fmt: skip
def _acceptance(runs: BookRuns):
    order = sweep_stats.ordering(runs.sweep("sensitivity"), "mean_steps").set_index("label")
    early, base = order.loc["skill_acceptance=no_revisit"], order.loc["base"]
    return dict(cost=float(early["options"] - base["options"]), early=float(early["options"]),
                base=float(base["options"]), early_p=float(early["proposed"]),
                base_p=float(base["proposed"]))  # fmt: skip


@entry("no_interruption", "stress_tests", source="runs base, noint", consequence=3,
       rule=rules.below, key="q", than="noint", outcomes=("yes", "no"),
       examples={"yes": dict(noint=160, options=49, q=132, p_text="p = 1e-5"),
                 "no": dict(noint=100, options=49, q=132, p_text="p = 1e-5")},
       anchor="sec-macro-actions")  # fmt: skip
def _no_interruption(runs: BookRuns):
    t = macro_tests(runs).set_index(["a", "b"]).loc[("options_noint", "options")]
    r = runs.results
    return dict(noint=mean_steps(runs.run("noint"), "options"), options=mean_steps(r, "options"),
                q=mean_steps(r, "q_learning"),
                p_text=p_label(float(t["p_holm"]), r.trials, "Holm-adjusted over the 8 tests "
                               "of the macro-action table"))  # fmt: skip


#: The smallest |M| printed in Sec. II.
PRINTED_MIN = 31.25
_SQ_EX = dict(value=35.0, base=34.7, rel=0.9, m_max=9.0, printed=PRINTED_MIN, options=49,
              q=132)  # fmt: skip


@entry("squared_feature", "stress_tests", source="runs base, squared", consequence=3,
       rule=rules.squared_form, rel=0.05,
       outcomes=("below_same", "below_differs", "reaches_same", "reaches_differs"),
       examples={"below_same": _SQ_EX, "below_differs": {**_SQ_EX, "value": 50},
                 "reaches_same": {**_SQ_EX, "m_max": 40},
                 "reaches_differs": {**_SQ_EX, "m_max": 40, "value": 50}},
       anchor="sec-printed-magnitude")  # fmt: skip
def _squared(runs: BookRuns):
    from .stress_tables import form_table

    f = form_table(runs)
    s, p = f.loc["squared", "mean steps"], f.loc["eq. (1) as printed", "mean steps"]
    r = runs.results
    return dict(value=s, base=p, rel=100 * (s - p) / p, m_max=f.loc["squared", "M_Λ max"],
                printed=PRINTED_MIN, options=mean_steps(r, "options"),
                q=mean_steps(r, "q_learning"))  # fmt: skip


_CTRL_EX = dict(recovers=True, control=120.0, proposed=300.0, q=80.0, p_text="p = 1e-09",
                p_q_text="p = 1e-05")  # fmt: skip


@entry("control_recovers", "failure_remedy", source="diagnostic runs, goal (15,1), r_p = 2 and 0",
       consequence=3, rule=rules.all_true, keys=("recovers",), outcomes=("yes", "no"),
       examples={"yes": _CTRL_EX, "no": {**_CTRL_EX, "recovers": False}},
       anchor="sec-failure-mechanism")  # fmt: skip
def _control(runs: BookRuns):
    from skillpaper.analysis.failure import control_recovers

    d = runs.diagnostics
    q = trial_means(runs.run("goal:corner (15,1)"), "q_learning")
    c = control_recovers(d["paper"]["steps"].mean(axis=(1, 2)),
                         d["control"]["steps"].mean(axis=(1, 2)), q)  # fmt: skip
    n = len(q)
    return dict(recovers=c["recovers"], control=c["control"], proposed=c["proposed"],
                q=c["q_learning"], p_text=p_label(c["p"], n), p_q_text=p_label(c["p_vs_q"], n))  # fmt: skip
