"""The verdict of one build: the scorecard, every registry entry rendered, the numbers more
than one page quotes, and the one-screen verdict, computed once and glued into every page.

:meth:`BookVerdict.glue` glues, each wrapped in a span that names its key so that a test of
the built book can check that a key reads the same on every page:

- ``m_<row>`` (the mark of a scorecard row, icon and word) and ``w_<row>`` (the word);
- ``f_<fact>``: a shared number;
- ``v_<entry>``, ``v_<entry>_title``, ``v_<entry>_number``, ``v_<entry>_headline``,
  ``v_<entry>_class``: a registry entry rendered for its outcome;
- ``v_headline``: the one-screen verdict (counts, then every class 1 and 2 entry's headline,
  class 1 first).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from skillpaper.analysis import sweep_stats
from skillpaper.analysis.stats import converged, paired_tests, trial_statistic
from skillpaper.book import presentation

from . import findings as _findings  # noqa: F401  (registers the entries)
from . import rooms_claims as _rooms_claims  # noqa: F401  (registers the rooms entries)
from .claims import PAIRS, _pair, intrinsic_trend, pair_improvement
from .claims_exploration import mark_counts, scorecard
from .registry import REGISTRY, Verdict, group_entries, templates
from .rows import BY_CONSTRUCTION, NOT_REPRODUCED, PARTLY, REPRODUCED, _fmt_p
from .runs import BookRuns, mean_steps

__all__ = ["Fact", "BookVerdict", "book_verdict", "executed_scorecard", "findings_table",
           "headline_markdown", "glue_verdicts", "CI_METHOD"]  # fmt: skip

#: The one CI method of every mean over trials the book prints.
CI_METHOD = "95 % percentile bootstrap CI over trials"


@dataclass(frozen=True)
class Fact:
    """A number (or short text) that more than one page quotes: its ``value`` and the
    ``text`` every page shows."""

    key: str
    value: object
    text: str


def _onset_text(onset: float) -> str:
    return f"{onset:.0f}" if np.isfinite(onset) else "never (no rise)"


def _facts(runs: BookRuns, card: pd.DataFrame) -> dict[str, Fact]:
    from skillpaper.analysis.stats import summary_table
    from skillpaper.analysis.stress import ROOM_SIDES
    from skillpaper.book.sweep_grids import SWEEPS

    r = runs.results
    out: dict[str, Fact] = {}

    def put(key, value, fmt="{}"):
        text = fmt.format(value) if not isinstance(value, str) else value
        out[key] = Fact(key, value, text)

    put("scale_name", runs.scale.name)
    put("n_trials", r.trials)
    put("n_experiments", r.experiments)
    put("n_episodes", r.episodes)
    put("last_episode", r.episodes - 1)
    put("ci_method", CI_METHOD)
    steps = trial_statistic(r, "all").mean(axis=1)
    first = r.trial_curves("steps")[:, :, 0].mean(axis=1)
    reached = converged(r).sum(axis=1)
    summary = summary_table(r)
    for m in r.methods:
        i = r.index(m)
        put(f"steps_{m}", float(steps[i]), "{:.1f}")
        row = summary.loc[m]
        put(f"steps_ci_{m}", f"{row['steps_all_low']:.1f}–{row['steps_all_high']:.1f}")
        put(f"first_{m}", float(first[i]), "{:.1f}")
        put(f"converged_{m}", int(reached[i]))
    tests = paired_tests(r, "all")
    for fast, slow, key in PAIRS:
        p = _pair(tests, fast, slow)[2]
        put(f"p_{key}", _fmt_p(p, r.trials))
        put(f"poi_{key}", pair_improvement(r, fast, slow), "{:.2f}")
    tr = intrinsic_trend(r)
    put("rint_early", tr["early"], "{:.3f}")
    put("rint_late", tr["late"], "{:.3f}")
    put("rint_window", tr["window"])
    put("rint_late_start", tr["episodes"] - tr["window"])
    put("rint_peak_share", 100 * tr["peak_share"], "{:.0f} %")
    put("onset", tr["onset"], _onset_text(tr["onset"]))
    put("slope_early", 100 * tr["slope_early"], "{:.3f}")
    put("slope_late", 100 * tr["slope_late"], "{:.3f}")
    put("slope_boundary", tr["boundary"])
    lengths = np.asarray(r.skill_lengths)
    if lengths.size:
        shortest = r.config.skill_length
        put("skill_T", shortest)
        put("skill_shortest_share", 100 * float(np.mean(lengths == shortest)), "{:.1f} %")
        put("skill_longest", int(lengths.max()))
        put("skill_total", int(lengths.size))
    ex = runs.explore.groupby("method", observed=True).mean(numeric_only=True)
    for m in r.methods:
        put(f"pairs_{m}", 100 * float(ex.loc[m, "pairs"]), "{:.1f} %")
    counts = mark_counts(card)
    put("n_claims", counts["claims"])
    put("n_rows", counts["total"])
    put("n_reproduced", counts[REPRODUCED])
    put("n_partly", counts[PARTLY])
    put("n_not", counts[NOT_REPRODUCED])
    put("n_construction", counts[BY_CONSTRUCTION])
    for mark, key in ((PARTLY, "partly_list"), (NOT_REPRODUCED, "not_list"),
                      (BY_CONSTRUCTION, "construction_list")):  # fmt: skip
        claims = card.loc[card["mark"] == mark, "claim"]
        put(key, "; ".join(claims) if len(claims) else "none")
    other = runs.variant("intrinsic", skill_source="other_goal")
    put("other_first", float(other.trial_curves("steps")[0, :, 0].mean()), "{:.1f}")
    put("other_steps", mean_steps(other), "{:.1f}")
    dense = sweep_stats.ordering(runs.sweep("sensitivity"), "mean_steps").set_index("label")
    put("obst_proposed_60", float(dense.loc["n_obstacles=60", "proposed"]), "{:.1f}")
    put("obst_options_60", float(dense.loc["n_obstacles=60", "options"]), "{:.1f}")
    dev = runs.variant("sensitivity", skill_execution="until_deviation")
    last = dev.steps[dev.index("proposed")][:, :, -1]
    put("dev_stuck", int((last == dev.config.max_steps).sum()))
    put("dev_experiments", int(last.size))
    put("room_sides", ", ".join(map(str, ROOM_SIDES)))
    counts_sk = sorted({v["n_skills"] for v in SWEEPS["skills"].grid if "n_skills" in v})
    put("skill_counts", ", ".join(map(str, counts_sk)))
    return out


def findings_table(verdicts: dict[str, Verdict]) -> pd.DataFrame:
    """One row per registry entry: key, class, finding (title), we_find, number, chapter,
    anchor."""
    rows = [dict(key=v.id, consequence=v.consequence, finding=v.title, we_find=v.text,
                 number=v.number, chapter=REGISTRY[v.id].chapter, anchor=REGISTRY[v.id].anchor)
            for v in verdicts.values()]  # fmt: skip
    cols = ["key", "consequence", "finding", "we_find", "number", "chapter", "anchor"]
    frame = pd.DataFrame(rows, columns=cols)
    frame["anchor"] = frame["anchor"].astype(object).where(frame["anchor"].notna(), None)
    return frame


def headline_markdown(verdicts: dict[str, Verdict], facts: dict[str, Fact]) -> str:
    """The one-screen verdict: the counts sentence, then the headline of every class 1 and
    2 entry, class 1 first (registry order within a class)."""
    numbers = {k: f.text for k, f in facts.items()}
    counts = templates()["headline_counts"]["headline"].format(**numbers)
    ranked = sorted((v for v in verdicts.values() if v.consequence < 3),
                    key=lambda v: v.consequence)  # fmt: skip
    return " ".join([counts, *(v.headline for v in ranked)])


@dataclass
class BookVerdict:
    """Everything the book decides, computed once per build: the scorecard ``card``, every
    registry entry rendered (``verdicts``), the ``findings`` table and the shared numbers
    ``facts`` (key -> :class:`Fact`)."""

    runs: BookRuns
    card: pd.DataFrame
    verdicts: dict
    facts: dict = field(default_factory=dict)

    @property
    def findings(self) -> pd.DataFrame:
        return findings_table(self.verdicts)

    @property
    def headline(self) -> str:
        return headline_markdown(self.verdicts, self.facts)

    def mark(self, key: str) -> str:
        """The mark of the scorecard row ``key``."""
        hit = self.card[self.card["key"] == key]
        if hit.empty:
            raise KeyError(f"no scorecard row {key!r}; rows: {list(self.card['key'])}")
        return str(hit["mark"].iloc[0])

    def glue(self, glue=None) -> None:
        """Glue every key of the module's docstring (Markdown with a keyed span; paste with
        ``{glue:md}``)."""
        if glue is None:
            from myst_nb import glue
        from IPython.display import Markdown

        def put(key, html):
            glue(key, Markdown(html), display=False)

        for r in self.card.itertuples(index=False):
            put(f"m_{r.key}", presentation.mark_html(r.mark, r.key))
            glue(f"w_{r.key}", r.mark, display=False)
        for key, f in self.facts.items():
            put(f"f_{key}", presentation.fact_html(f))
        glue_verdicts(self.verdicts.values(), glue)
        put("v_headline", presentation.verdict_html("headline", "text", self.headline))


def glue_verdicts(verdicts, glue=None) -> None:
    """Glue each rendered entry of ``verdicts`` as ``v_<id>``, ``v_<id>_title``,
    ``v_<id>_number``, ``v_<id>_headline`` and ``v_<id>_class`` (Markdown in a keyed span)."""
    if glue is None:
        from myst_nb import glue
    from IPython.display import Markdown

    def put(key, html):
        glue(key, Markdown(html), display=False)

    for v in verdicts:
        put(f"v_{v.id}", presentation.verdict_html(v.id, "text", v.text))
        for part in ("title", "number", "headline"):
            put(f"v_{v.id}_{part}", presentation.verdict_html(v.id, part, getattr(v, part)))
        put(f"v_{v.id}_class", presentation.verdict_html(v.id, "class", str(v.consequence)))


def executed_scorecard(scale=None, seed: int = 0, runs: BookRuns | None = None) -> pd.DataFrame:
    """The book's scorecard: the shared protocol run, the constructed paths of Figs. 3-4 and
    their variants with the pseudo-inverse (:mod:`skillpaper.analysis.paths`), the exploration
    measures of the shared run's experiments and the ill-fitting-skill runs of the
    intrinsic-reward ablation."""
    from skillpaper.analysis import paths

    runs = runs or BookRuns(scale, seed)
    results = runs.results
    _, red, blue = paths.figure_3_paths()
    _, shorter, longer = paths.figure_4_paths()
    M = {"M1": red.M(), "M2": blue.M(), "M3": longer.M(), "M4": shorter.M()}
    sweep = paths.figure_4_sweep()
    sweep = sweep[sweep["inverse"] == "pinv"]  # the default inverse of eq. (1), SPEC §3
    q = trial_statistic(results, "all")[results.index("q_learning")]
    ill = {
        kind: trial_statistic(runs.variant("intrinsic", skill_source=kind), "all")[0]
        for kind in ("random", "other_goal")
    }
    return scorecard(results, M, sweep, runs.explore, (q, ill))


def book_verdict(scale=None, seed: int = 0) -> BookVerdict:
    """The scorecard, every registry entry and the shared numbers of a build at ``scale``.
    In the book's strict mode, computed once per build and stored beside the runs
    (:mod:`skillpaper.book.verdicts.verdict_store`); otherwise computed on every call."""
    from skillpaper.book.book_runs import strict
    from skillpaper.runs.cache import cache_dir

    from .verdict_store import stored

    runs = BookRuns(scale, seed)

    def compute() -> dict:
        card = executed_scorecard(runs=runs)
        verdicts = {key: e.compute(runs) for key, e in group_entries("findings").items()}
        return {"card": card, "verdicts": verdicts, "facts": _facts(runs, card)}

    parts = stored(cache_dir(), runs.scale.name, seed, compute) if strict() else compute()
    return BookVerdict(runs, **parts)
