"""The numbers and tables of the Data chapter: the exported files of the main-results run,
their provenance record and the citation (the chapter only shows and glues them)."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

from skillpaper.book.presentation import METHOD_LABELS

__all__ = ["PROVENANCE_MEANING", "file_numbers", "mean_steps", "mean_numbers",
           "mean_steps_shown", "provenance_numbers", "provenance_table",
           "citation_markdown"]  # fmt: skip

#: What each field of a provenance record means, for the reader.
PROVENANCE_MEANING = {
    "package": "the package",
    "version": "its version",
    "recorded": "who made the record (run: the run itself)",
    "source": "a git checkout, or the unpacked source archive",
    "git_commit": "the commit of that source",
    "git_dirty": "whether the tree differed from the commit",
    "lock_sha256": "SHA-256 of uv.lock, which fixes every version",
    "python": "Python version",
    "numpy": "numpy version",
    "numba": "numba version (compiles the engine)",
    "cpu": "the processor",
    "platform": "the operating system",
    "config_sha256": "hash of every setting of the run",
    "seed": "the master seed",
    "created_utc": "when the record was made",
}
_DIRTY = {True: "with changes not committed", False: "with no changes", None: "(changes unknown)"}


def file_numbers(results, paths: dict) -> dict:
    """Each exported file's size in MB (``<kind>_mb``), the rows of the per-episode file and
    of the per-episode means over experiments."""
    out = {f"{kind}_mb": path.stat().st_size / 1e6 for kind, path in paths.items()}
    n_rows = results.steps.size
    out.update(n_rows=n_rows, n_mean_rows=n_rows // results.experiments)
    return out


def mean_steps(csv_path) -> pd.Series:
    """Mean steps per episode of each method, read back from the exported CSV."""
    means = pd.read_csv(csv_path, comment="#")  # provenance lines first
    return means.groupby("method", sort=False)["steps"].mean()


def mean_numbers(per_method: pd.Series) -> dict:
    """``mean_steps_<method>`` for each method of :func:`mean_steps`."""
    return {f"mean_steps_{m}": float(v) for m, v in per_method.items()}


def mean_steps_shown(per_method: pd.Series) -> pd.DataFrame:
    """:func:`mean_steps` as a table with the methods' names."""
    shown = per_method.rename(index=METHOD_LABELS).rename_axis("method")
    return shown.rename("mean steps per episode").reset_index()


def provenance_numbers(record: dict) -> dict:
    """The record's version, commit (12 digits, as code), whether the tree had changes, and
    the lock's hash (16 digits, as code); the last three as Markdown text."""
    return {
        "prov_version": record["version"],
        "prov_commit": f"`{(record['git_commit'] or 'unknown')[:12]}`",
        "prov_dirty": _DIRTY[record["git_dirty"]],
        "prov_lock": f"`{(record['lock_sha256'] or 'none')[:16]}`",
    }


def _shown(key, value) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):  # git_dirty: a word, never Python's True/False
        return "yes" if value else "no"
    if key == "lock_sha256":
        return f"{value[:16]}…"  # the first 16 of 64 hex digits
    return str(value)


def provenance_table(record: dict) -> pd.DataFrame:
    """One row per field of the record: its meaning and its value ("—" when unknown)."""
    return (
        pd.DataFrame(
            {
                "meaning": {k: PROVENANCE_MEANING.get(k, "") for k in record},
                "value": {k: _shown(k, v) for k, v in record.items()},
            }
        )
        .rename_axis("field")
        .reset_index()
    )


def citation_markdown(root) -> str:
    """BibTeX for the companion (from ``CITATION.cff``) and the paper (from
    ``references.bib``), as a Markdown code block."""
    import yaml

    root = Path(root)
    cff = yaml.safe_load((root / "CITATION.cff").read_text())
    authors = " and ".join("{" + a["name"] + "}" if "name" in a  # a group: one braced name
                           else f"{a['family-names']}, {a['given-names']}" for a in cff["authors"])  # fmt: skip
    fields = {"author": "{" + authors + "}", "title": "{" + cff["title"] + "}",
              "version": "{" + str(cff["version"]) + "}", "license": "{" + cff["license"] + "}"}  # fmt: skip
    width = max(map(len, fields))
    companion = "@software{skillpaper,\n" + ",\n".join(
        f"  {k.ljust(width)} = {v}" for k, v in fields.items()) + "\n}"  # fmt: skip
    bib = (root / "references.bib").read_text()
    paper = re.search(r"@misc\{masuyama_selective,.*?\n\}", bib, re.S).group(0)
    return f"```bibtex\n{companion}\n\n{paper}\n```"
