"""Provenance of runs and files, and the source archive of the book (skillpaper.runs.provenance)."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import tarfile

import numpy as np
import pytest

from skillpaper import PaperConfig, Results, run_protocol
from skillpaper.runs import provenance as prov
from skillpaper.runs.export import (
    read_provenance,
)

FIELDS = {
    "package", "version", "recorded", "source", "git_commit", "git_dirty", "lock_sha256",
    "python", "numpy", "numba", "cpu", "platform", "config_sha256", "seed", "created_utc",
}  # fmt: skip

needs_git = pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")


@pytest.fixture(scope="module")
def run():
    cfg = PaperConfig(episodes=6)
    return run_protocol(cfg, trials=2, experiments=1, seed=5, workers=1)


def test_a_run_records_its_provenance(run):
    record = run.meta["provenance"]
    assert set(record) == FIELDS
    assert record["recorded"] == "run" and record["seed"] == 5
    assert record["config_sha256"] == prov.config_hash(run.config)
    assert record["numpy"] == np.__version__
    import numba

    assert record["numba"] == numba.__version__
    assert record["lock_sha256"] == prov.lock_hash()


def test_config_hash_tells_configs_apart():
    a, b = PaperConfig(), PaperConfig(beta=0.0)
    assert prov.config_hash(a) == prov.config_hash(PaperConfig())
    assert prov.config_hash(a) != prov.config_hash(b)
    assert len(prov.config_hash(a)) == 16


def test_lock_hash_is_the_sha256_of_uv_lock():
    root = prov.repository_root()
    assert root is not None and (root / "uv.lock").is_file()
    assert prov.lock_hash() == hashlib.sha256((root / "uv.lock").read_bytes()).hexdigest()


def test_the_environment_is_the_locked_one():
    """``make venv`` installs exactly the lock: the packages that decide results agree."""
    rows = prov.locked_environment()
    assert [r["package"] for r in rows] == ["python", *prov.RESULT_PACKAGES]
    for row in rows[1:]:
        assert row["locked"] is not None, f"{row['package']} is not in uv.lock"
        assert row["installed"] == row["locked"], row


def test_save_and_load_keep_the_runs_record(run, tmp_path):
    back = Results.load(run.save(tmp_path / "r.npz"))
    assert back.meta["provenance"] == run.meta["provenance"]
    assert read_provenance(tmp_path / "r.npz") == run.meta["provenance"]


def test_results_without_a_record_get_one_at_save(run, tmp_path):
    bare = Results(**{**run.__dict__, "meta": {}})
    record = Results.load(bare.save(tmp_path / "bare.npz")).meta["provenance"]
    assert record["recorded"] == "save" and record["seed"] == run.seed
    assert record["config_sha256"] == prov.config_hash(run.config)


# --- the source: git checkout, archive, unpacked archive ---------------------------------
def _git(root, *args):
    subprocess.run(
        ["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args],
        check=True, capture_output=True,
    )  # fmt: skip


@pytest.fixture
def repo(tmp_path):
    root = tmp_path / "repo"
    (root / "pkg").mkdir(parents=True)
    (root / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    (root / "pkg" / "a.py").write_text("A = 1\n")
    (root / "run").write_text("#!/bin/sh\n")
    (root / "run").chmod(0o755)
    (root / "uv.lock").write_text("version = 1\n")
    _git(root, "init", "-q")
    _git(root, "add", ".")
    _git(root, "commit", "-qm", "first")
    return root


def _head(root):
    return subprocess.run(
        ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True
    ).stdout.strip()


@needs_git
def test_source_state_of_a_checkout(repo):
    assert prov.source_state(repo) == {
        "source": "git", "git_commit": _head(repo), "git_dirty": False,
    }  # fmt: skip
    (repo / "pkg" / "a.py").write_text("A = 2\n")
    assert prov.source_state(repo)["git_dirty"] is True
    _git(repo, "checkout", "-q", "--", ".")
    (repo / "pkg" / "new.py").write_text("")  # untracked
    assert prov.source_state(repo)["git_dirty"] is True


@needs_git
def test_a_folder_inside_another_checkout_is_not_that_checkout(repo):
    inner = repo / "pkg"
    (inner / "pyproject.toml").write_text("")
    assert prov.source_state(inner)["source"] is None


@needs_git
def test_archive_of_a_clean_checkout_and_its_rebuild(repo, tmp_path):
    dest = tmp_path / "src.tar.gz"
    manifest = prov.write_source_archive(dest, root=repo)
    assert manifest["commit"] == _head(repo) and manifest["dirty"] is False
    assert set(manifest["files"]) == {"pyproject.toml", "pkg/a.py", "run", "uv.lock"}
    with tarfile.open(dest) as tar:
        names = set(tar.getnames())
        assert f"{prov.ARCHIVE_PREFIX}/{prov.DIRTY_NOTE}" not in names
        assert tar.getmember(f"{prov.ARCHIVE_PREFIX}/run").mode & 0o111  # executable
        tar.extractall(tmp_path / "out", filter="data")
    unpacked = tmp_path / "out" / prov.ARCHIVE_PREFIX
    state = prov.source_state(unpacked)
    assert state == {"source": "archive", "git_commit": _head(repo), "git_dirty": False}
    assert prov.lock_hash(unpacked) == prov.lock_hash(repo)
    # the unpacked tree packs itself again: same files, same bytes
    again = prov.write_source_archive(tmp_path / "again.tar.gz", root=unpacked)
    assert again["packed_from"] == "archive" and again["files"] == manifest["files"]
    with tarfile.open(tmp_path / "again.tar.gz") as tar:
        data = tar.extractfile(f"{prov.ARCHIVE_PREFIX}/pkg/a.py").read()
        assert data == b"A = 1\n"
        assert tar.getmember(f"{prov.ARCHIVE_PREFIX}/run").mode & 0o111  # executable
    # an edit in the unpacked tree makes it dirty, and the repacked archive says which file
    (unpacked / "pkg" / "a.py").write_text("A = 3\n")
    assert prov.source_state(unpacked)["git_dirty"] is True
    prov.write_source_archive(tmp_path / "edited.tar.gz", root=unpacked)
    with tarfile.open(tmp_path / "edited.tar.gz") as tar:
        note = tar.extractfile(f"{prov.ARCHIVE_PREFIX}/{prov.DIRTY_NOTE}").read().decode()
    assert "pkg/a.py" in note and "run" not in note.split("\n", 1)[1]


@needs_git
def test_archive_of_a_dirty_checkout_holds_head_and_a_note(repo, tmp_path):
    (repo / "pkg" / "a.py").write_text("A = 99\n")
    manifest = prov.write_source_archive(tmp_path / "src.tar.gz", root=repo)
    assert manifest["dirty"] is True
    with tarfile.open(tmp_path / "src.tar.gz") as tar:
        assert tar.extractfile(f"{prov.ARCHIVE_PREFIX}/pkg/a.py").read() == b"A = 1\n"
        note = tar.extractfile(f"{prov.ARCHIVE_PREFIX}/{prov.DIRTY_NOTE}").read().decode()
        listed = json.loads(tar.extractfile(f"{prov.ARCHIVE_PREFIX}/{prov.SOURCE_MANIFEST}").read())
    assert _head(repo) in note and "+A = 99" in note and "M pkg/a.py" in note
    assert listed["dirty"] is True and listed["commit"] == _head(repo)


def test_a_tree_that_is_neither_cannot_be_packed(tmp_path):
    (tmp_path / "pyproject.toml").write_text("")
    with pytest.raises(RuntimeError, match="neither a git checkout"):
        prov.write_source_archive(tmp_path / "x.tar.gz", root=tmp_path)
    assert not (tmp_path / "x.tar.gz").exists()
