"""skillpaper.runs.files: the temporary files of a killed process are removed by the next
write into their directory (a live process's are kept), and a publication killed between its
two renames is restored."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from skillpaper import cached_protocol
from skillpaper.runs.scale import Scale

TINY_SCALE = Scale("custom", 2, 1, 6)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SKILLPAPER_CACHE", str(tmp_path / "cache"))


def _dead_pid() -> int:
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    return int(done.stdout)


def test_temporary_files_of_a_killed_process_are_removed(tmp_path):
    """A real SIGKILL in the middle of a write leaves a temporary file named by its pid; the
    next write into that directory removes it (and leaves a live process's files alone)."""
    code = (
        "import os, signal, sys\n"
        "from pathlib import Path\n"
        "from skillpaper.runs.files import atomic_write\n"
        "with atomic_write(Path(sys.argv[1]) / 'r.npz') as tmp:\n"
        "    tmp.write_bytes(b'half written')\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    killed = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True)
    assert killed.returncode == -signal.SIGKILL
    (left,) = tmp_path.iterdir()
    assert left.name.startswith(".r.npz.tmp-")
    from skillpaper.runs.files import temp_prefix

    mine = tmp_path / (temp_prefix("x.npz") + "busy")  # this process: still running
    mine.write_bytes(b"")
    res = cached_protocol(None, ("q_learning",), scale=TINY_SCALE, directory=tmp_path)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert left.name not in names and mine.name in names
    assert any(n.startswith("run-") for n in names) and res.steps.shape == (1, 2, 1, 6)


def test_a_publication_killed_between_its_renames_is_restored(tmp_path):
    from skillpaper.runs.files import remove_stale, temp_prefix

    pid = _dead_pid()
    backup = tmp_path / temp_prefix("out", "old").replace(f"-{os.getpid()}-", f"-{pid}-")
    (backup / "content").mkdir(parents=True)
    (backup / "content" / "results.npz").write_bytes(b"old")
    staging = tmp_path / temp_prefix("out").replace(f"-{os.getpid()}-", f"-{pid}-")
    staging.mkdir()
    (staging / "fig9.png").write_bytes(b"half")
    remove_stale(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert (tmp_path / "out" / "results.npz").read_bytes() == b"old"
