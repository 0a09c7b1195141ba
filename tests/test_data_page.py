"""The numbers and tables of the Data chapter (skillpaper.book.verdicts.data_page), from constructed
records and files."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace as NS

import numpy as np

from skillpaper.book.verdicts import data_page as D


def _record(**kw):
    return {"version": "1.0", "git_commit": "0123456789abcdef", "git_dirty": False,
            "lock_sha256": "f" * 64, **kw}  # fmt: skip


def test_provenance_numbers_say_every_state_of_the_tree():
    n = D.provenance_numbers(_record())
    assert n == {"prov_version": "1.0", "prov_commit": "`0123456789ab`",
                 "prov_dirty": "with no changes", "prov_lock": "`" + "f" * 16 + "`"}  # fmt: skip
    assert (
        D.provenance_numbers(_record(git_dirty=True))["prov_dirty"] == "with changes not committed"
    )
    unknown = D.provenance_numbers(_record(git_dirty=None, git_commit=None, lock_sha256=None))
    assert unknown["prov_dirty"] == "(changes unknown)"
    assert (unknown["prov_commit"], unknown["prov_lock"]) == ("`unknown`", "`none`")


def test_provenance_table_shows_unknowns_and_a_short_lock():
    table = D.provenance_table(_record(git_commit=None, extra=3)).set_index("field")
    assert table.loc["git_commit", "value"] == "—" and table.loc["extra", "meaning"] == ""
    assert table.loc["lock_sha256", "value"] == "f" * 16 + "…"
    assert table.loc["version", "meaning"] == D.PROVENANCE_MEANING["version"]


def test_file_and_mean_numbers(tmp_path):
    csv = tmp_path / "m.csv"
    csv.write_text("# provenance\nmethod,steps\nq_learning,10\nq_learning,20\nproposed,4\n")
    results = NS(steps=np.zeros((3, 2, 4, 5)), experiments=2)
    n = D.file_numbers(results, {"csv": csv})
    assert n == {"csv_mb": csv.stat().st_size / 1e6, "n_rows": 120, "n_mean_rows": 60}
    per = D.mean_steps(csv)
    assert D.mean_numbers(per) == {"mean_steps_q_learning": 15.0, "mean_steps_proposed": 4.0}
    assert list(D.mean_steps_shown(per)["mean steps per episode"]) == [15.0, 4.0]


def test_citation_names_the_companion_and_the_paper():
    md = D.citation_markdown(Path(__file__).resolve().parent.parent)
    assert md.startswith("```bibtex\n@software{skillpaper,") and "@misc{masuyama_selective," in md


def test_provenance_table_says_yes_or_no_for_a_flag():
    table = D.provenance_table(_record(git_dirty=False)).set_index("field")
    assert table.loc["git_dirty", "value"] == "no"
    table = D.provenance_table(_record(git_dirty=True)).set_index("field")
    assert table.loc["git_dirty", "value"] == "yes"
