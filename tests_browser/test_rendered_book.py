"""Real-browser check of the rendered book (run after ``jupyter-book build``).

Opens every page of ``_build/html`` in headless Chromium (Debian's ``chromium``, driven by
Playwright with ``executable_path``) and asserts that every image loaded, no internal link is
broken, and no page shows a Python traceback or an error output cell. A screenshot of the
main-results page is saved under ``_build/`` as a CI artefact.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from urllib.parse import unquote, urldefrag, urlparse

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
ERROR_MARKERS = ("Traceback (most recent call last)", "Error Traceback")

pytestmark = pytest.mark.skipif(not HTML.is_dir(), reason="the book is not built (_build/html)")


def _pages() -> list[Path]:
    """Every page of the book (not Sphinx's search and index pages, nor static files)."""
    skip = {"search.html", "genindex.html", "py-modindex.html", "index.html"}
    return sorted(
        p
        for p in HTML.rglob("*.html")
        if p.name not in skip
        and not any(part.startswith("_") for part in p.relative_to(HTML).parts)
    )


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    if not Path(CHROMIUM).exists():
        pytest.fail(f"Chromium not found at {CHROMIUM}; install Debian's chromium package")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


def test_there_are_pages():
    names = {p.name for p in _pages()}
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]] + [
        c["file"] for part in toc.get("parts", [toc]) for c in part.get("chapters", [])
    ]
    for file in files:
        page = Path(file).name + ".html"
        assert page in names, f"{page} (from _toc.yml) missing from the built book"


@pytest.mark.parametrize("page", _pages() if HTML.is_dir() else [], ids=lambda p: p.stem)
def test_page(browser, page: Path):
    ctx = browser.new_context(viewport={"width": 1280, "height": 1600})
    tab = ctx.new_page()
    tab.goto(page.as_uri(), wait_until="load")
    # every image loaded
    images = tab.eval_on_selector_all(
        "img", "els => els.map(e => [e.getAttribute('src'), e.complete, e.naturalWidth])"
    )
    broken = [src for src, complete, width in images if not (complete and width > 0)]
    assert not broken, f"{page.name}: images that did not load: {broken}"
    # no internal link broken
    hrefs = tab.eval_on_selector_all("a[href]", "els => els.map(e => e.getAttribute('href'))")
    missing = []
    for href in hrefs:
        url = urlparse(href)
        if url.scheme or href.startswith(("#", "mailto:")):
            continue
        target = (page.parent / unquote(urldefrag(href).url)).resolve()
        if not target.exists():
            missing.append(href)
    assert not missing, f"{page.name}: broken internal links: {missing}"
    # formulas typeset (MathJax is served from _static, no network needed)
    if tab.locator(".math").count():
        tab.wait_for_selector("mjx-container", timeout=15000)
    text = tab.inner_text("body")
    assert "\\(" not in text and "\\[" not in text, f"{page.name} shows untypeset math"
    # no traceback or error output cell
    for marker in ERROR_MARKERS:
        assert marker not in text, f"{page.name} shows {marker!r}"
    errors = tab.eval_on_selector_all(
        ".output.error, .output.traceback, div.cell_output .output.stderr pre",
        "els => els.map(e => e.innerText.slice(0, 200))",
    )
    assert not [e for e in errors if "Error" in e], f"{page.name}: error outputs {errors}"
    if page.name == "main_results.html":
        tab.screenshot(path=str(HTML.parent / "main_results.png"), full_page=True)
    ctx.close()
