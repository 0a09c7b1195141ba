"""Every setting of the reproduction, where it comes from and where the book varies it.

The book's appendix page "Interpretations" is generated from this module and from
:class:`skillpaper.config.PaperConfig`: one row per field (its default, its source, its
alternatives, the chapters that sweep it) plus the few choices that are fixed by
construction and are not fields. The items are numbered as in the project's specification,
§1 (grid world) to §9 (scales); the book writes "SPEC §n" for item n and links it to its
section of that page (label ``spec-<n>``).

The grids of the book's sweeps, which the page lists beside each field, are in
:mod:`skillpaper.book.sweep_grids`.

Sources
    ``[paper]``: stated in the paper, implemented as written.
    ``[choice]``: the paper is silent or ambiguous; the default is the project's choice and
    the alternatives are runnable.
    ``ablation``: a switch that takes a part of the method away or changes its input; the
    default is the paper's method.
"""

from __future__ import annotations

import functools
import inspect
import re
from dataclasses import fields

from skillpaper.analysis import sweep_stats
from skillpaper.config import CHOICES, PaperConfig, field_doc

from .spec_items import SECTIONS, link_spec
from .sweep_grids import SWEEPS

__all__ = [
    "FIXED",
    "field_section",
    "field_source",
    "settings_table",
    "fixed_table",
    "effects_table",
    "page_numbers",
    "table_cell",
    "values_cell",
    "effect_text",
    "where_swept",
    "section_markdown",
    "beyond_paper_markdown",
    "collapsed",
]

# --- settings that are not fields ------------------------------------------------------
#: Choices fixed by construction (not fields of PaperConfig): (section, setting, default,
#: source, alternatives, why it is not varied).
FIXED = [
    (1, "coordinates", "(x, y), x to the right, y up; (1,1) at the lower left", "[choice]",
     "any other convention", "a naming convention: it changes no number"),
    (2, "range reading", "free cells before the first wall or obstacle, capped at 2", "[choice]",
     "distance to the obstacle (one more)", "adds a constant to ξ2, which leaves M unchanged "
     "(eqs. (1)-(3))"),
    (3, "readings of an execution", "T + 1 (the start cell, then one after each action)",
     "[choice]", "T (no start reading)", "fixed; the split of the T + 1 readings is "
     "`feature_split`"),
    (5, "greedy ties", "broken at random once per trial, with the trial's acquisition stream",
     "[choice]", "first action in a fixed order", "not varied"),
    (5, "primitives among the options", "the four primitive actions are one-step options; "
     "values start at 0", "[choice]", "options only", "the standard construction of the "
     "option framework"),
    (5, "interruption and intra-option learning", "as in the option framework's paper",
     "[paper] → [choice]", "none", "the paper names both; the details follow that paper"),
    (6, "random streams", "actions and skills drawn from two separate streams", "[choice]",
     "one stream", "makes β = 0 equal Q-learning bit for bit (a test)"),
    (6, "cut-short update", "eq. (5) with the elapsed k steps in place of T_Λ", "[choice]",
     "skip the update; always T_Λ", "not varied (the r_int part is `cut_short_intrinsic`)"),
    (8, "paired unit and statistic", "the trial; a trial's mean steps over all episodes",
     "[choice]", "last-50-episode mean, episodes to converge, pairing experiments, Wilcoxon, "
     "Welch", "an analysis choice: the Discussion gives every p-value"),
    (8, "episodes to converge", "first episode e whose 10-episode mean (e..e+9) is within 10 % "
     "of the trial's shortest path; censored at the number of episodes", "[choice]",
     "other windows and tolerances", "not varied"),
    (8, "bootstrap intervals", "95 % percentile bootstrap over trials, 9,999 resamples, fixed "
     "seed", "[choice]", "BCa or studentized intervals", "not varied"),
    (8, "common random numbers", "the three methods share every trial's rooms and every "
     "experiment's learning seeds", "[choice]", "independent seeds per method",
     "fixes which draws are compared, not what is computed"),
    (8, "seeding", "one master seed → numpy SeedSequence → every stream", "[choice]",
     "another master seed", "same seed, same bits, for any number of workers"),
    (8, "episode numbering", "from 0: episode e is the e of τ = 0.2 exp(−e/200) and the "
     "index of the arrays; a run's 300 episodes are 0–299", "[choice]",
     "from 1 (1–300)", "one number per episode in the formula, the code, the figures and "
     "the text"),
    (10, "the macro-action rival compared with", "the strongest of the four readings of "
     "`macro_max_over_macros` × `macro_primitive_updates`: the lowest mean steps over the ten "
     "goal placements of the stress tests", "[choice]", "the default reading; the best in the "
     "paper's room only", "fixed before the runs (failure-and-remedy chapter)"),
    (11, "remedy protocol", "development: the ten goal placements at seed 0, at most one of "
     "`intrinsic_centred`, `bias_tempered` or both picked; test, run once: 30 trials with random "
     "goals and the paper's room at a fresh seed", "[choice]", "none", "fixed before the runs; "
     "success: ≥ 90 % of the gain kept in the paper's room and no worse than Q-learning with "
     "random goals (one-sided paired t-tests, Holm)"),
    (9, "scale", "paper: 30 trials × 10 experiments × 300 episodes", "[paper]",
     "smoke: 3 × 2 × 60 (for tests)", "chosen by SKILLPAPER_SCALE, never by editing a "
     "notebook"),
    (12, "rooms example: G2", "(row 9, column 9) of the four-rooms map, in the lower-right "
     "room", "[choice]", "any cell in the middle of a room", "Sutton, Precup & Singh give no "
     "cell; the chapter on the options framework's home ground reports it"),
    (12, "rooms example: hallway policies", "optimal for the option's own subgoal under the "
     "slip; ties up, right, down, left", "[choice]", "a deterministic shortest path",
     "both run in that chapter's table of readings"),
    (12, "rooms example: readings of claims 1-3", "accurate = within 1 %, V₀(G) = 1, an option "
     "ends at once in a hallway, goal-aware models", "[choice]", "non-zero, 5 %; V₀(G) = 0; "
     "continue; goal-blind", "all run in that chapter's table of readings"),
    (12, "rooms example: SMDP Q-learning", "Q₀ = 0; 20 runs × 10,000 episodes; episode cap "
     "10⁶ steps", "[choice]", "other counts", "the text gives none of them"),
]  # fmt: skip


# --- reading PaperConfig -----------------------------------------------------------------
@functools.cache
def _section_of_fields() -> dict[str, int]:
    """Field name -> the number of the ``# --- n. Title`` block of PaperConfig it is in (read
    once a process)."""
    source = inspect.getsource(PaperConfig)
    section, out = None, {}
    for line in source.splitlines():
        m = re.match(r"\s*# --- (\d+)\. ", line)
        if m:
            section = int(m.group(1))
            continue
        m = re.match(r"\s{4}(\w+): \w+ = ", line)
        if m and section is not None:
            out[m.group(1)] = section
    return out


def field_section(name: str) -> int:
    """The SPEC item (1-9) a field of :class:`PaperConfig` belongs to."""
    sections = _section_of_fields()
    if name not in sections:
        raise ValueError(f"unknown config field {name!r}; known: {sorted(sections)}")
    return sections[name]


def field_source(name: str) -> str:
    """``"[paper]"``, ``"[choice]"``, ``"[paper], [choice]"`` or ``"ablation"``, read from
    the field's docstring."""
    doc = field_doc(name)
    if "Ablation" in doc or "ablation" in doc:
        return "ablation"
    paper, choice = "[paper]" in doc, "[choice]" in doc
    if paper and choice:
        return "[paper], [choice]"
    return "[choice]" if choice else "[paper]"


def _fmt(value) -> str:
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _swept_values() -> dict[str, dict[str, list]]:
    """Field -> sweep name -> the values the sweep gives it (besides the default)."""
    out: dict[str, dict[str, list]] = {}
    for name, sw in SWEEPS.items():
        for changes in sw.grid:
            for f, v in changes.items():
                values = out.setdefault(f, {}).setdefault(name, [])
                if v not in values:
                    values.append(v)
    return out


def settings_table():
    """One row per field of :class:`PaperConfig`, in the order of the class: ``section``,
    ``field``, ``default``, ``source``, ``alternatives`` (the allowed values of a string
    choice, else the values the book's sweeps use, else "any valid value"), ``swept``
    (sweep names, see :data:`~skillpaper.book.sweep_grids.SWEEPS`) and ``doc`` (the field's docstring)."""
    import pandas as pd

    default = PaperConfig()
    swept = _swept_values()
    rows = []
    for f in fields(PaperConfig):
        value = getattr(default, f.name)
        if f.name in CHOICES:
            alts = [v for v in CHOICES[f.name] if v != value]
        elif f.type == "bool":
            alts = [not value]
        else:
            alts = sorted({v for vs in swept.get(f.name, {}).values() for v in vs} - {value})
        rows.append(
            {
                "section": field_section(f.name),
                "field": f.name,
                "default": _fmt(value),
                "source": field_source(f.name),
                "alternatives": ", ".join(_fmt(v) for v in alts) or "any valid value",
                "swept": ", ".join(swept.get(f.name, {})),
                "doc": field_doc(f.name),
            }
        )
    return pd.DataFrame(rows)


def fixed_table():
    """:data:`FIXED` as a DataFrame: section, setting, default, source, alternatives, why."""
    import pandas as pd

    columns = ["section", "setting", "default", "source", "alternatives", "why"]
    return pd.DataFrame(FIXED, columns=columns)


def effects_table(sweeps: dict):
    """The measured effect of every alternative the book's sweeps run.

    ``sweeps`` maps names of :data:`~skillpaper.book.sweep_grids.SWEEPS` to their :class:`skillpaper.runs.sweep.SweepResult`.
    One row per variant other than a sweep's base: ``sweep``, ``label`` (the changes),
    ``fields`` (the fields it changes), ``proposed`` (the proposed method's mean over
    trials of a trial's mean steps, the statistic of SPEC §8), ``base`` (the same at the
    sweep's base variant), ``p`` (paired t-test over trials against the base, common random
    numbers) and ``ordering`` (does proposed < options < Q-learning hold with every
    p < 0.001, for sweeps of all three methods, else None)."""
    import pandas as pd

    rows = []
    for name, res in sweeps.items():
        if not res.variants:
            continue
        ref = next((i for i, v in enumerate(res.variants) if not v), None)
        if name == "beta":
            ref = res.index(beta=PaperConfig().beta)
        if ref is None:
            ref = res.index(**{k: getattr(PaperConfig(), k) for k in res.variants[0]})
        versus = sweep_stats.versus(res, reference=ref)
        has_all = {"q_learning", "options", "proposed"} <= set(res.results[0].methods)
        order = sweep_stats.ordering(res, "mean_steps") if has_all else None
        for i, changes in enumerate(res.variants):
            if i == ref:
                continue
            rows.append(
                {
                    "sweep": name,
                    "label": res.labels[i],
                    "fields": tuple(changes),
                    "proposed": float(versus.loc[i, "mean"]),
                    "base": float(versus.loc[ref, "mean"]),
                    "p": float(versus.loc[i, "p"]),
                    "ordering": None if order is None else bool(order.loc[i, "holds"]),
                }
            )
    return pd.DataFrame(
        rows, columns=["sweep", "label", "fields", "proposed", "base", "p", "ordering"]
    )


# --- the Interpretations page: its tables as Markdown, built here so the page only shows them --
def page_numbers(settings, fixed) -> dict:
    """The page's counts: fields, fields that are [choice], fixed settings (not fields)."""
    return {
        "i_fields": len(settings),
        "i_choices": int(settings["source"].str.contains("choice").sum()),
        "i_fixed": len(fixed),
    }


def table_cell(text) -> str:
    """``text`` for a cell of a Markdown table: pipes escaped, double backticks single, and
    every "SPEC §n" linked (:func:`link_spec`)."""
    return link_spec(str(text).replace("|", "\\|").replace("``", "`"))


def values_cell(text) -> str:
    """The alternatives ``text`` of a setting (comma-separated values) for a Markdown table
    cell, each value set as code like the defaults (``False``, ``area_exit``); "any valid value"
    and text already holding code as :func:`table_cell` gives them."""
    text = str(text)
    if text == "any valid value" or "`" in text:
        return table_cell(text)
    return ", ".join(f"`{v}`" for v in text.split(", "))


def effect_text(field: str, effects) -> str:
    """The measured effect of the alternatives of ``field`` (rows of :func:`effects_table`
    that change it): "default <base>; <value> → <mean> (p …; ordering holds|**fails**); …",
    or "not swept"."""
    from .presentation import format_p

    rows = effects[effects["fields"].apply(lambda f: field in f)]
    parts, base = [], None
    for r in rows.itertuples():
        value = r.label.split("=", 1)[1] if r.fields == (field,) else r.label
        text = f"{value} → {r.proposed:.1f} ({format_p(r.p)}"
        if r.ordering is not None:
            text += "; ordering " + ("holds" if r.ordering else "**fails**")
        parts.append(text + ")")
        base = r.base
    if not parts:
        return "not swept"
    return f"default {base:.1f}; " + "; ".join(parts)


def where_swept(names: str) -> str:
    """Links to the chapters that run the sweeps named in ``names`` (comma-separated names of
    :data:`~skillpaper.book.sweep_grids.SWEEPS`), each chapter once, or "—"."""
    from .presentation import CHAPTERS

    links = []
    for n in [n.strip() for n in names.split(",") if n.strip()]:
        stem = SWEEPS[n].chapter
        link = f"[{CHAPTERS[stem]}]({stem}.ipynb)"
        if link not in links:
            links.append(link)
    return ", ".join(links) or "—"


def section_markdown(n: int, settings, fixed, effects) -> str:
    """Item ``n`` of the page as Markdown: a table of its settings (the fields of
    ``settings`` and the fixed settings of ``fixed`` in section ``n``), then the measured
    effect of every swept field (``effects``, :func:`effects_table`)."""
    if n not in SECTIONS:
        raise ValueError(f"section {n!r} is not one of {sorted(SECTIONS)}")
    head = "| Setting | Default | Source | Alternatives |\n|---|---|---|---|\n"
    lines, effects_md = [], []
    for r in settings[settings["section"] == n].itertuples():
        alts = values_cell(r.alternatives) + (f"; run in {where_swept(r.swept)}" if r.swept else "")
        lines.append(f"| `{r.field}`: {table_cell(r.doc)} | `{r.default}` | {r.source} | {alts} |")
        if r.swept:
            effects_md.append(f"- `{r.field}`: " + effect_text(r.field, effects))
    for r in fixed[fixed["section"] == n].itertuples():
        lines.append(
            f"| {table_cell(r.setting)} (not a field) | {table_cell(r.default)} | {r.source} "
            f"| {table_cell(r.alternatives)}; {table_cell(r.why)} |"
        )
    text = head + "\n".join(lines) + "\n"
    if effects_md:
        text += "\n**Measured effect** (proposed method's mean steps per episode):\n\n"
        text += "\n".join(effects_md) + "\n"
    return text


def beyond_paper_markdown(settings) -> str:
    """§10 as Markdown: the settings the stress tests vary, each listed under the item it
    belongs to, and the macro-action rival (a learner, not a setting)."""
    from skillpaper.analysis.stress import GOAL_PLACEMENTS, NO_INTERRUPTION

    varied = dict.fromkeys(f for ch in GOAL_PLACEMENTS.values() for f in ch)
    varied.update(dict.fromkeys(NO_INTERRUPTION))
    varied["feature_form"] = None
    head = "| Setting | Default | Listed under | Alternatives |\n|---|---|---|---|\n"
    lines = []
    for r in settings[settings["field"].isin(list(varied))].itertuples():
        item = f"{{ref}}`§{r.section} <spec-{r.section}>`"
        lines.append(
            f"| `{r.field}`: {table_cell(r.doc)} | `{r.default}` | {item} "
            f"| {values_cell(r.alternatives)} |"
        )
    lines.append(
        '| the skills as macro-actions: a learner, not a setting (`methods=("macro_actions",)`) '
        "| not run by the paper | — | run beside the paper's three learners |"
    )
    return head + "\n".join(lines) + "\n"


def collapsed(markdown: str) -> str:
    """An item's tables (:func:`section_markdown`, :func:`beyond_paper_markdown`) inside a
    collapsed dropdown: the items beyond the paper (§10 to §12), whose long tables a reader
    opens when a chapter links there."""
    from .presentation import dropdown

    return dropdown("Its settings: default, source, alternatives and measured effect", markdown)


def _check() -> None:  # every field is in a numbered block of PaperConfig
    names = {f.name for f in fields(PaperConfig)}
    missing = names - set(_section_of_fields())
    if missing:  # pragma: no cover - a new field outside the numbered blocks
        raise RuntimeError(f"config fields outside a numbered block: {sorted(missing)}")


_check()
