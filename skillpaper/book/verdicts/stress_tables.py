"""The tables of the stress-test chapter, computed from the named runs of
:class:`skillpaper.book.verdicts.runs.BookRuns` (the chapter only draws and glues them).

Every p-value here is a two-sided paired t-test over the trials (:func:`skillpaper.analysis.stats.paired_t`);
a column says whether it is Holm-adjusted and over which family (:data:`P_TEST`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from skillpaper.analysis import stats
from skillpaper.analysis.stress import (
    GOAL_PLACEMENTS,
    LEARNERS4,
    ROOM_SIDES,
    goal_angle,
    size_config,
)
from skillpaper.book.presentation import METHOD_LABELS, format_p
from skillpaper.runs.scale import Scale, current_scale

from .runs import BookRuns, trial_means

__all__ = ["LABELS", "P_TEST", "macro_table", "macro_tests", "macro_tests_shown", "goal_table",
           "goal_trials", "size_table", "size_ratio", "form_table", "RIVALS", "chapter_numbers"]  # fmt: skip

LABELS = {**METHOD_LABELS, "macro_actions": "Macro-actions",
          "options_noint": "Options, no interruption"}  # fmt: skip
#: How every p-value of these tables is computed.
P_TEST = "paired t-test over trials"
#: The learners of the macro-action section, slowest first, each as (run name, method); the
#: macro-actions are the strongest reading of :func:`skillpaper.analysis.rival.strongest_variant`.
RIVALS = {
    "q_learning": ("base", "q_learning"),
    "options_noint": ("noint", "options"),
    "options": ("base", "options"),
    "macro_actions": ("macro:strongest", "macro_actions"),
    "proposed": ("base", "proposed"),
}


def _stat(runs: BookRuns, key: str, which: str = "all") -> np.ndarray:
    name, m = RIVALS[key]
    res = runs.run(name)
    return stats.trial_statistic(res, which)[res.index(m)]


def macro_table(runs: BookRuns) -> pd.DataFrame:
    """Per learner of :data:`RIVALS`: mean steps per episode, IQM with its 95 % percentile
    bootstrap CI over trials, mean of the last 50 episodes, first episode, episodes to
    converge (each a mean over trials of a trial's statistic)."""
    rows = {}
    for key, (name, m) in RIVALS.items():
        res, allv = runs.run(name), _stat(runs, key)
        iqm, lo, hi = stats.iqm_ci(allv)
        rows[LABELS[key]] = {
            "mean steps": allv.mean(),
            "IQM (95 % percentile CI)": f"{iqm:.1f} ({lo:.1f}–{hi:.1f})",
            "last 50 episodes": _stat(runs, key, "last50").mean(),
            "first episode": res.trial_curves("steps")[res.index(m), :, 0].mean(),
            "episodes to converge": _stat(runs, key, "to_converge").mean(),
        }
    return pd.DataFrame.from_dict(rows, orient="index").rename_axis(None)


#: The pairs of the macro-action section (a, b): a's steps minus b's.
MACRO_PAIRS = (("macro_actions", "proposed"), ("macro_actions", "options"),
               ("macro_actions", "q_learning"), ("options_noint", "options"))  # fmt: skip


def macro_tests(runs: BookRuns) -> pd.DataFrame:
    """Per pair of :data:`MACRO_PAIRS`: mean difference a − b over all episodes and over the
    last 50, their paired t-test p, Holm-adjusted over the 8 tests of the table, and the
    share of trials in which b beats a (paired probability of improvement)."""
    rows = []
    for a, b in MACRO_PAIRS:
        va, vb = _stat(runs, a), _stat(runs, b)
        la, lb = _stat(runs, a, "last50"), _stat(runs, b, "last50")
        rows.append({"a": a, "b": b, "diff": float((va - vb).mean()),
                     "p": stats.paired_t(va, vb)[1], "diff_last50": float((la - lb).mean()),
                     "p_last50": stats.paired_t(la, lb)[1],
                     "poi": stats.probability_of_improvement(vb, va, paired=True)})  # fmt: skip
    t = pd.DataFrame(rows)
    holm = stats.holm(np.r_[t.p, t.p_last50])
    t["p_holm"], t["p_last50_holm"] = holm[: len(t)], holm[len(t) :]
    return t


def goal_trials(runs: BookRuns) -> pd.DataFrame:
    """One row per placement and trial: the angle between the skills' direction and the
    goal's (:func:`skillpaper.analysis.stress.goal_angle`), the shortest path, and each learner's mean
    steps."""
    from skillpaper.analysis.exploration import trial_rooms

    rows = []
    for label, changes in GOAL_PLACEMENTS.items():
        cfg = runs.config.replace(**changes)
        res = runs.run(f"goal:{label}")
        get = {m: trial_means(*runs.learner(f"goal:{label}", m)) for m in LEARNERS4}
        rooms = trial_rooms(cfg, res.trials, seed=runs.seed)
        for t, room in enumerate(rooms):
            rows.append({"placement": label, "trial": t,
                         "angle": goal_angle(cfg, room.start, room.goal),
                         "shortest": int(res.shortest_path[t]),
                         **{m: float(get[m][t]) for m in LEARNERS4}})  # fmt: skip
    return pd.DataFrame(rows)


#: The p-value columns of :func:`goal_table`.
GOAL_P = ("p vs options (paired t, Holm over 20)", "p vs Q-learning (paired t, Holm over 20)")


def goal_table(runs: BookRuns) -> pd.DataFrame:
    """Per placement: mean angle, mean shortest path, each learner's mean steps, the
    proposed method's paired t-tests against the options and Q-learning (Holm-adjusted over
    the table's 20 tests), and whether it is the fastest (lower mean than both, both
    adjusted p < 0.001)."""
    per = goal_trials(runs)
    rows = []
    for label, g in per.groupby("placement", sort=False):
        row = {"placement": label, "angle (°)": g["angle"].mean(),
               "shortest path": g["shortest"].mean()}  # fmt: skip
        row.update({LABELS[m]: g[m].mean() for m in LEARNERS4})
        row[GOAL_P[0]] = stats.paired_t(g["proposed"].to_numpy(), g["options"].to_numpy())[1]
        row[GOAL_P[1]] = stats.paired_t(g["proposed"].to_numpy(), g["q_learning"].to_numpy())[1]
        rows.append(row)
    table = pd.DataFrame(rows).set_index("placement").rename_axis(None)
    table[list(GOAL_P)] = stats.holm(table[list(GOAL_P)].to_numpy())
    best = table[[LABELS["q_learning"], LABELS["options"]]].min(axis=1)
    fastest = (table[LABELS["proposed"]] < best) & (table[list(GOAL_P)].max(axis=1) < 1e-3)
    table["proposed fastest"] = fastest.map({True: "yes", False: "no"})
    return table


def size_ratio(runs: BookRuns, side: int, method: str) -> float:
    """A learner's mean steps per episode over the trial's shortest path, mean over trials,
    in the room of ``side`` (the statistic of the room-size study)."""
    res, name = runs.learner(f"size:{side}", method)
    means = res.trial_means("steps")[res.index(name)]
    return float((means / res.shortest_path.astype(float)).mean())


def size_table(runs: BookRuns) -> pd.DataFrame:
    """Per room side and learner: episodes, obstacles, mean shortest path, mean steps over
    the shortest path, and the episodes to come within 50 % and 10 % of it (with the number
    of trials that do)."""
    rows = []
    for side in ROOM_SIDES:
        cfg = size_config(runs.config, side)
        for m in LEARNERS4:
            res, name = runs.learner(f"size:{side}", m)
            curves = res.trial_curves("steps")[res.index(name)]
            sp = res.shortest_path.astype(float)
            c50, ok50 = stats.convergence_episode(curves, sp, tolerance=0.5)
            c10, ok10 = stats.convergence_episode(curves, sp, tolerance=0.1)
            rows.append({"side": side, "method": LABELS[m], "episodes": cfg.episodes,
                         "obstacles": cfg.n_obstacles, "shortest path": sp.mean(),
                         "steps / shortest": size_ratio(runs, side, m),
                         "episodes to 50 %": c50.mean(), "converged (50 %)": int(ok50.sum()),
                         "episodes to 10 %": c10.mean(), "converged (10 %)": int(ok10.sum())})  # fmt: skip
    return pd.DataFrame(rows).set_index(["side", "method"])


def form_table(runs: BookRuns) -> pd.DataFrame:
    """The proposed method with eq. (1) as printed and squared: the skills' M_Λ (median,
    min, max), r_int per execution (mean, first and last sixth of the episodes), mean steps
    over all and over the last 50 episodes."""
    out = {}
    for label, name in (("eq. (1) as printed", "base"), ("squared", "squared")):
        res = runs.run(name)
        from skillpaper.engine.protocol import prepare_trial

        cfg = res.config
        M = np.array([[sk.M for sk in prepare_trial(cfg, res.seed, t).skills]
                      for t in range(res.trials)])  # fmt: skip
        early, late, _ = stats.intrinsic_windows(res)
        i = res.index("proposed")
        out[label] = {"M_Λ median": np.median(M), "M_Λ min": M.min(), "M_Λ max": M.max(),
                      "intrinsic reward, mean": np.nanmean(res.intrinsic[i]),
                      "intrinsic reward, first sixth": np.nanmean(early),
                      "intrinsic reward, last sixth": np.nanmean(late),
                      "mean steps": trial_means(res, "proposed").mean(),
                      "last 50 episodes": stats.trial_statistic(res, "last50")[i].mean()}  # fmt: skip
    return pd.DataFrame(out).T


def macro_tests_shown(runs: BookRuns) -> pd.DataFrame:
    """:func:`macro_tests` with readers' names: one row per pair, the differences in steps per
    episode and their paired t-test p-values, Holm-adjusted over the table's 8 tests."""
    t = macro_tests(runs)
    names = [f"{LABELS[a]} − {LABELS[b]}" for a, b in zip(t.a, t.b, strict=True)]
    return pd.DataFrame({
        "difference, all episodes": t["diff"].to_numpy(),
        "p (paired t, Holm over 8)": t["p_holm"].to_numpy(),
        "difference, last 50": t["diff_last50"].to_numpy(),
        "p, last 50 (paired t, Holm over 8)": t["p_last50_holm"].to_numpy(),
        "share of trials b beats a": t["poi"].to_numpy(),
    }, index=names)  # fmt: skip


def chapter_numbers(runs: BookRuns) -> dict:
    """The numbers of the stress-test chapter's prose that no registry entry holds."""
    macro = runs.run("macro:strongest")
    out = {"mac_inside": float(100 * macro.executions[0].sum() / macro.steps[0].sum()),
           "max_steps": int(runs.config.max_steps), "macro_variant": runs.strongest_variant,
           "macro_variant_all": float(runs.macro_variant_table.loc["all placements",
                                                                   runs.strongest_variant])}  # fmt: skip
    for side in ROOM_SIDES:
        cfg = size_config(runs.config, side)
        out[f"size_{side}_obstacles"] = int(cfg.n_obstacles)
        out[f"size_{side}_areas"] = int((side // cfg.skill_room_size) ** 2)
        out[f"size_{side}_episodes"] = int(cfg.episodes)
    g = goal_table(runs)
    out["goal_c151_macro"] = float(g.loc["corner (15,1)", LABELS["macro_actions"]])
    worst = 0.0
    for side in ROOM_SIDES:
        for m in ("q_learning", "options", "macro_actions"):
            res_p, _ = runs.learner(f"size:{side}", "proposed")
            res_m, name = runs.learner(f"size:{side}", m)
            rp = trial_means(res_p, "proposed") / res_p.shortest_path
            rm = trial_means(res_m, name) / res_m.shortest_path
            worst = max(worst, stats.paired_t(rp, rm)[1])
    n = runs.results.trials
    out["size_worst_p"] = (f"{format_p(worst).replace('p = ', 'p ≤ ')}, paired t-test over "
                           f"{n} trials, unadjusted, the largest of the 9")  # fmt: skip
    return out


def headline(scale: Scale | str | None = None) -> dict:
    """The stress-test numbers of the book's verdict (mean steps per episode, mean over
    trials; ``ratio_*``: steps relative to the shortest path), as the registry's entries
    read them (:mod:`skillpaper.book.verdicts.findings`, ``macro_gap``, ``goal_fit``,
    ``squared_feature`` and :func:`~skillpaper.book.verdicts.stress_tables.size_ratio`): computed once, by those statistics."""
    from .registry import REGISTRY

    scale = scale if isinstance(scale, Scale) else current_scale(scale)
    runs = BookRuns(scale)
    macro = REGISTRY["macro_gap"].statistic(runs)
    goal = REGISTRY["goal_fit"].statistic(runs)
    out = {"q_learning": macro["q"], "options": macro["options"], "proposed": macro["proposed"],
           "macro_actions": macro["macro"], "p_macro_proposed": macro["p"],
           "corner_proposed": goal["c151_proposed"], "corner_q_learning": goal["c151_q"],
           "squared": REGISTRY["squared_feature"].statistic(runs)["value"]}  # fmt: skip
    for m in LEARNERS4:
        out[f"ratio_big_{m}"] = size_ratio(runs, max(ROOM_SIDES), m)
        out[f"ratio_base_{m}"] = size_ratio(runs, runs.config.room_size, m)
    return out
