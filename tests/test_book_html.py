"""The book's HTML with Sphinx on every core (:mod:`skillpaper.book.book_html`) and the
``parallel_safe`` extension that makes Sphinx's parallel build possible (``book/_ext``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import jupyter_book.sphinx as jb_sphinx
import pytest
from sphinx.application import Sphinx

from skillpaper.book import book_html

ROOT = Path(__file__).resolve().parents[1]
EXT = ROOT / "book" / "_ext"

# a test extension: every process that reads a page appends its process id to pids.txt
RECORD_PIDS = """\
import os
from pathlib import Path


def _record(app, docname, source):
    with open(Path(app.srcdir) / "pids.txt", "a") as f:
        f.write(f"{os.getpid()}\\n")


def setup(app):
    app.connect("source-read", _record)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
"""


def _book(root: Path, pages: int = 7, parallel_safe: bool = True) -> Path:
    """A book of ``pages`` Markdown pages with the two extensions ``parallel_safe`` declares
    (jupyter-book loads ``sphinx_multitoc_numbering`` itself) and the pid recorder."""
    root.mkdir(parents=True, exist_ok=True)
    (root / "record_pids.py").write_text(RECORD_PIDS)
    local = {"record_pids": str(root)} | ({"parallel_safe": str(EXT)} if parallel_safe else {})
    lines = "".join(f"    {name}: {path}\n" for name, path in local.items())
    (root / "_config.yml").write_text(
        "title: t\nonly_build_toc_files: true\nexecute:\n  execute_notebooks: 'off'\n"
        "latex:\n  use_jupyterbook_latex: false\nsphinx:\n  extra_extensions:\n    - sphinx-mathjax-offline\n"
        f"  local_extensions:\n{lines}"
    )
    names = [f"page{i}" for i in range(pages)]
    for name in names:
        (root / f"{name}.md").write_text(f"# {name}\n\nText of {name}, with $x^2$.\n")
    chapters = "".join(f"  - file: {n}\n" for n in names[1:])
    (root / "_toc.yml").write_text(f"format: jb-book\nroot: {names[0]}\nchapters:\n{chapters}")
    return root


def _app(tmp_path: Path, extensions: list[str]) -> Sphinx:
    src = tmp_path / "src"
    src.mkdir(parents=True)
    (src / "index.rst").write_text("Title\n=====\n")
    sys.path.insert(0, str(EXT))
    try:
        return Sphinx(str(src), None, str(tmp_path / "out"), str(tmp_path / "doctrees"), "html",
                      confoverrides={"extensions": extensions}, status=None, warning=None,
                      parallel=2)  # fmt: skip
    finally:
        sys.path.remove(str(EXT))


def test_the_two_declared_extensions_keep_sphinx_serial_without_the_declaration(tmp_path):
    declared = ["sphinx_multitoc_numbering", "sphinx-mathjax-offline"]
    for name in declared:
        app = _app(tmp_path / name, [name])
        assert not app.is_parallel_allowed("read"), name  # why parallel_safe exists
    app = _app(tmp_path / "declared", [*declared, "parallel_safe"])
    assert app.is_parallel_allowed("read") and app.is_parallel_allowed("write")


def test_build_is_jupyter_books_build_with_sphinx_jobs(tmp_path, monkeypatch):
    book = _book(tmp_path / "book", pages=2)
    calls = []

    def record(sourcedir, outputdir, **kwargs):
        calls.append((Path(sourcedir), kwargs))
        return 0

    monkeypatch.setattr(jb_sphinx, "build_sphinx", record)
    assert book_html.build(book, workers=3) == 0
    (source, kwargs), = calls  # fmt: skip
    assert source == book.resolve() and kwargs["jobs"] == 3
    assert kwargs["warningiserror"] and kwargs["keep_going"]
    assert jb_sphinx.build_sphinx is record  # put back as it was found
    monkeypatch.setattr(jb_sphinx, "build_sphinx", lambda *a, **k: 2)  # a failed build
    assert book_html.build(book, workers=1) == 2


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_build_refuses_a_number_of_workers_that_is_not_a_positive_integer(tmp_path, workers):
    with pytest.raises(ValueError, match="workers=.*positive integer"):
        book_html.build(tmp_path, workers=workers)


def test_main_refuses_fewer_than_one_worker(capsys):
    with pytest.raises(SystemExit) as exit_:
        book_html.main(["--workers", "0"])
    assert exit_.value.code == 2 and "--workers 0: must be >= 1" in capsys.readouterr().err


def test_a_book_is_read_in_parallel_and_passes_the_warning_check(tmp_path):
    """The whole path, in a process of its own as ``make book`` runs it: seven pages read by
    more than one process, and no warning (the fall-back to one process would be one)."""
    book = _book(tmp_path / "book")
    proc = subprocess.run(
        [sys.executable, "-m", "skillpaper.book.book_html", "--root", str(book), "--workers", "2"],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert len(set((book / "pids.txt").read_text().split())) >= 2
    assert "page6" in (book / "_build" / "html" / "page6.html").read_text()
