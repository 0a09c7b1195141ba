"""The numbers, figures and tables of the sensitivity chapter, moved from its page (the page
only glues them). CIs are those of :meth:`skillpaper.runs.sweep.SweepResults.summary`."""

# ruff: noqa: E501
from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from skillpaper.analysis import sweep_stats
from skillpaper.book.figures import (
    COLUMN_WIDTH,
    METHOD_COLORS,
    action_string,
    plot_visit_maps,
    variant_name,
)
from skillpaper.book.presentation import METHOD_NAMES, count_noun, format_p
from skillpaper.book.presentation import shown as shown_table
from skillpaper.book.verdicts.registry import prose
from skillpaper.engine.protocol import prepare_trial, run_experiment

__all__ = ["sensitivity_page"]

DEVIATION = {"skill_execution": "until_deviation"}
ZERO = {"cut_short_intrinsic": "zero"}
SECTION_3_6 = {
    "split": {"feature_split": "ceil"},
    "zero": ZERO,
    "dev": DEVIATION,
    "devzero": {**DEVIATION, **ZERO},
}


def sensitivity_page(book_runs):
    """``(numbers, figures, tables)`` of the chapter from the sensitivity sweep of
    ``book_runs`` (:class:`skillpaper.book.verdicts.runs.BookRuns`); the stuck episodes' visits are
    rerun (and checked against the sweep's experiments)."""
    runs, scale = book_runs.sweep("sensitivity"), book_runs.scale
    out: dict = {"sens_n_variants": len(runs)}
    tables: dict = {}
    summ = sweep_stats.summary(runs, "mean_steps")
    _obstacle_part(runs, summ, out, tables)
    base_res = runs.results[runs.index()]
    identical = {
        i: [
            m
            for m in res.methods
            if np.array_equal(res.steps[res.index(m)], base_res.steps[base_res.index(m)])
        ]
        for i, res in enumerate(runs.results)
    }
    others = [i for i, v in enumerate(runs.variants) if v and "n_obstacles" not in v]
    out["fig_choices"] = _choices_figure(runs, summ, others, identical)
    no_effect = [variant_name(runs.variants[i]) for i in others if len(identical[i]) == 3]
    out["no_effect"] = ", ".join(no_effect) or "none"
    wide_all = summ.pivot(index="label", columns="method", values="mean")
    wide_all = wide_all.loc[[runs.labels[i] for i in [runs.index()] + others]]
    deviation = [runs.labels[i] for i in others if runs.variants[i].get("skill_execution")]
    prop = wide_all["proposed"].drop(deviation)  # every choice but a skill ending at a deviation
    out["prop_min"] = float(prop.min())
    out["prop_max"] = float(prop.max())
    out["opt_termination"] = float(wide_all.loc["option_termination=area_exit", "options"])
    out["opt_base"] = float(wide_all.loc["base", "options"])
    _section_3_6_numbers(runs, out)
    out["base_prop"] = float(wide_all.loc["base", "proposed"])
    _acceptance_numbers(runs, wide_all, identical, out)
    READER = dict(zip(runs.labels, map(variant_name, runs.variants), strict=True)) | {
        "base": "our defaults"
    }
    shown = wide_all.rename(index=READER, columns=METHOD_NAMES).rename_axis(
        index="choice", columns=None
    )
    tables["choices"] = shown_table(shown.rename_axis(index=None), digits=2)
    _cycle_part(runs, scale, out, tables)
    _ordering_part(runs, READER, out, tables)
    figures = {k: out.pop(k) for k in [k for k in out if k.startswith("fig_")]}
    return out, figures, tables


def _obstacle_part(runs, summ, out, tables):
    """The obstacle-count figure, its numbers and table (into ``out`` and ``tables``)."""
    obst = summ[
        summ["variant"].isin([runs.index()] + [runs.index(n_obstacles=n) for n in (0, 15, 45, 60)])
    ]
    fig = Figure(figsize=(COLUMN_WIDTH, 4.2), layout="constrained")
    ax = fig.subplots()
    for method in ("q_learning", "options", "proposed"):
        s = obst[obst["method"] == method].sort_values("n_obstacles")
        ax.errorbar(
            s["n_obstacles"],
            s["mean"],
            yerr=[s["mean"] - s.ci_low, s.ci_high - s["mean"]],
            fmt="o-",
            capsize=3,
            color=METHOD_COLORS[method],
            label=METHOD_NAMES[method],
        )
    ax.axvline(30, color="grey", ls=":", lw=1, label="default (30)")
    ax.set(
        xlabel="obstacles in the test room",
        ylabel="mean steps per episode",
        title="Mean steps against obstacle count",
        xticks=[0, 15, 30, 45, 60],
        ylim=(0, None),
    )
    ax.legend()
    out["fig_obstacles"] = fig

    wide = obst.pivot(index="n_obstacles", columns="method", values="mean")
    for n in (0, 30, 45, 60):
        for m in ("proposed", "options", "q_learning"):
            out[f"obst_{m}_{n}"] = float(wide.loc[n, m])
    sp = {int(r.config.n_obstacles): float(r.shortest_path.mean()) for r in runs.results}
    out["sp_0"] = sp[0]
    out["sp_60"] = sp[60]
    tables["obstacles"] = shown_table(
        wide.rename(columns=METHOD_NAMES)
        .rename(index=lambda n: f"{n} obstacles")
        .rename_axis(index=None, columns=None)
    )


def _choices_figure(runs, summ, others, identical):
    """Mean steps with their CIs under each alternative choice ``others`` (sweep indices)."""
    fig = Figure(figsize=(COLUMN_WIDTH, 9.0), layout="constrained")
    ax = fig.subplots()
    ypos = np.arange(len(others) + 1)
    labels = ["our defaults"] + [variant_name(runs.variants[i]) for i in others]
    labels = [lab if len(lab) < 32 else lab.replace(", ", ",\n") for lab in labels]
    for k, method in enumerate(("q_learning", "options", "proposed")):
        s = summ[summ["method"] == method].set_index("variant")
        rows = s.loc[[runs.index()] + others]
        ax.errorbar(
            rows["mean"],
            ypos + (k - 1) * 0.22,
            xerr=[rows["mean"] - rows.ci_low, rows.ci_high - rows["mean"]],
            fmt="o",
            ms=4,
            capsize=2,
            color=METHOD_COLORS[method],
            label=METHOD_NAMES[method],
        )
    marks = [
        " (= defaults)" if i in others and len(identical[i]) == 3 else ""
        for i in [runs.index()] + others
    ]
    ax.set_yticks(ypos, [lab + mk for lab, mk in zip(labels, marks, strict=True)])
    ax.invert_yaxis()
    ax.set(
        xlabel="mean steps per episode (95% bootstrap CI)",
        xlim=(0, None),
        title="Mean steps under each alternative choice",
    )
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=3)
    return fig


def _section_3_6_numbers(runs, out):
    """The stuck experiments of the choices of SPEC §3.6 and, for a skill ending at a deviation,
    what its episodes at the step limit do (into ``out``)."""
    for name, changes in SECTION_3_6.items():
        res = runs.results[runs.index(**changes)]
        steps = res.steps[res.index("proposed")]  # [trial, experiment, episode]
        stuck = steps[:, :, -1] == res.config.max_steps  # the last episode ran into the step limit
        out[f"{name}_prop"] = float(steps.mean())
        out[f"{name}_stuck"] = int(stuck.sum())
        out[f"{name}_stuck_trials"] = int(stuck.any(axis=1).sum())
    # the episodes of a skill ending at a deviation that end at the step limit: skill executions
    # per episode, steps per execution and r_int per execution
    res = runs.results[runs.index(**DEVIATION)]
    at_limit = res.steps[res.index("proposed")][:, :, -1] == res.config.max_steps  # last episodes
    execs = res.executions[res.index("proposed")][:, :, -1][at_limit]
    rint = res.intrinsic[res.index("proposed")][:, :, -1][at_limit]
    out["dev_stuck_exec"] = float(execs.mean()) if at_limit.any() else np.nan
    out["dev_stuck_length"] = (
        res.config.max_steps / float(execs.mean()) if at_limit.any() else np.nan
    )
    out["dev_stuck_rint"] = float(rint.mean()) if at_limit.any() else np.nan
    out["sens_n_experiment_runs"] = int(steps[:, :, -1].size)


def _acceptance_numbers(runs, wide_all, identical, out):
    """When acquisition stops (SPEC §4): the options use the acquired policies in every cell."""
    for name in ("no_revisit", "shortest"):
        i = runs.index(skill_acceptance=name)
        for m in ("options", "proposed"):
            out[f"acc_{name}_{m}"] = float(wide_all.loc[runs.labels[i], m])
        out[f"acc_{name}_p_options"] = float(sweep_stats.versus(runs, method="options").loc[i, "p"])
    budget = [runs.index(skill_episodes=n) for n in (100, 1000)]
    if all(len(identical[i]) == 3 for i in budget):
        note = "every acquisition here finishes within 100 episodes, so the budget never binds"
    else:
        note = (
            "the budget decides when a room whose greedy policy never becomes optimal is given "
            "up for a fresh one, so it changes which rooms the skills come from, not how good "
            "they are"
        )
    out["budget_note"] = note


def _cycle_row(res, mi, t, x, trial, v, full):
    """One row of the cycle table: the last episode's visits ``v`` of experiment ``(t, x)``."""
    n, cell = v.sum(), v.sum(axis=1)
    top = np.sort(cell)[::-1]
    back = 0  # actions matched by the opposite move out of the cell they lead to
    for s, a in np.argwhere(v > 0):
        s2, _ = trial.room.step(int(s), int(a))
        back += min(v[s, a], v[s2, (a + 2) % 4]) if s2 != s else 0
    hub, cyc = int(np.argmax(cell)), cell >= 0.05 * n  # the cycle: cells with >= 5% of actions
    return {
        "trial": t,
        "experiment": x,
        "steps": int(n),
        "skill executions": int(res.executions[mi, t, x, -1]),
        "cells": int((cell > 0).sum()),
        "state-action pairs": int((v > 0).sum()),
        "top 2 cells %": 100 * top[:2].sum() / n,
        "top 3 cells %": 100 * top[:3].sum() / n,
        "out-and-back %": 100 * back / n,
        "neighbours in the cycle": int(cyc.sum()) - 1,
        "top cell": "({},{})".format(*trial.room.cell(hub)),  # the book's (x,y)
        "its actions": " ".join(
            f"{action_string([a])}{v[hub, a]}" for a in np.argsort(-v[hub]) if v[hub, a]
        ),
        "top cell to goal (moves)": int(trial.room.distances_to_goal()[hub]),
        "collisions": int(res.collisions[mi, t, x, -1]),
        "max Q_Λ in the >= 5% cells": float(full["Q_skill"][cyc].max()),  # after the episode
    }


def _stuck_cycles(runs):
    """``(cycle, stuck_at, last_visits, last_steps, cfg)``: the last episode of each stuck
    experiment of DEVIATION (same scale, seed and config as the sweep), rerun: the visits of the
    full run minus those of its first episodes - 1, a prefix of it."""
    res = runs.results[runs.index(**DEVIATION)]
    mi, cfg = res.index("proposed"), res.config
    last_steps = res.steps[mi][:, :, -1]
    stuck_at = [tuple(int(i) for i in tx) for tx in np.argwhere(last_steps == cfg.max_steps)]
    longest = np.unravel_index(np.argmax(last_steps), last_steps.shape)  # shown if none is stuck
    rows, last_visits = [], {}
    for t, x in stuck_at or [tuple(int(i) for i in longest)]:
        trial = prepare_trial(cfg, res.seed, t)
        full = run_experiment("proposed", cfg, trial, res.seed, x)
        first = run_experiment(
            "proposed", cfg.replace(episodes=cfg.episodes - 1), trial, res.seed, x
        )
        if not (
            np.array_equal(full["steps"], res.steps[mi, t, x])
            and np.array_equal(full["steps"][:-1], first["steps"])
        ):
            raise RuntimeError("the rerun is not the sweep's experiment or not its prefix")
        v = full["visits"] - first["visits"]  # [state, action], the last episode
        last_visits[t, x] = (trial.room, v)
        rows.append(_cycle_row(res, mi, t, x, trial, v, full))
    return pd.DataFrame(rows), stuck_at, last_visits, last_steps, cfg


def _cycle_part(runs, scale, out, tables):
    """The stuck episodes' cycle: its figure, its sentence and its two tables."""
    cycle, stuck_at, last_visits, last_steps, cfg = _stuck_cycles(runs)
    (t0, x0), (room0, v0) = next(iter(last_visits.items()))
    what = "Last episode of a stuck experiment" if stuck_at else "Longest last episode (none stuck)"
    fig = plot_visit_maps(
        room0,
        v0[None],
        [f"skill ends at a deviation: trial {t0}, experiment {x0}"],
        title=what,
        colorbar_label="actions taken in the cell in the episode",
    )
    fig.axes[0].plot(*room0.start, "o", ms=7, mfc="none", mec="w", mew=1.5)  # start, on a dark cell
    out["fig_stuck_cycle"] = fig

    def span(col, fmt="{:.0f}"):
        lo, hi = fmt.format(cycle[col].min()), fmt.format(cycle[col].max())
        return lo if lo == hi else f"{lo}–{hi}"

    lo, hi = cycle["neighbours in the cycle"].min(), cycle["neighbours in the cycle"].max()
    numbers = {
        "n_stuck": len(stuck_at), "cells": span("cells"), "pairs": span("state-action pairs"),
        "top2": span("top 2 cells %"), "top3": span("top 3 cells %"),
        "back": span("out-and-back %"), "max_steps": cfg.max_steps,
        "neighbours": count_noun(int(lo), "neighbour", int(hi)),
        "to_goal": span("top cell to goal (moves)"), "collisions": span("collisions"),
        "max_q": span("max Q_Λ in the >= 5% cells", "{:.2f}"),
        "q_init": f"{cfg.skill_value_init:g}", "scale": scale.name,
        "longest": int(last_steps.max()),
    }  # fmt: skip
    out["dev_cycle"] = prose("page:dev_cycle", "text", numbers, "stuck" if stuck_at else "none")
    # in two tables, each narrower than the page: the episode's spread, then its busiest cell
    by_run = cycle.set_index(["trial", "experiment"])
    spread = ["steps", "skill executions", "cells", "state-action pairs", "top 2 cells %",
              "top 3 cells %", "out-and-back %"]  # fmt: skip
    tables["cycle"] = shown_table(by_run[spread], digits=2)
    tables["cycle_hub"] = shown_table(by_run.drop(columns=spread), digits=2)


def _ordering_part(runs, READER, out, tables):
    """Whether the paper's ordering holds under each choice: its numbers and table."""
    order = sweep_stats.ordering(runs, "mean_steps")
    order50 = sweep_stats.ordering(runs, "last50_steps")
    pcols = [c for c in order.columns if c.startswith("p_")]
    table = order.assign(
        max_p=order[pcols].max(axis=1),
        holds_last50=order50["holds"],
    )[["label", "proposed", "options", "q_learning", "max_p", "holds", "holds_last50"]]
    table = table.assign(label=table["label"].map(READER)).rename(
        columns={
            "label": "choice",
            "q_learning": "Q-learning",
            "max_p": "largest p (paired t over trials, unadjusted)",
            "holds": "ordering holds (p < 0.001)",
            "holds_last50": "holds, last 50",
        }
    )
    out["n_holds"] = int(order["holds"].sum())
    out["n_total"] = len(order)
    fails = order.loc[~order["holds"], "label"].map(READER).tolist()
    out["fails"] = ", ".join(fails) or "none"
    out["n_holds50"] = int(order50["holds"].sum())
    fails50 = order50.loc[~order50["holds"], "label"].map(READER).tolist()
    out["fails50"] = ", ".join(fails50) or "none"
    # Holm over the whole grid: every pair of every variant is one family of tests
    out["n_holds_holm"] = int(order["holds_holm"].sum())
    out["n_holds50_holm"] = int(order50["holds_holm"].sum())
    out["n_tests"] = int(len(order) * len(pcols))
    holm_fails = order.loc[order["holds"] & ~order["holds_holm"], "label"].tolist()
    out["holm_fails"] = ", ".join(holm_fails) or "none"
    yes_no = {True: "✓ holds", False: "✗ fails"}
    table["ordering holds (p < 0.001)"] = table["ordering holds (p < 0.001)"].map(yes_no)
    table["holds, last 50"] = table["holds, last 50"].map(yes_no)
    p_col = "largest p (paired t over trials, unadjusted)"
    table[p_col] = [format_p(p, "—") for p in table[p_col]]
    tables["ordering"] = shown_table(table.set_index("choice").rename_axis(None))
