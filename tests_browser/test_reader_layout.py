"""The page as a reader sees it (run after ``jupyter-book build``; needs Debian's chromium).

Every page of ``_build/html`` is measured once at a phone width (390 px) and once at a desktop
width (1280 px) in headless Chromium, and each measurement is its own test:

- at 390 px no figure is wider than its container, and the smallest text of every SVG figure
  (sub- and superscripts aside) is shown at >= 8 px;
- at 1280 px no table is wider than the box it is shown in: it fits the column, or it takes
  the page's full width and fits there (nothing hides behind a scroll edge);
- no page shows stdout or a bare value printed by a cell (stream and text/plain outputs);
- no table cell reads "nan", "NaN", "None", "<NA>" or "NaT";
- no table cell (collapsed dropdowns included) reads True/False or shows a Python list,
  tuple or dict or a numpy repr (``[0, 0, 0]``, ``(3, 3)``, ``array([...])``;
  :func:`built_book.raw_value`), text set as code aside (a config value such as ``True`` on
  the Interpretations page);
- no table header is snake_case (``prepare_ms``, ``q_learning``) unless it is set as code;
- page heights at 1280 px: the introduction < 8,000 px, an API page < 20,000 px, every other
  page <= 10,000 px;
- at most 3 "Show code" toggles per page;
- one "Rerun" box in the whole book, on the Data page; other pages link to it.

Pages still failing a check are listed in :data:`KNOWN`, with the reason measured on the
paper-scale build; they are expected failures, reported as such in every run (an entry whose
page starts passing shows as XPASS, the signal to remove it; not strict, because a few
measurements, such as page heights, differ between the smoke and the paper scale). Nothing
is skipped silently.
"""

from __future__ import annotations

import re
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from built_book import (
    HTML,
    book_pages,
    chromium,
    needs_the_book,
    open_page,
    raw_value,
    svg_min_text,
)

DESKTOP, PHONE = 1280, 390
#: Smallest figure text on a phone, px.
MIN_PHONE_TEXT = 8.0
#: Page height budgets at 1280 px (the intro's is a strict "under").
INTRO_HEIGHT, CHAPTER_HEIGHT, API_HEIGHT = 8000, 10000, 20000
MAX_TOGGLES = 3
MISSING = {"nan", "NaN", "None", "<NA>", "NaT", "none"}
SNAKE = re.compile(r"(?<![\w.])[A-Za-z][A-Za-z0-9]*_[A-Za-z0-9_]*[A-Za-z0-9](?![\w.])")

pytestmark = needs_the_book

#: (check, page stem) -> why the page still fails it (measured on a smoke build after the
#: pages branch; heights at smoke roughly match paper scale).
KNOWN: dict[tuple[str, str], str] = {
}  # fmt: skip


PAGES = book_pages()


def _id(page: Path) -> str:
    return page.relative_to(HTML).with_suffix("").as_posix().removeprefix("book/")


def _cases(check: str):
    """One case per page, the known failures marked as strict expected failures."""
    out = []
    for page in PAGES:
        reason = KNOWN.get((check, _id(page)))
        marks = [pytest.mark.xfail(reason=reason, strict=False)] if reason else []
        out.append(pytest.param(page, id=_id(page), marks=marks))
    return out


# JavaScript run in the page ------------------------------------------------------------
_MEASURE = r"""() => {
  const vis = e => e.checkVisibility();
  const article = document.querySelector('article') || document.body;
  const scrolls = e => ['auto', 'scroll', 'hidden'].includes(getComputedStyle(e).overflowX);
  const figures = [...article.querySelectorAll('img')].filter(vis).map(img => {
    const box = img.parentElement.getBoundingClientRect();
    const r = img.getBoundingClientRect();
    return {src: img.getAttribute('src'), width: r.width, right: r.right,
            container: box.width, containerRight: box.right};
  });
  const tables = [...article.querySelectorAll('table')].filter(vis).map(t => {
    let box = t.parentElement;
    while (box && box !== document.body && !scrolls(box)) box = box.parentElement;
    box = box && box !== document.body ? box : t.parentElement;
    const full = !!t.closest('.sp-full-width, .full-width, .tag_full-width, .tag_full_width');
    return {head: t.innerText.replace(/\s+/g, ' ').slice(0, 50), width: t.scrollWidth,
            box: box.clientWidth, full: full};
  });
  const outputs = [...article.querySelectorAll(
      'div.cell_output .output.stream, div.cell_output .output.text_plain, ' +
      'div.cell_output .output.stderr')]
    .filter(vis).map(e => e.innerText.trim().slice(0, 80)).filter(t => t);
  const cells = [...article.querySelectorAll('td, th')].filter(vis)
    .map(e => e.innerText.trim());
  const plain = e => {  // a cell's text without the text set as code
    const c = e.cloneNode(true);
    c.querySelectorAll('code').forEach(x => x.remove());
    return c.textContent.replace(/\s+/g, ' ').trim();
  };
  // every cell, those of a collapsed dropdown too: a reader opens it
  const values = [...article.querySelectorAll('td, th')].map(plain);
  const headers = [...article.querySelectorAll('th')].filter(vis)
    .filter(e => !e.querySelector('code'))
    .map(e => e.innerText.trim());
  const toggles = article.querySelectorAll(
    'div.cell.tag_hide-input, div.cell.tag_hide-cell, div.cell.tag_hide-output').length;
  const reruns = [...article.querySelectorAll('div.admonition p.admonition-title')]
    .filter(e => /^Rerun/.test(e.innerText.trim())).length;
  return {figures, tables, outputs, cells, values, headers, toggles, reruns,
          height: document.documentElement.scrollHeight};
}"""


@pytest.fixture(scope="module")
def measure():
    """``measure(page, width)``: the page's measurements at ``width``, each taken once."""
    done: dict = {}
    with chromium() as browser:

        def get(page: Path, width: int) -> dict:
            if (page, width) not in done:
                ctx, tab = open_page(browser, page, width)
                done[page, width] = tab.evaluate(_MEASURE)
                ctx.close()
            return done[page, width]

        yield get


@pytest.mark.parametrize("page", _cases("phone figures"))
def test_phone_figures_fit_and_are_legible(measure, page: Path):
    m = measure(page, PHONE)
    wide = [f"{f['src']}: {f['width']:.0f} px in {f['container']:.0f} px"
            for f in m["figures"]
            if f["width"] > f["container"] + 1 or f["right"] > PHONE + 1]  # fmt: skip
    assert not wide, f"figures wider than their container at {PHONE} px: {wide}"
    tiny = []
    for f in m["figures"]:
        path = page.parent / unquote(urlparse(f["src"]).path)
        text = svg_min_text(path) if path.suffix == ".svg" and path.exists() else None
        if text and text[0] * f["width"] / text[1] < MIN_PHONE_TEXT:
            tiny.append(f"{f['src']}: {text[0] * f['width'] / text[1]:.1f} px")
    assert not tiny, f"figure text below {MIN_PHONE_TEXT} px at {PHONE} px: {tiny}"


@pytest.mark.parametrize("page", _cases("desktop tables"))
def test_desktop_tables_show_every_column(measure, page: Path):
    m = measure(page, DESKTOP)
    hidden = [f"{t['head']!r}: {t['width']} px in a {t['box']} px box"
              + (" (full width)" if t["full"] else "")
              for t in m["tables"] if t["width"] > t["box"] + 1]  # fmt: skip
    assert not hidden, f"tables hiding columns behind a scroll edge at {DESKTOP} px: {hidden}"


@pytest.mark.parametrize("page", _cases("stdout"))
def test_no_stdout(measure, page: Path):
    out = measure(page, DESKTOP)["outputs"]
    assert not out, f"printed output on the page: {out[:5]}"


@pytest.mark.parametrize("page", _cases("missing values"))
def test_no_missing_value_cells(measure, page: Path):
    bad = [c for c in measure(page, DESKTOP)["cells"] if c in MISSING]
    assert not bad, f"{len(bad)} table cells read {sorted(set(bad))}"


@pytest.mark.parametrize("page", _cases("raw values"))
def test_no_raw_python_values_in_tables(measure, page: Path):
    bad = [f"{c[:60]!r} ({kind})" for c in measure(page, DESKTOP)["values"]
           if (kind := raw_value(c))]  # fmt: skip
    assert not bad, f"{len(bad)} table cells show raw Python values: {bad[:8]}"


@pytest.mark.parametrize("page", _cases("snake_case headers"))
def test_no_snake_case_headers(measure, page: Path):
    bad = [h for h in measure(page, DESKTOP)["headers"] if SNAKE.search(h)]
    assert not bad, f"snake_case table headers: {bad[:8]}"


def _budget(page: Path) -> tuple[int, bool]:
    """(budget in px, strict) of a page's height at 1280 px."""
    if page.stem == "intro":
        return INTRO_HEIGHT, True
    if "api" in page.relative_to(HTML).parts[:-1]:  # a module's page, book/api/<layer>/...
        return API_HEIGHT, True
    return CHAPTER_HEIGHT, False


@pytest.mark.parametrize("page", _cases("height"))
def test_page_height_within_budget(measure, page: Path):
    height = measure(page, DESKTOP)["height"]
    budget, strict = _budget(page)
    ok = height < budget if strict else height <= budget
    assert ok, f"{height} px tall at {DESKTOP} px, budget {budget} px"


@pytest.mark.parametrize("page", _cases("toggles"))
def test_at_most_three_show_code_toggles(measure, page: Path):
    n = measure(page, DESKTOP)["toggles"]
    assert n <= MAX_TOGGLES, f'{n} "Show code" toggles (at most {MAX_TOGGLES})'


@pytest.mark.parametrize("page", _cases("rerun box"))
def test_rerun_box_only_on_the_data_page(measure, page: Path):
    n = measure(page, DESKTOP)["reruns"]
    expected = 1 if page.stem == "data" and page.parent.name == "book" else 0
    assert n == expected, f'{n} "Rerun" boxes (the Data page has the one box; others link to it)'
