"""Declare parallel-safe the two extensions of the book that do not say whether they are.

Sphinx reads and writes the pages on every core (``skillpaper.book.book_html`` passes it the
number of cores) only if every loaded extension declares itself safe for it; an extension
that returns no declaration from its ``setup`` is assumed unsafe, and Sphinx then warns and
falls back to one process (a warning that fails the book's ``-W`` build). Two of the book's
extensions return nothing. Their code, read at the versions of ``uv.lock``, keeps no state
per document:

- ``sphinx_multitoc_numbering`` (loaded by Jupyter Book v1 in every book) replaces the method
  that numbers the sections of the table of contents, which Sphinx calls in the main
  process once every page is read, and logs a line when the builder starts;
- ``sphinx-mathjax-offline`` sets ``mathjax_path`` and copies MathJax into ``_static`` when
  the build finishes, in the main process.

This extension loads both first and records the declaration their ``setup`` leaves out. An
extension added later that declares nothing still makes Sphinx fall back, which fails
``make book``. ``tests/test_book_html.py`` checks that each of the two alone keeps Sphinx in
one process and that with this extension a small book is read by more than one.
"""

from __future__ import annotations

#: The extensions declared here: each was read and keeps no state per document.
DECLARED = ("sphinx_multitoc_numbering", "sphinx-mathjax-offline")


def setup(app):
    for name in DECLARED:
        app.setup_extension(name)
        extension = app.extensions[name]
        extension.parallel_read_safe = True
        extension.parallel_write_safe = True
    return {"parallel_read_safe": True, "parallel_write_safe": True}
