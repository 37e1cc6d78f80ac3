"""The one reuse rule (confgas.reuse): the code of a result is its import closure, inputs enter by content,
and every decision is logged."""

import logging

import pytest

from confgas import reuse


@pytest.fixture
def package(tmp_path, monkeypatch):
    """A stand-in for the confgas package: a.py imports .b (at module level) and .sub.c (inside a function)."""
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "a.py").write_text("from . import b\n\ndef f():\n    from .sub.c import g\n    return g\n")
    (root / "b.py").write_text("x = 1\n")
    (root / "sub" / "__init__.py").write_text("")
    (root / "sub" / "c.py").write_text("def g():\n    return 2\n")
    (root / "d.py").write_text("y = 3\n")
    monkeypatch.setattr(reuse, "PACKAGE", root)
    reuse._closure.cache_clear()
    yield root
    reuse._closure.cache_clear()


def test_code_is_the_import_closure(package):
    files = {p.relative_to(package).as_posix() for p in reuse.code_files(package / "a.py")}
    assert files == {"__init__.py", "a.py", "b.py", "sub/__init__.py", "sub/c.py"}   # not d.py


def test_hash_follows_the_closure_only(package):
    before = reuse.code_hash(package / "a.py")
    (package / "d.py").write_text("y = 4\n")              # not imported: same hash
    assert reuse.code_hash(package / "a.py") == before
    (package / "sub" / "c.py").write_text("def g():\n    return 3\n")   # imported inside a function
    assert reuse.code_hash(package / "a.py") != before


def test_code_without_a_source_file_adds_nothing():
    assert reuse.code_files(len) == []
    assert reuse.fingerprint({"n": 1}, code=[len]) == reuse.fingerprint({"n": 1}, code=[len])


def test_inputs_enter_by_content(tmp_path):
    f = tmp_path / "start.h5"
    f.write_bytes(b"one")
    first = reuse.fingerprint({"n": 1}, inputs=[f])
    assert reuse.fingerprint({"n": 1}, inputs=[f]) == first
    assert reuse.fingerprint({"n": 2}, inputs=[f]) != first
    f.write_bytes(b"two!")   # a regenerated upstream file
    assert reuse.fingerprint({"n": 1}, inputs=[f]) != first


def test_every_decision_is_logged(caplog):
    with caplog.at_level(logging.INFO, logger="confgas.reuse"):
        assert reuse.decide("x", "abc", "abc") is True
        assert reuse.decide("y", "abc", "abd") is False
        assert reuse.decide("z", None, "abd") is False
    assert [r.message.split()[0] for r in caplog.records] == ["reuse", "recompute", "compute"]
