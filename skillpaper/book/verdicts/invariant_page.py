"""The tables and numbers of the Affine invariant feature chapter (eq. (1)), computed from the
constructed paths of :mod:`skillpaper.analysis.paths` and the acquired skills (the chapter only draws
and glues them). Each function returns the table the page shows and the numbers its prose
quotes."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skillpaper.analysis import paths as P
from skillpaper.engine.environment import RIGHT, Room
from skillpaper.engine.invariant_feature import invariant_feature, invariant_features

__all__ = ["INVERSES", "RIDGE6", "RELATIONS", "HOLDS", "skill_paths", "fit_numbers",
           "invariance_study", "singular_study", "relations_study", "sweep_study",
           "magnitude_study", "constructed_table", "ratio_numbers"]  # fmt: skip

#: The inverses of eq. (1) the chapter compares: the pseudo-inverse and three ridges.
INVERSES = {"pinv": {}, "ridge 1e-6": {"singular_handling": "ridge", "ridge_eps": 1e-6},
            "ridge 1e-3": {"singular_handling": "ridge", "ridge_eps": 1e-3},
            "ridge 1e-1": {"singular_handling": "ridge", "ridge_eps": 1e-1}}  # fmt: skip
RIDGE6 = INVERSES["ridge 1e-6"]
#: Fig. 4's relations, as the sweep table names them.
RELATIONS = {"first": "|M₁−M₃| > |M₁−M₄|", "second_printed": "|M₁−M₄| < |M₃−M₄| (printed)",
             "second_numbers": "|M₁−M₄| > |M₃−M₄| (the values)",
             "both (printed)": "both, as printed",
             "both (as the values have it)": "both, as the values have it"}  # fmt: skip
HOLDS = {True: "holds", False: "fails"}
_HOLDS_TEXT = {True: "holds", False: "does not hold"}


def skill_paths(trials) -> list:
    """The path of every skill of ``trials`` in its acquisition room."""
    return [P.make_path(sk.room, sk.room.start, sk.actions, f"skill {t}.{k}")
            for t, tr in enumerate(trials) for k, sk in enumerate(tr.skills)]  # fmt: skip


def fit_numbers(red, blue) -> dict:
    """Fig. 3: M of both paths, their difference, the affine fit of one path's ξ to the
    other's (residual, a₂₂, c₂) and the paths' length."""
    m1, m2 = invariant_feature(red.xi), invariant_feature(blue.xi)
    a, c, residual = P.affine_fit(red.xi, blue.xi)
    return {"M1": m1, "M2": m2, "M12_diff": abs(m1 - m2), "fit_residual": residual,
            "fit_a22": float(a[1, 1]), "fit_c2": float(c[1]), "fig3_T": red.length}  # fmt: skip


def invariance_study(red, blue, shorter, longer, skills):
    """The largest relative change of M under 200 random affine maps, per inverse, over the
    constructed paths, the skills and 200 random walks. Returns (table, numbers, maps)."""
    rng = np.random.default_rng(2024)
    walks = P.random_paths(np.random.default_rng(7), 200)
    test_paths = [red, blue, shorter, longer, *skills, *walks]
    maps = [P.random_affine(rng) for _ in range(200)]
    moved = [np.stack([p.xi @ a.T + c for a, c in maps]) for p in test_paths]  # [map, t, i]
    rows = []
    for name, kw in INVERSES.items():
        worst = 0.0
        for p, xis in zip(test_paths, moved, strict=True):
            m = p.M(**kw)
            change = float(np.max(np.abs(invariant_features(xis, **kw) - m)))
            worst = max(worst, change / max(m, 1e-12))
        rows.append({"inverse": name, "largest relative change of M": worst})
    table = pd.DataFrame(rows)
    numbers = {
        "n_test_paths": len(test_paths),
        "n_degenerate": sum(abs(p.M(**RIDGE6) - p.M()) > 0.01 * p.M() for p in walks),
        "inv_pinv": float(table.iloc[0, 1]),
        "inv_ridge3": float(table.iloc[2, 1]),
        "inv_ridge1": float(table.iloc[3, 1]),
    }
    return table, numbers, maps


def singular_study(maps):
    """M of a straight path in open space and of the singular example, per inverse, with ξ₁
    alone and the largest change under ``maps``. Returns (table, numbers)."""
    open_room = Room(15, np.zeros((0, 2), dtype=int), start=(3, 8))
    straight = P.make_path(open_room, (3, 8), [RIGHT] * 10, "straight, open space")
    rows = []
    for p in (straight, P.singular_example()):
        row = {"path": p.name}
        for name, kw in INVERSES.items():
            row[name] = p.M(**kw)
        row["ξ₁ alone"] = invariant_feature(p.xi[:, :1])
        row["pinv: largest change under the maps"] = max(
            abs(invariant_feature(p.xi @ a.T + c) - p.M()) for a, c in maps
        )
        rows.append(row)
    t = pd.DataFrame(rows)
    numbers = {"sing_open_pinv": float(t.loc[0, "pinv"]), "sing_step_pinv": float(t.loc[1, "pinv"]),
               "sing_step_r6": float(t.loc[1, "ridge 1e-6"]),
               "sing_step_r3": float(t.loc[1, "ridge 1e-3"]),
               "sing_step_r1": float(t.loc[1, "ridge 1e-1"]),
               "sing_step_noninv": float(t.loc[1, "pinv: largest change under the maps"])}  # fmt: skip
    return t, numbers


def relations_study(m1, shorter, longer):
    """Fig. 4's relations on our paths and on the paper's printed M values. Returns (table
    with "holds"/"fails", numbers)."""
    m3, m4 = longer.M(), shorter.M()
    ours = P.figure_4_relations(m1, m3, m4)
    pm = P.PAPER_M
    paper = P.figure_4_relations(pm["M1"], pm["M3"], pm["M4"])
    table = pd.DataFrame(
        {
            "relation": ["|M1 - M3| > |M1 - M4|", "|M1 - M4| < |M3 - M4| (as printed)",
                         "|M1 - M4| > |M3 - M4| (as the printed values have it)"],
            "our paths": [ours["first"], ours["second_printed"], ours["second_numbers"]],
            "the paper's printed M values": [paper["first"], paper["second_printed"],
                                             paper["second_numbers"]],
        }
    )  # fmt: skip
    numbers = {k: float(v) for k, v in {
        "M3": m3, "M4": m4, "d13": abs(m1 - m3), "d14": abs(m1 - m4), "d34": abs(m3 - m4),
        "p13": abs(pm["M1"] - pm["M3"]), "p14": abs(pm["M1"] - pm["M4"]),
        "p34": abs(pm["M3"] - pm["M4"])}.items()}  # fmt: skip
    numbers.update(first_holds=_HOLDS_TEXT[bool(ours["first"])],
                   second_printed_holds=_HOLDS_TEXT[bool(ours["second_printed"])],
                   second_numbers_holds=_HOLDS_TEXT[bool(ours["second_numbers"])],
                   fig4_short_T=shorter.length, fig4_long_T=longer.length)  # fmt: skip
    return table.replace(HOLDS), numbers


def sweep_study():
    """Fig. 4's relations over variants of the loops (:func:`skillpaper.analysis.paths.figure_4_sweep`):
    the share (%) of variants where each holds. Returns (table, numbers)."""
    sweep = P.figure_4_sweep()
    sweep["both (printed)"] = sweep["first"] & sweep["second_printed"]
    sweep["both (as the values have it)"] = sweep["first"] & sweep["second_numbers"]
    cols = list(RELATIONS)
    pinv = sweep[sweep.inverse == "pinv"]
    numbers = {
        "sweep_n": len(pinv),
        "sweep_first": 100 * float(pinv["first"].mean()),
        "sweep_second_printed": 100 * float(pinv["second_printed"].mean()),
        "sweep_second_numbers": 100 * float(pinv["second_numbers"].mean()),
        "sweep_both_numbers": 100 * float(pinv["both (as the values have it)"].mean()),
        "sweep_both_printed": 100 * float(pinv["both (printed)"].mean()),
        "sweep_both_below": 100 * float(((pinv.M3 < pinv.M1) & (pinv.M4 < pinv.M1)).mean()),
        "sweep_first_fails": 100 * float((~pinv["first"]).mean()),
        "sweep_M_low": float(sweep[["M3", "M4"]].min().min()),
        "sweep_M_high": float(sweep[["M3", "M4"]].max().max()),
    }
    by = pd.concat(
        [sweep.groupby("inverse")[cols].mean(),
         pinv.groupby("bases")[cols].mean().rename(index=lambda b: f"pinv, loops on {b}"),
         pinv.groupby("shift")[cols].mean().rename(index=lambda s: f"pinv, shift {s:+d}")]
    )  # fmt: skip
    shares = (100 * by).rename(columns=RELATIONS).rename_axis("variants of the loops").reset_index()
    return shares, numbers


def magnitude_study(skills):
    """M over 500 random walks and over ``skills``, per variant of eq. (1). Returns (wide
    table, numbers, the walks' rows for the figure, skills' M, walks' M) — the last two
    under eq. (1) with the pseudo-inverse."""
    walks = P.random_paths(np.random.default_rng(11), 500)
    table = pd.concat(
        [P.m_table(walks).assign(family="random walks"),
         P.m_table(skills).assign(family="acquired skills")]
    )  # fmt: skip
    summary = table.groupby(["family", "variant"], sort=False)["M"].agg(
        median="median", p95=lambda m: m.quantile(0.95), largest="max",
        share_above_30=lambda m: (m >= 30).mean(),
    )  # fmt: skip
    walk = table.family == "random walks"
    pinv_walks = table[walk & (table.variant == "eq. (1), pinv")]["M"]
    skills_pinv = table[(table.family == "acquired skills") & (table.variant == "eq. (1), pinv")][
        "M"
    ]
    nosqrt = table[walk & (table.variant == "no square root, pinv")]["M"]
    m_1d = np.array([invariant_feature(p.xi[:, :1]) for p in walks])
    numbers = {
        "mag_median": float(pinv_walks.median()),
        "mag_max": float(pinv_walks.max()),
        "mag_skill_lo": float(skills_pinv.min()),
        "mag_skill_hi": float(skills_pinv.max()),
        "mag_nosqrt_share": 100 * float((nosqrt >= 30).mean()),
        "mag_nosqrt_max": float(nosqrt.max()),
        "n_skills_total": len(skills),
        "mag_ratio_1d": float(np.median(pinv_walks.to_numpy() / m_1d)),
        "mag_degenerate": sum(abs(p.M(**RIDGE6) - p.M()) > 0.01 * p.M() for p in walks),
    }
    # one row per variant: the random walks' statistics, then the skills' range
    wide = summary.loc["random walks"].rename(columns={
        "median": "median M, walks", "p95": "95th percentile, walks", "largest": "largest M, walks",
        "share_above_30": "walks with M ≥ 30"})  # fmt: skip
    skills_stats = summary.loc["acquired skills"]
    wide["median M, skills"] = skills_stats["median"]
    wide["largest M, skills"] = skills_stats["largest"]
    wide = wide.rename_axis("variant of eq. (1)").reset_index()
    return wide, numbers, table[walk], skills_pinv, pinv_walks


def constructed_table(red, blue, longer, shorter) -> pd.DataFrame:
    """M of the four constructed paths per variant of eq. (1), and the paper's printed M."""
    pm = P.PAPER_M
    t = P.m_table([red, blue, longer, shorter]).pivot(index="variant", columns="path", values="M")
    t.columns = ["M1 (red)", "M2 (blue)", "M3 (longer)", "M4 (shorter)"]
    t.loc["printed in the paper"] = [pm["M1"], pm["M2"], pm["M3"], pm["M4"]]
    return t.rename_axis("variant of eq. (1)").reset_index()


def ratio_numbers(m1, m3, m4, skills_pinv, pinv_walks) -> dict:
    """M₃/M₁ and M₄/M₁ on our paths and as printed, and the intrinsic reward 2·exp(−|ΔM|/10)
    between a skill and a walk: its median and 5th percentile."""
    pm = P.PAPER_M
    rint = 2 * np.exp(
        -np.abs(skills_pinv.to_numpy()[:, None] - pinv_walks.to_numpy()[None, :]) / 10
    )
    return {"ratio31": m3 / m1, "ratio41": m4 / m1, "paper_ratio31": pm["M3"] / pm["M1"],
            "paper_ratio41": pm["M4"] / pm["M1"], "rint_median": float(np.median(rint)),
            "rint_p05": float(np.quantile(rint, 0.05))}  # fmt: skip
