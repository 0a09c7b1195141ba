"""Sphinx extension: render skillpaper's plain-text docstring style as valid reStructuredText.

The package's docstrings use titled sections ("Parameters", "Attributes", "Reward", ...) whose
bodies are ``name: text`` items with hanging indents, plain-text equations with ``|x|`` and
lists that follow a paragraph directly. Read as RST, these give "Unexpected indentation" and
"Undefined substitution" errors. This hook, run on every autodoc docstring, rewrites them:

- an indented block after a blank line that follows a paragraph ending in ``,`` or ``:``
  (the plain-text equations) becomes a literal block;
- ``|`` outside inline literals is escaped (no substitution references);
- a line indented deeper than a non-blank, non-heading previous line is joined to it
  (hanging indent);
- a paragraph line ending in ``:`` gets a blank line after it (its indented block follows);
- a blank line is inserted wherever the indentation decreases and before a bullet that
  follows a paragraph;
- ``name: text`` items in a section body become bullets, so each item is its own line;
- "SPEC §n" outside literals becomes a link to item n of the book's interpretations page
  (label ``spec-<n>``), since the reader never sees the specification itself.
"""

from __future__ import annotations

import re

_ITEM = re.compile(
    r"^(\s+)((?:``[^`]+``|[A-Za-z_][\w.]*)(?:, (?:``[^`]+``|[A-Za-z_][\w.]*))*): (.+)$"
)


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def _escape_pipes(line: str) -> str:
    parts = line.split("``")
    for i in range(0, len(parts), 2):  # outside ``literals``
        parts[i] = re.sub(r"(?<!\\)\|", r"\\|", parts[i])
    return "``".join(parts)


def _is_heading(line: str) -> bool:
    text = line.strip()
    return len(text) < 60 and ": " not in text and not text.endswith((",", ";", ".", ":"))


def normalise(lines: list[str]) -> list[str]:
    out: list[str] = []
    literal = None  # indent of the paragraph that opened a literal block (``::``)
    for raw in lines:
        line = raw.rstrip()
        if literal is not None:
            if line and _indent(line) <= literal:
                literal = None
            else:
                out.append(line)
                continue
        if not line:
            out.append("")
            continue
        prev = out[-1] if out else ""
        last = next((x for x in reversed(out) if x), "")
        if not prev and last and _indent(line) > _indent(last) and last.endswith((",", ":")):
            if not last.endswith("::"):  # an equation block after "..., " or "...:"
                out.extend([" " * _indent(last) + "::", ""])
                literal = _indent(last)
                out.append(line)
                continue
        line = _escape_pipes(line)
        if prev:
            d, p = _indent(line), _indent(prev)
            if d > p:
                if prev.endswith(":") and not prev.endswith("::") and not _is_heading(prev):
                    out.append("")
                elif not _is_heading(prev) and not prev.endswith("::"):
                    out[-1] = f"{prev} {line.strip()}"
                    continue
            elif d < p:
                out.append("")
            elif line.lstrip().startswith("- ") and not prev.lstrip().startswith("- "):
                out.append("")
        out.append(line)
        if line.endswith("::"):
            literal = _indent(line)
    # section items -> bullets
    result: list[str] = []
    bullet = None  # indent of the bullets made from the items just above
    for i, line in enumerate(out):
        m = _ITEM.match(line)
        prev = result[-1] if result else ""
        if m and i > 0:
            is_body = prev == "" or _indent(prev) < len(m.group(1)) or bullet == len(m.group(1))
            if is_body:
                result.append(f"{m.group(1)}- {m.group(2)}: {m.group(3)}")
                bullet = len(m.group(1))
                continue
        if line and bullet is not None and _indent(line) == bullet:
            result[-1] = f"{prev} {line.strip()}"  # continuation of the item above
            continue
        bullet = None
        result.append(line)
    return result


_SPEC = re.compile(r"SPEC §(\d+)")


def link_spec(lines: list[str]) -> list[str]:
    """Turn "SPEC §n" into ``:ref:`SPEC §n <spec-n>``` outside ``literals`` (which may run
    over a line break) and literal blocks (the lines after one ending in ``::``, indented
    deeper than it)."""
    out, literal, inside = [], None, False
    for line in lines:
        if literal is not None:
            if line.strip() and _indent(line) <= literal:
                literal = None
            else:
                out.append(line)
                continue
        if not line.strip():
            inside = False
        parts = line.split("``")
        for i in range(1 if inside else 0, len(parts), 2):
            parts[i] = _SPEC.sub(
                lambda m: f":ref:`SPEC §{m.group(1)} <spec-{m.group(1)}>`", parts[i]
            )
        inside = inside != (len(parts) % 2 == 0)
        line = "``".join(parts)
        out.append(line)
        if line.rstrip().endswith("::"):
            literal = _indent(line)
    return out


def _process(app, what, name, obj, options, lines):
    lines[:] = link_spec(normalise(lines))


def setup(app):
    app.connect("autodoc-process-docstring", _process)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
