"""One verdict for the whole book, as the notebooks use it: every glued key exists, every finding
links to its chapter, the stress findings read the chapter's tables, and guards that the
notebooks glue the verdict and decide nothing themselves. (The registry, the rules, the rows
and the verdict itself have their own modules' tests: test_registry, test_rules, test_rows,
test_book.)

The checks read the notebooks' sources, the registry with constructed numbers and one
smoke-scale verdict; the built book is checked by ``tests_browser/test_verdicts.py``."""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path

import pytest

from skillpaper.book import interpretations as I
from skillpaper.book import spec_items
from skillpaper.book.presentation import (
    CHAPTERS,
    findings_markdown,
)
from skillpaper.book.verdicts import book_verdict
from skillpaper.book.verdicts.registry import PARTS, group_entries
from skillpaper.config import PaperConfig, field_names

BOOK = Path(__file__).resolve().parent.parent / "book"
NOTEBOOKS = sorted(BOOK.glob("*.ipynb"))
#: The chapters that are thin: they import, call one function per figure or table, and glue.
THIN = (
    "intro",
    "discussion",
    "stress_tests",
    "main_results",
    "sensitivity",
    "ablation_beta",
    "ablation_intrinsic",
    "failure_remedy",
    "interpretations",
    "skills_options",
    "gridworld",
    "data",
    "compute",
    "invariant_feature",
    "four_rooms",
)
REF = re.compile(r"\{glue:md\}`([mfwv])_([A-Za-z0-9_]+)`")


def _cells(path: Path):
    return json.loads(path.read_text())["cells"]


def _source(cell) -> str:
    s = cell["source"]
    return s if isinstance(s, str) else "".join(s)


def _code(path: Path) -> str:
    lines = []
    for c in _cells(path):
        if c["cell_type"] == "code":
            lines += [ln for ln in _source(c).splitlines() if not ln.startswith("%")]
    return "\n".join(lines)


@pytest.fixture(scope="module")
def verdict():
    return book_verdict("smoke")


def test_chapter_titles_are_the_pages_titles():
    for path in NOTEBOOKS:
        first = next(_source(c) for c in _cells(path) if c["cell_type"] == "markdown")
        title = next(ln[2:].strip() for ln in first.splitlines() if ln.startswith("# "))
        assert CHAPTERS[path.stem] == title, path.stem
        for c in _cells(path):  # a link to a chapter is a {doc} role: it shows the title
            if c["cell_type"] == "markdown":
                for text, stem in re.findall(r"\[([^\]]+)\]\(([a-z_]+)\.ipynb\)", _source(c)):
                    assert text in (CHAPTERS.get(stem), "How to rerun"), (path.stem, text)


# --- the pages glue the verdict and decide nothing ------------------------------------------
def test_every_glued_key_exists(verdict):
    glued = {}
    verdict.glue(lambda key, value, display: glued.__setitem__(key, value))
    for key in group_entries("rooms"):  # glued by the rooms chapter (rooms_verdict)
        glued.update(dict.fromkeys([f"v_{key}", *(f"v_{key}_{p}" for p in PARTS[:3])]))
    used = 0
    for path in NOTEBOOKS:
        for cell in _cells(path):
            if cell["cell_type"] == "markdown":
                for kind, key in REF.findall(_source(cell)):
                    used += 1
                    assert f"{kind}_{key}" in glued, f"{path.name}: {kind}_{key} is not glued"
    assert used > 50


def _glue_calls(path: Path):
    tree = ast.parse(_code(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "glue":
            yield node


def test_no_page_glues_a_computed_string():
    """A glued value is a number, a figure or a name from the package: never a string built on
    the page (an f-string, a conditional, a join or a concatenation)."""
    for path in NOTEBOOKS:
        for call in _glue_calls(path):
            if len(call.args) < 2:
                continue
            value = call.args[1]
            bad = isinstance(value, ast.JoinedStr | ast.IfExp) or (
                isinstance(value, ast.Call) and getattr(value.func, "attr", "") in ("join", "format")
            ) or (isinstance(value, ast.BinOp) and any(
                isinstance(x, ast.Constant | ast.JoinedStr) and isinstance(getattr(x, "value", ""), str)
                for x in (value.left, value.right)))  # fmt: skip
            if path.stem in THIN:
                assert not bad, (
                    f"{path.name}: glues a string built on the page: {ast.unparse(call)}"
                )


def test_no_number_is_glued_on_two_pages():
    """A key glued by a notebook itself is glued on one page only: a number that two pages
    quote is a fact of the verdict (computed once), not two computations."""
    seen: dict[str, set] = {}
    for path in NOTEBOOKS:
        for call in _glue_calls(path):
            if call.args and isinstance(call.args[0], ast.Constant):
                seen.setdefault(call.args[0].value, set()).add(path.stem)
    twice = {k: v for k, v in seen.items() if len(v) > 1}
    assert not twice, twice


def test_pages_glue_the_verdict_and_never_their_own_copy():
    own = re.compile(r"""glue\(\s*f?["'][mfwv]_""")
    for path in NOTEBOOKS:
        code = _code(path)
        md = "\n".join(_source(c) for c in _cells(path) if c["cell_type"] == "markdown")
        assert not own.search(code), f"{path.name} glues an m_/f_/w_/v_ key itself"
        if REF.search(md):
            assert re.search(r"\b(book|rooms)_verdict\(", code) and ".glue()" in code, path.name


@pytest.mark.parametrize("stem", THIN)
def test_thin_pages_define_decide_and_compute_nothing(stem):
    code = _code(BOOK / f"{stem}.ipynb")
    tree = ast.parse(code)
    for node in ast.walk(tree):
        assert not isinstance(node, ast.FunctionDef | ast.ClassDef | ast.Lambda), stem
        assert not isinstance(node, ast.IfExp | ast.If), f"{stem}: a word chosen on the page"
        if isinstance(node, ast.Attribute):
            assert node.attr not in ("mean", "sum", "std", "max", "min", "argmax"), (
                stem,
                node.attr,
            )
    assert "import numpy" not in code and "from skillpaper.analysis import stats" not in code, stem
    visible = toggles = 0
    for cell in _cells(BOOK / f"{stem}.ipynb"):
        if cell["cell_type"] == "code":
            tags = set(cell["metadata"].get("tags", []))
            toggles += "hide-input" in tags
            visible += not ({"remove-cell", "remove-input", "hide-input"} & tags)
            assert "print(" not in _source(cell), stem
    assert visible <= 1, f"{stem}: {visible} visible code cells (one teaching cell at most)"
    assert toggles <= 3, f"{stem}: {toggles} 'show code' toggles (3 at most)"


def test_class_one_findings_are_in_the_intro_and_discussion():
    for stem in ("intro", "discussion"):
        md = "\n".join(
            _source(c) for c in _cells(BOOK / f"{stem}.ipynb") if c["cell_type"] == "markdown"
        )
        assert "{glue:md}`v_headline`" in md, stem


def test_every_finding_links_to_its_chapter(verdict):
    from skillpaper.book.presentation import LINKED_CHAPTERS

    table = verdict.findings
    assert list(table["key"]) == list(group_entries("findings")) and table["key"].is_unique
    for r in table.itertuples(index=False):
        assert r.chapter in LINKED_CHAPTERS, r.key
        if r.anchor:  # the label the row links to is defined in its chapter
            page = "".join(_source(c) for c in _cells(BOOK / f"{r.chapter}.ipynb"))
            assert f"({r.anchor})=" in page, (r.key, r.anchor)
    md = findings_markdown(table)
    assert "<nan>" not in md and "<None>" not in md


def test_stress_findings_read_the_stress_tables(verdict):
    """The stress-test entries read the chapter's own tables (computed once)."""
    from skillpaper.book.verdicts import stress_tables as st

    runs = verdict.runs
    g = st.goal_table(runs)
    goal = verdict.verdicts["goal_fit"].numbers
    assert goal["c151_proposed"] == g.loc["corner (15,1)", st.LABELS["proposed"]]
    assert goal["n"] == len(g)
    macro = verdict.verdicts["macro_gap"].numbers
    t = st.macro_tests(runs).set_index(["a", "b"]).loc[("macro_actions", "proposed")]
    assert macro["p"] == t["p_holm"]
    # the rival is the strongest reading, read from the runs: the lowest mean over placements
    table = runs.macro_variant_table
    assert macro["variant"] == table.loc["all placements"].idxmin() == runs.strongest_variant
    strongest = runs.macro_variants[(macro["variant"], "paper: corner (15,15)")]
    assert macro["macro"] == strongest.trial_means("steps")[0].mean()
    assert st.macro_table(runs).loc[st.LABELS["macro_actions"], "mean steps"] == pytest.approx(
        macro["macro"]
    )
    mech = verdict.verdicts["failure_mechanism"]
    assert mech.outcome == ("yes" if all(mech.numbers[k] for k in (
        "positive_target", "bias_weight_grows", "trapped_in_corner", "goal_rarely_reached"))
        else "no")  # fmt: skip
    assert verdict.verdicts["remedy"].numbers["pick"] in ("none", "centred intrinsic reward",
                                                          "tempered bias", "centred and tempered")  # fmt: skip


# --- the interpretations page --------------------------------------------------------------
def test_settings_table_lists_every_field_once():
    table = I.settings_table()
    assert list(table["field"]) == field_names()
    assert set(table["section"]) <= set(spec_items.SECTIONS)
    src = dict(zip(table["field"], table["source"], strict=True))
    assert src["n_obstacles"] == "[choice]" and src["alpha"] == "[paper]"
    assert src["skill_value_extrinsic"] == "ablation"
    default = PaperConfig()
    swept = dict(zip(table["field"], table["swept"], strict=True))
    assert "sensitivity" in swept["n_obstacles"] and "beta" in swept["beta"]
    assert str(default.n_obstacles) == table.set_index("field").loc["n_obstacles", "default"]


def test_every_string_choice_is_swept_somewhere():
    swept = dict(zip(*(I.settings_table()[c] for c in ("field", "swept")), strict=True))
    for name in ("reward_rule", "odometer_origin", "odometer_metric", "singular_handling",
                 "feature_split", "skill_execution", "cut_short_intrinsic", "skill_acceptance",
                 "option_termination", "skill_source"):  # fmt: skip
        assert swept[name], name


def test_link_spec():
    assert (
        spec_items.link_spec("the unit (SPEC §8 [choice])")
        == "the unit ({ref}`SPEC §8 <spec-8>` [choice])"
    )
    assert spec_items.link_spec("SPEC §3", style="rst") == ":ref:`SPEC §3 <spec-3>`"
    assert spec_items.link_spec("SPEC §42") == "SPEC §42"  # not an item: left alone
    with pytest.raises(ValueError, match="style"):
        spec_items.link_spec("x", style="html")


def test_every_spec_item_the_book_cites_has_a_section():
    page = BOOK / "interpretations.ipynb"
    labels = set(re.findall(r"\(spec-(\d+)\)=", "".join(_source(c) for c in _cells(page))))
    cited = set()
    for path in [*NOTEBOOKS, *BOOK.glob("*.md")]:
        cited |= set(re.findall(r"<spec-(\d+)>", path.read_text()))
    assert cited and cited <= labels
    assert labels == {str(n) for n in spec_items.SECTIONS}


def test_skill_displacement_is_that_of_the_acquired_skills():
    import numpy as np

    from skillpaper import prepare_trial
    from skillpaper.analysis import stress

    cfg = PaperConfig()
    moves = np.array([(0, 1), (1, 0), (0, -1), (-1, 0)])  # UP, RIGHT, DOWN, LEFT
    for sk in prepare_trial(cfg, seed=0, trial=0).skills:
        assert tuple(moves[sk.actions].sum(axis=0)) == stress.skill_displacement(cfg)
    assert stress.goal_angle(cfg, (1, 1), (15, 15)) == pytest.approx(0.0, abs=1e-6)
    assert stress.goal_angle(cfg, (1, 1), (15, 1)) == pytest.approx(45.0)
    assert stress.goal_angle(cfg, (15, 15), (1, 1)) == pytest.approx(180.0)
    with pytest.raises(ValueError, match="same cell"):
        stress.goal_angle(cfg, (3, 3), (3, 3))
    with pytest.raises(ValueError, match="skill_source"):
        stress.skill_displacement(cfg.replace(skill_source="random"))


def test_a_run_with_macro_actions_is_read_back_from_the_cache(tmp_path):
    """The cache keeps the stress tests' runs of four learners (read back, not recomputed)."""
    import warnings

    from skillpaper.runs.cache import cached_protocol

    kw = dict(methods=("q_learning", "macro_actions"), scale="smoke", trials=2, experiments=1)
    first = cached_protocol(directory=tmp_path, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = cached_protocol(directory=tmp_path, **kw)
    assert again.methods == first.methods and (again.steps == first.steps).all()


def test_a_number_pasted_from_another_page_is_glued_there():
    """A page quotes another page's number by pasting it (``{glue:text}`page.ipynb::key:fmt```,
    the format spec required: the role splits it off first), never by gluing its own copy."""
    pasted = re.compile(r"\{glue(?::\w+)?\}`([a-z_]+)\.ipynb::(\w+)(:[^`]*)?`")
    found = 0
    for path in NOTEBOOKS:
        md = "\n".join(_source(c) for c in _cells(path) if c["cell_type"] == "markdown")
        for stem, key, spec in pasted.findall(md):
            found += 1
            assert spec, f"{path.name}: {stem}::{key} needs a format spec"
            glued = {c.args[0].value for c in _glue_calls(BOOK / f"{stem}.ipynb")
                     if c.args and isinstance(c.args[0], ast.Constant)}  # fmt: skip
            assert key in glued, f"{path.name} pastes {key}, which {stem} does not glue"
    assert found
