"""Numbers of the Discussion that no verdict decides: the p-value of every pair under other
readings of "paired t-test", and the skills whose eq. (1) covariance is singular."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skillpaper.analysis import sweep_stats
from skillpaper.analysis.stats import paired_tests, trial_statistic
from skillpaper.config import corner_path_length

from .rows import _paired_p

__all__ = ["p_value_variants", "singular_skills"]


def p_value_variants(results) -> pd.DataFrame:
    """The p-value of every pair of methods under other readings of Sec. IV-B's "paired
    t-test" (SPEC §8 [choice]), for the Discussion.

    One row per pair (a, b); columns, each a two-sided p:
        ``trial, all`` the SPEC default (paired over trials, mean steps over all episodes);
        ``trial, last50`` and ``trial, to_converge`` the other statistics of
        :func:`skillpaper.analysis.stats.trial_statistic`; ``Wilcoxon`` the signed-rank test on the
        default statistic; ``Welch, unpaired`` ignores the pairing; ``experiment, all`` pairs
        the experiments (``trials * experiments`` pairs, each experiment's mean steps; the
        methods share every experiment's seeds, SPEC §8).
    """
    from scipy import stats as sps

    base = paired_tests(results, "all")
    per_experiment = results.steps.astype(np.float64).mean(axis=-1)  # [method, trial, exp]
    default = trial_statistic(results, "all")
    rows = []
    for r in base.itertuples():
        ia, ib = results.index(r.a), results.index(r.b)
        row = {"a": r.a, "b": r.b, "trial, all": r.p}
        for which in ("last50", "to_converge"):
            t = paired_tests(results, which)
            row[f"trial, {which}"] = float(t[(t["a"] == r.a) & (t["b"] == r.b)]["p"].iloc[0])
        row["Wilcoxon"] = r.wilcoxon_p
        welch = sps.ttest_ind(default[ia], default[ib], equal_var=False)
        row["Welch, unpaired"] = float(welch.pvalue)
        row["experiment, all"] = _paired_p(
            per_experiment[ia].reshape(-1), per_experiment[ib].reshape(-1)
        )
        rows.append(row)
    return pd.DataFrame(rows)


def singular_skills(config, trials: int, seed: int = 0) -> tuple[int, int]:
    """How many of the skills of ``trials`` trials have a singular Sigma_a + Sigma_b (eq. (1))
    along their acquisition walk: ``(singular, total)``. Singular means the smallest
    eigenvalue is at most ``config.pinv_rcond`` times the largest, the pseudo-inverse's cut-off
    (SPEC §3 [choice]); the skills are those of :func:`skillpaper.engine.protocol.prepare_trial`."""
    from skillpaper.engine.invariant_feature import half_split
    from skillpaper.engine.protocol import prepare_trial

    singular = total = 0
    for t in range(trials):
        for sk in prepare_trial(config, seed, t).skills:
            _, xi = sk.room.walk(sk.actions, metric=config.odometer_metric)
            k = half_split(len(xi), config.feature_split)  # as the skill's M (SPEC §3)
            if k < 1:
                continue
            a, b = xi[:k], xi[k:]
            S = np.cov(a.T, bias=True).reshape(2, 2) + np.cov(b.T, bias=True).reshape(2, 2)
            w = np.linalg.eigvalsh(S)
            singular += bool(w[0] <= config.pinv_rcond * w[-1])
            total += 1
    return singular, total


def _p(p: float, n: int, adjusted: str = "unadjusted") -> str:
    from skillpaper.book.presentation import format_p

    return f"{format_p(p)}, paired t-test over {n} trials, {adjusted}"


#: The alternatives of SPEC §3 and §6 the Discussion discusses, as the sensitivity chapter
#: runs them (same scale, seed and cache).
DEVIATION = {"skill_execution": "until_deviation"}
ZERO = {"cut_short_intrinsic": "zero"}
VARIANTS = {"split": {"feature_split": "ceil"}, "dev": DEVIATION, "zero": ZERO,
            "devzero": {**DEVIATION, **ZERO}}  # fmt: skip


def discussion_numbers(runs) -> dict:
    """Every number the Discussion quotes that is not a shared fact, keyed ``d_<name>``
    (p-values as text with their test, runs and adjustment)."""
    from skillpaper.analysis import paths
    from skillpaper.runs.sweep import sweep

    results, cfg = runs.results, runs.config
    n = results.trials
    eligible = (cfg.room_size - 2) ** 2
    manhattan = corner_path_length(cfg.room_size)
    sp_min, sp_max = int(results.shortest_path.min()), int(results.shortest_path.max())
    lengths = results.skill_lengths
    skill_t = cfg.skill_length
    singular, walks = singular_skills(cfg, results.trials, results.seed)
    out = {
        "d_scale": runs.scale.name, "d_seed": results.seed, "d_obstacles": cfg.n_obstacles,
        "d_eligible": eligible, "d_obstacle_share": 100 * cfg.n_obstacles / eligible,
        "d_manhattan": manhattan,
        "d_sp_text": str(sp_min) if sp_min == sp_max else f"between {sp_min} and {sp_max}",
        "d_conv_threshold": 1.1 * manhattan, "d_skill_total": int(lengths.size),
        "d_skill_shortest": 100 * float(np.mean(lengths == skill_t)), "d_skill_T": skill_t,
        "d_skill_longest": int(lengths.max()), "d_singular": singular,
        "d_singular_total": walks,
    }  # fmt: skip
    _, red, _ = paths.figure_3_paths()
    _, shorter, longer = paths.figure_4_paths()
    ps = paths.figure_4_sweep()
    ps = ps[ps["inverse"] == "pinv"]
    out.update(d_M1=red.M(), d_M3=longer.M(), d_M4=shorter.M(), d_sweep_n=len(ps),
               d_sweep_first=100 * float(ps["first"].mean()),
               d_sweep_second=100 * float(ps["second_numbers"].mean()))  # fmt: skip
    sw = sweep(grid=[{}, *VARIANTS.values()], scale=runs.scale, seed=runs.seed, progress=False)
    order, order50, versus = (
        sweep_stats.ordering(sw, "mean_steps"),
        sweep_stats.ordering(sw, "last50_steps"),
        sweep_stats.versus(sw),
    )
    out["d_base_prop"] = float(versus.loc[0, "mean"])
    for name, changes in VARIANTS.items():
        i = sw.index(**changes)
        steps = sw.results[i].steps[sw.results[i].index("proposed")]
        out[f"d_{name}_prop"] = float(versus.loc[i, "mean"])
        out[f"d_{name}_p"] = _p(float(versus.loc[i, "p"]), n)
        out[f"d_{name}_stuck"] = int((steps[:, :, -1] == cfg.max_steps).sum())
        for suffix, table in {"": order, "50": order50}.items():
            out[f"d_{name}_holds{suffix}"] = "holds" if table.loc[i, "holds"] else "does not hold"
    i = sw.index(**DEVIATION)
    out["d_dev_p50"] = _p(float(order50.loc[i, "p_proposed_options"]), n)
    out["d_dev_prop50"] = float(order50.loc[i, "proposed"])
    out["d_dev_opt50"] = float(order50.loc[i, "options"])
    table = p_value_table(results)
    where = table.apply(lambda c: c.map(_p_number)).stack().idxmax()
    out["d_p_cells"] = int(table.size)
    out["d_p_below"] = int(table.apply(lambda c: c.map(_p_number)).lt(1e-3).to_numpy().sum())
    top = table.loc[where]
    out["d_p_max"] = f"p {top}" if top.startswith("<") else f"p = {top}"
    out["d_p_max_where"] = f"{where[0]} ({where[1]})"
    return out


def _p_number(text: str) -> float:
    return 0.0 if text.startswith("<") else float(text)


def p_value_table(results) -> pd.DataFrame:
    """:func:`p_value_variants` as the Discussion shows it: one row per pair (named), one
    column per reading (two-sided, unadjusted), p-values as text."""
    from skillpaper.book.presentation import METHOD_LABELS, format_p_value

    v = p_value_variants(results)
    cols = [c for c in v.columns if c not in ("a", "b")]
    names = [f"{METHOD_LABELS[a]} vs {METHOD_LABELS[b]}" for a, b in zip(v.a, v.b, strict=True)]
    table = v.set_axis(names)[cols].map(format_p_value)
    reader = {"trial, all": "trials paired, mean steps", "trial, last50": "trials paired, last 50 "
              "episodes", "trial, to_converge": "trials paired, episodes to converge",
              "experiment, all": "experiments paired, mean steps"}  # fmt: skip
    table.columns = [f"p, {reader.get(c, c)} (unadjusted)" for c in cols]
    return table.rename_axis(None)
