"""The book's Sphinx hook that packs the source archive and the executed notebooks
(book/_ext/source_downloads.py), driven with stand-ins for Sphinx's app and environment."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path
from types import SimpleNamespace

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import source_downloads as hook  # noqa: E402

needs_git = pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")


class Env:
    def __init__(self, srcdir: Path, docs: dict[str, str]):
        self.srcdir = srcdir
        self.found_docs = set(docs)
        self._suffix = docs

    def doc2path(self, docname):
        return str(self.srcdir / f"{docname}{self._suffix[docname]}")


def _app(tmp_path: Path, srcdir: Path):
    return SimpleNamespace(
        srcdir=str(srcdir),
        outdir=str(tmp_path / "_build" / "html"),
        builder=SimpleNamespace(format="html"),
    )


def _notebook(name: str):
    """A small executed notebook: one printed output and one glued value (display=False)."""
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell(f"print({name!r})")
    cell.outputs = [
        nbformat.v4.new_output("stream", name="stdout", text=f"{name}\n"),
        nbformat.v4.new_output(
            "display_data",
            data={"application/papermill.record/text/plain": "42"},
            metadata={"scrapbook": {"name": "x", "mime_prefix": "application/papermill.record/"}},
        ),
    ]
    nb.cells = [cell]
    return nb


def test_notebooks_archive_holds_every_executed_chapter(tmp_path):
    src = tmp_path / "src"
    executed = tmp_path / "_build" / "jupyter_execute" / "book"
    executed.mkdir(parents=True)
    for name in ("intro", "data", "stale"):  # stale: not a chapter of this build
        nbformat.write(_notebook(name), executed / f"{name}.ipynb")
    app = _app(tmp_path, src)
    env = Env(src, {"book/intro": ".ipynb", "book/data": ".ipynb", "book/api": ".md"})
    hook._pack_notebooks(app, env)
    with zipfile.ZipFile(src / hook.DOWNLOADS / hook.NOTEBOOKS_ARCHIVE) as zf:
        assert sorted(zf.namelist()) == ["book/data.ipynb", "book/intro.ipynb"]
        nb = nbformat.reads(zf.read("book/intro.ipynb").decode(), as_version=4)
    stream, glued = nb.cells[0].outputs
    assert stream.text == "intro\n"
    assert glued.data == {"text/plain": "42"}  # shown by any notebook viewer


def test_a_chapter_without_its_executed_notebook_is_a_warning(tmp_path, monkeypatch):
    src = tmp_path / "src"
    (tmp_path / "_build" / "jupyter_execute").mkdir(parents=True)
    warnings = []
    monkeypatch.setattr(hook.logger, "warning", warnings.append)  # an error under -W
    hook._pack_notebooks(_app(tmp_path, src), Env(src, {"book/intro": ".ipynb"}))
    assert len(warnings) == 1 and "book/intro" in warnings[0]


@needs_git
def test_source_archive_at_build_start(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    (src / "pyproject.toml").write_text("")
    git = ["git", "-C", str(src), "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], check=True)
    subprocess.run([*git, "add", "."], check=True)
    subprocess.run([*git, "commit", "-qm", "x"], check=True)
    hook._pack_source(_app(tmp_path, src))
    downloads = src / hook.DOWNLOADS
    with tarfile.open(downloads / hook.SOURCE_ARCHIVE) as tar:
        assert "skillpaper/pyproject.toml" in tar.getnames()
        assert "skillpaper/SOURCE.json" in tar.getnames()
    # the notebooks' link resolves from the start (an empty archive until env-updated)
    with zipfile.ZipFile(downloads / hook.NOTEBOOKS_ARCHIVE) as zf:
        assert zf.namelist() == []
