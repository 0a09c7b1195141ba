"""``python -m skillpaper.book.book_html``: the book's HTML, with Sphinx on every core.

``make book`` computes the book's runs (:mod:`skillpaper.book.book_runs`), executes the
notebooks into jupyter-book's cache (:mod:`skillpaper.book.book_execute`), and then builds the
HTML with this module. It runs exactly ``jupyter-book build ROOT -W --keep-going``, except that
Sphinx reads and writes the pages in ``workers`` processes. Jupyter Book v1's command line has
no option for that; its Python entry point :func:`jupyter_book.sphinx.build_sphinx`, which the
command calls, takes it as ``jobs``.

Sphinx runs in parallel only if every extension declares itself safe for it; otherwise it
warns and uses one process, and under ``-W`` that warning fails the build. The book's
``parallel_safe`` extension (``book/_ext``) records the declaration for the two extensions
that leave it out. The pages are the same whatever the number of workers, except where a page
is executed by Sphinx itself (the Data page), whose table identifiers are drawn at random by
pandas on every build.
"""

from __future__ import annotations

import argparse
import functools
import os
from collections.abc import Sequence
from pathlib import Path

__all__ = ["jupyter_book_args", "build", "main"]


def jupyter_book_args(root: str | os.PathLike = ".") -> list[str]:
    """The arguments of ``jupyter-book`` for the book at ``root``: a build that fails on any
    warning, after reporting all of them."""
    return ["build", str(Path(root)), "-W", "--keep-going"]


def build(root: str | os.PathLike = ".", workers: int | None = None) -> int:
    """Build the book at ``root`` with Sphinx in ``workers`` processes (default: the number
    of cores), as ``jupyter-book build ROOT -W --keep-going`` does in one; the exit status.

    ``workers`` must be a positive integer; ``1`` is jupyter-book's own build."""
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r}: must be a positive integer")
    import jupyter_book.sphinx as jb_sphinx
    from jupyter_book.cli.main import main as jupyter_book

    original = jb_sphinx.build_sphinx
    # jupyter-book's build command imports build_sphinx from its module when it runs
    jb_sphinx.build_sphinx = functools.partial(original, jobs=workers)
    try:
        jupyter_book.main(args=jupyter_book_args(root), prog_name="jupyter-book")
    except SystemExit as done:
        code = done.code
        return code if isinstance(code, int) else (0 if code is None else 1)
    finally:
        jb_sphinx.build_sphinx = original
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m skillpaper.book.book_html",
        description="Build the book's HTML (jupyter-book build ROOT -W --keep-going) with "
        "Sphinx in parallel processes.",
    )
    parser.add_argument("--workers", type=int, default=None, help="processes (default: cores)")
    parser.add_argument("--root", default=".", help="the book's folder (default: .)")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers {args.workers}: must be >= 1")
    return build(args.root, args.workers)


if __name__ == "__main__":
    raise SystemExit(main())
