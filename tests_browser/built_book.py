"""What the checks of the built book share: where the HTML is, its pages, and headless
Chromium (Debian's ``chromium``, driven by Playwright with ``executable_path``)."""

from __future__ import annotations

import os
import re
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
HTML = Path(os.environ.get("SKILLPAPER_HTML", ROOT / "_build" / "html"))
CHROMIUM = os.environ.get("SKILLPAPER_CHROMIUM", shutil.which("chromium") or "/usr/bin/chromium")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
#: Every test module of the built book is skipped, saying why, when the book is not built.
needs_the_book = pytest.mark.skipif(not HTML.is_dir(), reason="the book is not built (_build/html)")


def book_pages() -> list[Path]:
    """Every page of the book (not Sphinx's search and index pages, nor static files)."""
    if not HTML.is_dir():
        return []
    skip = {"search.html", "genindex.html", "py-modindex.html", "index.html"}
    return sorted(
        p
        for p in HTML.rglob("*.html")
        if p.name not in skip
        and not any(part.startswith("_") for part in p.relative_to(HTML).parts)
    )


@contextmanager
def chromium(missing: str = "fail") -> Iterator:
    """A headless Chromium browser; without the executable the test fails (``missing=
    "fail"``) or is skipped (``"skip"``), naming the path it looked for."""
    from playwright.sync_api import sync_playwright

    if not Path(CHROMIUM).exists():
        if missing == "skip":
            pytest.skip(f"Chromium not found at {CHROMIUM}")
        pytest.fail(f"Chromium not found at {CHROMIUM}; install Debian's chromium package")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        try:
            yield browser
        finally:
            browser.close()


def open_page(browser, page: Path, width: int, height: int = 900):
    """``(context, tab)``: a tab showing ``page`` at ``width`` px, its formulas typeset."""
    ctx = browser.new_context(viewport={"width": width, "height": height})
    tab = ctx.new_page()
    tab.goto(page.as_uri(), wait_until="load")
    if tab.locator(".math").count():
        tab.wait_for_selector("mjx-container", timeout=15000)
    tab.wait_for_timeout(300)  # MathJax lays out the last formulas
    return ctx, tab


def svg_min_text(path: Path) -> tuple[float, float] | None:
    """(smallest font size, viewBox width) of an SVG written by matplotlib with text kept as
    text; sizes that are 0.7 of another size (mathtext's sub- and superscripts) are left out.
    ``None`` when the SVG has no text elements with a size."""
    svg = path.read_text()
    box = re.search(r'viewBox="[-\d.]+ [-\d.]+ ([\d.]+)', svg)
    sizes = {float(x) for x in re.findall(r"font-size: ?([\d.]+)px", svg)}
    base = {a for a in sizes if not any(abs(a - 0.7 * b) < 0.05 for b in sizes)}
    if not box or not base:
        return None
    return min(base), float(box.group(1))


# A value as Python or numpy prints it: a number, a quoted string, True/False/None or nan.
_LITERAL = r"""(?:[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|'[^']*'|"[^"]*"|True|False|None|nan)"""
#: What a table cell must not read, each with its name: Python's booleans, and the reprs of a
#: list, tuple, dict or numpy array/scalar. Python separates items with ", " (the book writes
#: a cell as "(15,1)"); a lone "[1]" (a citation label) or "[choice]" is not a repr.
RAW_VALUES = {
    "a Python boolean": re.compile(r"^(?:True|False|true|false)$"),
    "a numpy repr": re.compile(
        r"\barray\(|\bnp\.\w+\(|dtype=|\[\s*[-+]?\d+\.\d*(?:\s+[-+]?\d+\.?\d*)+\s*\]"
    ),
    "a Python list": re.compile(rf"\[\s*{_LITERAL}(?:, {_LITERAL})+,?\s*\]"),
    "a Python tuple": re.compile(rf"\(\s*{_LITERAL}(?:, {_LITERAL})+,?\s*\)|\({_LITERAL},\)"),
    "a Python dict": re.compile(rf"\{{\s*{_LITERAL}: "),
}


def raw_value(text: str) -> str | None:
    """What raw value the table cell ``text`` shows ("a Python boolean", "a Python list", ...,
    keys of :data:`RAW_VALUES`), or ``None`` when it reads as words and numbers."""
    text = " ".join(text.split())
    return next((kind for kind, pat in RAW_VALUES.items() if pat.search(text)), None)
