"""The numbers, figures and tables of the intrinsic-reward ablation chapter, moved from its page
(the page only glues them). CIs are those of :meth:`skillpaper.runs.sweep.SweepResults.summary`."""

# ruff: noqa: E501
from __future__ import annotations

import warnings

import numpy as np
from matplotlib.figure import Figure

from skillpaper.analysis import sweep_stats
from skillpaper.book.figures import COLUMN_WIDTH, METHOD_COLORS, VARIANT_COLORS, variant_name
from skillpaper.book.presentation import format_p
from skillpaper.book.presentation import shown as shown_table

__all__ = ["intrinsic_page"]

ABLATION_GROUPS = [
    ("intrinsic reward r_p", [{}] + [{"r_p": v} for v in (0.0, 0.5, 1.0, 4.0)]),
    ("scale ρ", [{"rho": v} for v in (1.0, 3.0, 30.0, 100.0)]),
    (
        "terms of eq. (5)",
        [
            {"skill_value_extrinsic": False},
            {"skill_value_bootstrap": False},
            {"skill_value_extrinsic": False, "skill_value_bootstrap": False},
        ],
    ),
    ("ill-fitting skills", [{"skill_source": "random"}, {"skill_source": "other_goal"}]),
]


def _shown_ablations(shown):
    out = shown_table(shown.drop(columns=["paired t-test", "Holm-adjusted"]))
    out["intrinsic reward per execution"] = [
        f"{x:.3f}" for x in shown["intrinsic reward per execution"]
    ]
    out["p (paired t, unadjusted)"] = [format_p(p, "—") for p in shown["paired t-test"]]
    out["p (paired t, Holm over the ablations)"] = [
        format_p(p, "—") for p in shown["Holm-adjusted"]
    ]
    return out.rename_axis(None)


def intrinsic_page(book_runs):
    """``(numbers, figures, tables)`` of the chapter from the intrinsic and skills sweeps and
    the shared run of ``book_runs`` (:class:`skillpaper.book.verdicts.runs.BookRuns`)."""
    base, runs, skills = book_runs.results, book_runs.sweep("intrinsic"), book_runs.sweep("skills")
    out: dict = {"intrinsic_n_variants": len(runs) + len(skills)}
    tables: dict = {}
    table = _ablation_table(runs, out, tables)
    q_mean = float(base.steps[base.index("q_learning")].mean())
    o_mean = float(base.steps[base.index("options")].mean())
    out["fig_intrinsic_ablation"] = _ablation_figure(runs, base)
    out["q_mean"] = q_mean
    out["o_mean"] = o_mean
    _ablation_numbers(runs, base, table, out)
    _skills_part(skills, q_mean, out, tables)
    out["fig_fig11_variants"] = _fig11_figure(runs, base)
    curve = _rint_curve(base)
    n = max(1, len(curve) // 6)
    rho1 = _rint_curve(runs.results[runs.index(rho=1.0)])
    out["rho1_first"] = float(np.nanmean(rho1[:n]))
    out["rho1_last"] = float(np.nanmean(rho1[-n:]))
    figures = {k: out.pop(k) for k in [k for k in out if k.startswith("fig_")]}
    return out, figures, tables


def _ablation_table(runs, out, tables):
    """The ablations against the paper's setting: the table by label (returned), its counts of
    significant differences (into ``out``) and its shown form (into ``tables``)."""
    summ = sweep_stats.summary(runs, "mean_steps")
    last = sweep_stats.summary(runs, "last50_steps")
    vs = sweep_stats.versus(runs, reference=runs.index())
    table = (
        summ[["label", "mean", "ci_low", "ci_high"]]
        .assign(
            last50=last["mean"],
            r_int=runs.frame.groupby("variant")["mean_intrinsic"].mean().to_numpy(),
            diff_vs_base=vs["diff"],
            p_vs_base=vs["p"],
            p_holm=vs["p_holm"],  # Holm-adjusted over the ablations of this table
        )
        .set_index("label")
    )
    others = vs["variant"] != runs.index()
    out["n_ablations"] = int(others.sum())
    out["n_sig_raw"] = int((vs.loc[others, "p"] < 0.05).sum())
    out["n_sig_holm"] = int((vs.loc[others, "p_holm"] < 0.05).sum())
    shown = table.rename(
        index=dict(zip(runs.labels, map(variant_name, runs.variants), strict=True))
    )
    shown = shown.rename_axis("variant").rename(
        columns={
            "mean": "mean steps",
            "ci_low": "95% CI from",
            "ci_high": "to",
            "last50": "last 50 episodes",
            "r_int": "intrinsic reward per execution",
            "diff_vs_base": "minus paper's setting",
            "p_vs_base": "paired t-test",
            "p_holm": "Holm-adjusted",
        }
    )
    tables["ablations"] = _shown_ablations(shown)
    return table


def _ablation_figure(runs, base):
    """The proposed method's mean steps under each ablation, all and last 50 episodes."""
    fig = Figure(figsize=(COLUMN_WIDTH, 10.5), layout="constrained")
    axes = fig.subplots(2, 1)
    for ax, col in zip(axes, ["mean_steps", "last50_steps"], strict=True):
        s = sweep_stats.summary(runs, col)
        ypos, ylabels, y = [], [], 0
        for g, (gname, variants) in enumerate(ABLATION_GROUPS):
            for v in variants:
                row = s.iloc[runs.index(**v)]
                ax.errorbar(
                    row["mean"],
                    y,
                    xerr=[[row["mean"] - row.ci_low], [row.ci_high - row["mean"]]],
                    fmt="o",
                    color=VARIANT_COLORS[g],
                    capsize=3,
                    label=gname if v == variants[0] else None,
                )
                ypos.append(y)
                ylabels.append(variant_name(v))
                y += 1
            y += 0.6
        ref = base.trial_curves("steps")
        n_last = min(50, base.episodes)
        q_ref = (
            ref[base.index("q_learning")].mean()
            if col == "mean_steps"
            else ref[base.index("q_learning"), :, -n_last:].mean()
        )
        o_ref = (
            ref[base.index("options")].mean()
            if col == "mean_steps"
            else ref[base.index("options"), :, -n_last:].mean()
        )
        ax.axvline(q_ref, color=METHOD_COLORS["q_learning"], ls="--", lw=1, label="Q-learning")
        ax.axvline(o_ref, color=METHOD_COLORS["options"], ls=":", lw=1.5, label="options")
        ax.set(
            xlabel=f"mean steps per episode ({'all episodes' if col == 'mean_steps' else 'last 50 episodes'})",
            title=f"Proposed method, {'all episodes' if col == 'mean_steps' else 'last 50 episodes'}",
        )
        ax.set_yticks(ypos, ylabels)
        ax.invert_yaxis()
    axes[0].legend(loc="upper right")
    fig.suptitle("Ablations of the skill value and its intrinsic reward")
    return fig


def _ablation_numbers(runs, base, table, out):
    """The ablations' mean steps (all, last 50) and p against the paper's setting."""

    def steps(**v):
        return float(table.loc[runs.labels[runs.index(**v)], "mean"])

    def last50(**v):
        return float(table.loc[runs.labels[runs.index(**v)], "last50"])

    def p_base(**v):
        return float(table.loc[runs.labels[runs.index(**v)], "p_vs_base"])

    neither = {"skill_value_extrinsic": False, "skill_value_bootstrap": False}
    out["s_base"] = steps()
    out["s_rp0"] = steps(r_p=0.0)
    out["p_rp0"] = p_base(r_p=0.0)
    out["s_rp1"] = steps(r_p=1.0)
    out["s_rp4"] = steps(r_p=4.0)
    out["l_rp4"] = last50(r_p=4.0)
    out["l_base"] = last50()
    out["q_last50"] = float(base.trial_curves("steps")[base.index("q_learning"), :, -50:].mean())
    out["intrinsic_skill_M"] = float(base.skill_M.mean())
    out["s_rho1"] = steps(rho=1.0)
    out["p_rho1"] = p_base(rho=1.0)
    out["s_rho100"] = steps(rho=100.0)
    out["p_rho100"] = p_base(rho=100.0)
    out["s_noext"] = steps(skill_value_extrinsic=False)
    out["l_noext"] = last50(skill_value_extrinsic=False)
    out["s_noboot"] = steps(skill_value_bootstrap=False)
    out["p_noboot"] = p_base(skill_value_bootstrap=False)
    out["s_neither"] = steps(**neither)
    out["l_neither"] = last50(**neither)
    out["s_random"] = steps(skill_source="random")
    out["l_random"] = last50(skill_source="random")
    out["s_other"] = steps(skill_source="other_goal")
    out["l_other"] = last50(skill_source="other_goal")


def _skills_part(skills, q_mean, out, tables):
    """Mean steps against the number of skills: its figure, numbers and table."""
    ns = sweep_stats.summary(skills, "mean_steps")
    ns = ns.assign(last50=sweep_stats.summary(skills, "last50_steps")["mean"])
    wide = ns.pivot(index="n_skills", columns="method", values="mean")
    fig = Figure(figsize=(COLUMN_WIDTH, 4.2), layout="constrained")
    ax = fig.subplots()
    for method, name in [("options", "options"), ("proposed", "proposed")]:
        color = METHOD_COLORS[method]
        s = ns[ns["method"] == method]
        ax.errorbar(
            s["n_skills"],
            s["mean"],
            yerr=[s["mean"] - s.ci_low, s.ci_high - s["mean"]],
            fmt="o-",
            color=color,
            capsize=3,
            label=name,
        )
    ax.axhline(q_mean, color=METHOD_COLORS["q_learning"], ls="--", lw=1, label="Q-learning")
    ax.set(
        xlabel="number of skills (option policies)",
        ylabel="mean steps per episode",
        title="Mean steps against the number of skills",
        xticks=[1, 3, 5, 10],
        ylim=(0, None),
    )
    ax.legend()
    out["fig_n_skills"] = fig
    out["ns_p1"] = float(wide.loc[1, "proposed"])
    out["ns_p10"] = float(wide.loc[10, "proposed"])
    out["ns_o1"] = float(wide.loc[1, "options"])
    out["ns_o10"] = float(wide.loc[10, "options"])
    shown = ns[["n_skills", "method", "mean", "ci_low", "ci_high", "last50"]].rename(
        columns={
            "n_skills": "skills",
            "mean": "mean steps",
            "ci_low": "95% CI from",
            "ci_high": "to",
            "last50": "last 50 episodes",
        }
    )
    tables["skills"] = shown_table(shown.set_index(["skills", "method"]))


def _rint_curve(result):
    """The proposed method's intrinsic reward per execution by episode, mean over trials."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(result.trial_curves("intrinsic")[result.index("proposed")], axis=0)


def _fig11_figure(runs, base):
    """The paper's Fig. 11 under the main ablations, and normalised by r_p."""
    episodes = np.arange(base.episodes)  # numbered from 0, as everywhere in the book
    main = [
        {},
        {"skill_value_extrinsic": False},
        {"skill_value_bootstrap": False},
        {"skill_source": "random"},
        {"skill_source": "other_goal"},
        {"rho": 1.0},
    ]
    fig = Figure(figsize=(COLUMN_WIDTH, 8.4), layout="constrained")
    axes = fig.subplots(2, 1)
    for k, v in enumerate(main):  # the paper's setting in the proposed method's colour
        color = METHOD_COLORS["proposed"] if not v else VARIANT_COLORS[k - 1]
        axes[0].plot(
            episodes,
            _rint_curve(runs.results[runs.index(**v)]),
            lw=1.8 if not v else 1.3,
            color=color,
            label=variant_name(v),
        )
    for k, v in enumerate((0.5, 1.0, 2.0, 4.0)):
        res = runs.results[runs.index() if v == 2.0 else runs.index(r_p=v)]
        color = METHOD_COLORS["proposed"] if v == 2.0 else VARIANT_COLORS[k]
        label = "r_p = 2 (paper)" if v == 2.0 else f"r_p = {v:g}"
        axes[1].plot(
            episodes, _rint_curve(res) / v, lw=1.8 if v == 2.0 else 1.3, color=color, label=label
        )
    axes[0].set(
        xlabel="episode",
        ylabel="r_int per skill execution",
        ylim=(0, None),
        title="Intrinsic reward per skill execution (as the paper's Fig. 11)",
    )
    axes[1].set(
        xlabel="episode",
        ylabel="r_int / r_p = exp(−|M − M_Λ| / ρ)",
        ylim=(0, 1.02),
        title="Reproducibility, normalised by r_p (ρ = 10)",
    )
    axes[0].legend(loc="lower right", ncols=2)
    axes[1].legend(loc="lower right", ncols=2)
    return fig
