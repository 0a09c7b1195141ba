"""The tables, figure and numbers of the failure-and-remedy chapter, computed from the runs of
:class:`skillpaper.book.verdicts.runs.BookRuns` (the chapter only draws and glues them; its verdict
sentences are the registry's entries ``macro_gap``, ``failure_mechanism``,
``control_recovers`` and ``remedy``)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skillpaper.analysis.stress import GOAL_PLACEMENTS
from skillpaper.book.presentation import format_p

from .runs import BookRuns, trial_means

__all__ = ["variant_shown", "mechanism_tables", "mechanism_shown", "development_shown",
           "held_out_shown", "chapter_numbers", "figure_mechanism"]  # fmt: skip

#: Columns of the mechanism table shown in percent.
_PCT = ("intrinsic share", "favoured", "corner", "reached")
_PCT_RAW = ("r_int share", "favoured", "corner", "reached")


def variant_shown(runs: BookRuns) -> pd.DataFrame:
    """:attr:`BookRuns.macro_variant_table` with Q-learning's and the proposed method's mean
    steps (development runs, seed 0) as the first two columns."""
    dev, table = runs.development, runs.macro_variant_table.copy()
    for key, name in (("proposed", "proposed"), ("q_learning", "Q-learning")):
        col = [float(np.mean(dev[p][key])) for p in GOAL_PLACEMENTS]
        table.insert(0, name, [*col, float(np.mean(col))])
    return table


def mechanism_tables(runs: BookRuns) -> tuple[pd.DataFrame, pd.DataFrame]:
    """:func:`skillpaper.analysis.failure.mechanism_table` of the paper's r_p and of the control."""
    from skillpaper.analysis.failure import mechanism_table

    d = runs.diagnostics
    return mechanism_table(d["paper"]), mechanism_table(d["control"])


def mechanism_shown(runs: BookRuns) -> pd.DataFrame:
    """The two mechanism tables as the page shows them, transposed so that the column fits:
    one column per window of episodes, one row per quantity (the terms of eq. (5) of the
    paper's run, then the behaviour of the paper's run and of the control), as text (shares
    in %, steps whole, the rest with 2 decimals)."""
    mech, ctrl = mechanism_tables(runs)
    cols = ["r_int", "R_Lambda", "bootstrap", "target", "r_int share", "b / tau", "favoured",
            "corner", "reached", "steps"]  # fmt: skip
    behaviour = ["b / tau", "favoured", "corner", "reached", "steps"]
    rows = {}
    for run, table, names in (("peak intrinsic reward 2 (paper)", mech, cols),
                              ("peak intrinsic reward 0 (control)", ctrl, behaviour)):  # fmt: skip
        for c in names:
            fmt = "{:.1%}" if c in _PCT_RAW else "{:.0f}" if c == "steps" else "{:.2f}"
            rows[(run, _READER.get(c, c))] = [fmt.format(x) for x in table[c]]
    out = pd.DataFrame.from_dict(rows, orient="index", columns=list(mech.index))
    out.index = pd.MultiIndex.from_tuples(out.index)
    out.columns.name = "episodes"
    return out


#: Readers' names of the mechanism table's columns.
_READER = {"r_int": "intrinsic reward", "R_Lambda": "extrinsic return R_Λ",
           "r_int share": "intrinsic share", "b / tau": "b / τ"}  # fmt: skip


def _pick(runs: BookRuns):
    from skillpaper.analysis.remedy import development_table, pick_remedy

    table = development_table(runs.development)
    return table, pick_remedy(table)["pick"]


def development_shown(runs: BookRuns) -> pd.DataFrame:
    """:func:`skillpaper.analysis.remedy.development_table` with readers' column names."""
    table, _ = _pick(runs)
    return table.rename(columns={"q_learning": "Q-learning", "proposed": "proposed (paper)"})


def held_out_shown(runs: BookRuns) -> pd.DataFrame:
    """The test set of the picked remedy: mean steps per room and the remedy's two-sided
    paired t-tests against Q-learning and the paper's method (Holm over the four)."""
    from skillpaper.analysis.remedy import held_out_runs, remedy_verdict

    _, pick = _pick(runs)
    if pick is None:
        return pd.DataFrame({"result": ["no remedy was picked on development"]})
    v = remedy_verdict(held_out_runs(pick, runs.scale))
    rows = {}
    for room, key in (("paper's room", "default"), ("random goals", "random")):
        rows[room] = {"Q-learning": v[f"mean_{key}_q_learning"],
                      "proposed (paper)": v[f"mean_{key}_proposed"],
                      f"remedy: {pick}": v[f"mean_{key}_remedy"],
                      "remedy vs Q-learning": format_p(v[f"p_{key}_q_learning_holm"]),
                      "remedy vs proposed": format_p(v[f"p_{key}_proposed_holm"])}  # fmt: skip
    return pd.DataFrame(rows).T


def chapter_numbers(runs: BookRuns) -> dict:
    """The numbers (and names) of the chapter's prose that no registry entry holds."""
    from skillpaper.analysis.remedy import CANDIDATES, DEFAULT_ROOM, DEV_SEED, TEST_SEED
    from skillpaper.analysis.rival import DEFAULT_VARIANT, rival_comparison

    r, vt, strongest = runs.results, runs.macro_variant_table, runs.strongest_variant
    out = {"fr_trials": r.trials, "fr_experiments": r.experiments, "fr_strongest": strongest,
           "fr_default_variant": DEFAULT_VARIANT, "fr_dev_seed": DEV_SEED,
           "fr_test_seed": TEST_SEED}  # fmt: skip
    for v in vt.columns:
        key = v.replace(" ", "_").replace(",", "")
        out[f"fr_v_{key}_default"] = float(vt.loc[DEFAULT_ROOM, v])
        out[f"fr_v_{key}_all"] = float(vt.loc["all placements", v])
    out["fr_v_strongest_default"] = float(vt.loc[DEFAULT_ROOM, strongest])
    out["fr_v_strongest_all"] = float(vt.loc["all placements", strongest])
    best = str(vt.loc[DEFAULT_ROOM].idxmin())
    out["fr_best_default_variant"] = best
    out["fr_v_best_default"] = float(vt.loc[DEFAULT_ROOM, best])
    prop, ql = trial_means(r, "proposed"), trial_means(r, "q_learning")
    out["fr_proposed_default"] = float(prop.mean())
    for name, variant in (("strong", strongest), ("old", DEFAULT_VARIANT)):
        c = rival_comparison(prop, trial_means(runs.macro_variants[(variant, DEFAULT_ROOM)],
                                               "macro_actions"), ql)  # fmt: skip
        out[f"fr_{name}_diff"] = c["diff"]
        out[f"fr_{name}_p"] = (
            f"{format_p(c['p'])}, paired t-test over {r.trials} trials, unadjusted"
        )
        out[f"fr_{name}_gap"] = 100 * c["gap_closed"]
        out[f"fr_{name}_poi"] = c["poi"]
    mech, ctrl = mechanism_tables(runs)
    first, last = mech.iloc[0], mech.iloc[-1]
    out["fr_w_first"], out["fr_w_last"] = str(mech.index[0]), str(mech.index[-1])
    for key, col in (("rint", "r_int"), ("ext", "R_Lambda"), ("boot", "bootstrap"),
                     ("target", "target"), ("share", "r_int share"), ("b", "bias b"),
                     ("tau", "tau"), ("btau", "b / tau"), ("fav", "favoured"),
                     ("corner", "corner"), ("reached", "reached"), ("steps", "steps")):  # fmt: skip
        f = 100 if col in _PCT else 1
        out[f"fr_m_first_{key}"] = float(first[col]) * f
        out[f"fr_m_last_{key}"] = float(last[col]) * f
        out[f"fr_c_last_{key}"] = float(ctrl.iloc[-1][col]) * f
    out["fr_c_first_btau"] = float(ctrl.iloc[0]["b / tau"])
    out["fr_c_last_steps"] = float(ctrl.iloc[-1]["steps"])
    dtable, pick = _pick(runs)
    out["fr_pick"] = pick or "none"
    for c in CANDIDATES:
        key = c.replace(" ", "_")
        out[f"fr_d_{key}_all"] = float(dtable.loc["all placements", c])
        out[f"fr_d_{key}_kept"] = 100 * float(dtable.loc["kept gain, default room", c])
        out[f"fr_d_{key}_corner"] = float(dtable.loc["corner (15,1)", c])
    for key, col in (("proposed", "proposed"), ("q", "q_learning")):
        out[f"fr_d_{key}_all"] = float(dtable.loc["all placements", col])
        out[f"fr_d_{key}_corner"] = float(dtable.loc["corner (15,1)", col])
    return out


def figure_mechanism(runs: BookRuns):
    """The mechanism per window of episodes in three panels: (a) the terms of eq. (5)'s
    target, (b) b/τ with r_p = 2 and 0, (c) shares of favoured steps, corner steps and
    episodes reaching the goal."""
    from matplotlib.figure import Figure

    from skillpaper.book.figures import COLUMN_WIDTH, METHOD_COLORS

    mech, ctrl = mechanism_tables(runs)
    x = np.arange(len(mech))
    fig = Figure(figsize=(COLUMN_WIDTH, 7.4), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    ax = axes[0]
    for col, label, color in (("r_int", "$r^{int}$", METHOD_COLORS["proposed"]),
                              ("R_Lambda", "$R_\\Lambda$", METHOD_COLORS["q_learning"]),
                              ("bootstrap", "$\\gamma^k \\max Q$", METHOD_COLORS["options"]),
                              ("target", "target (sum)", "0.15")):  # fmt: skip
        ax.plot(x, mech[col], "o-", ms=4, lw=1.4, color=color, label=label)
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set(title="(a) Terms of the target of eq. (5), per skill update ($r_p = 2$)")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax = axes[1]
    ax.plot(x, mech["b / tau"], "o-", ms=4, lw=1.4, color=METHOD_COLORS["proposed"],
            label="$r_p = 2$ (paper)")  # fmt: skip
    ax.plot(x, ctrl["b / tau"], "s--", ms=4, lw=1.2, color="0.45", label="$r_p = 0$")
    ax.set(title="(b) Weight of the bias in the soft-max, $b/\\tau$ per step")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax = axes[2]
    for col, label, color in (("favoured", "favoured action", "#7b3294"),
                              ("corner", "in the corner", "#d95f02"),
                              ("reached", "goal reached", "#1b9e77")):  # fmt: skip
        ax.plot(x, 100 * mech[col], "o-", ms=4, lw=1.4, color=color, label=label)
        ax.plot(x, 100 * ctrl[col], "s--", ms=4, lw=1.0, color=color)
    ax.set(title="(c) Shares in %: solid $r_p = 2$, dashed $r_p = 0$", ylim=(0, 100))
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax.set_xticks(x, list(mech.index))
    ax.set_xlabel("episodes")
    return fig
