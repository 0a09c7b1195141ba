"""skillpaper.engine: the code fingerprint that keys the result cache is the SHA-256 of every
engine module's name and source, in file-name order, so that an edit to any of them changes
it."""

from __future__ import annotations

import hashlib
from pathlib import Path

import skillpaper.engine
from skillpaper.engine import code_fingerprint

ENGINE = Path(skillpaper.engine.__file__).resolve().parent


def digest(paths) -> str:
    h = hashlib.sha256()
    for path in paths:
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    return h.hexdigest()[:16]


def test_the_fingerprint_is_the_digest_of_every_engine_module():
    modules = sorted(ENGINE.glob("*.py"))
    assert {p.name for p in modules} >= {"__init__.py", "proposed.py", "protocol.py"}
    assert code_fingerprint() == code_fingerprint.__wrapped__() == digest(modules)
    assert len(code_fingerprint()) == 16 and set(code_fingerprint()) <= set("0123456789abcdef")


def test_leaving_out_or_reordering_a_module_changes_the_fingerprint():
    modules = sorted(ENGINE.glob("*.py"))
    assert digest(modules[:-1]) != code_fingerprint()
    assert digest(modules[::-1]) != code_fingerprint()
