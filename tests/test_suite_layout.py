"""The test suite itself: test modules do not import each other (shared set-up lives in conftest.py
fixtures or helper modules), and no test reads run output that a clean clone does not have."""

import ast
from pathlib import Path

import pytest

TESTS = Path(__file__).parent
MODULES = sorted(TESTS.rglob("test_*.py"))


def imported_modules(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            yield node.module or ""


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(TESTS)))
def test_no_test_module_imports_another(path):
    names = {name for name in imported_modules(ast.parse(path.read_text()))
             if name.split(".")[-1].startswith("test_") or name.split(".")[0] == "tests"}
    assert not names, f"{path.name} imports test modules {sorted(names)}: move the shared part to a helper"


def reads_repository_output(tree):
    """Expressions ``<...__file__...> / "out"``: a path into the repository's untracked out/ folder."""
    for node in ast.walk(tree):
        if (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div) and isinstance(node.right, ast.Constant)
                and str(node.right.value).split("/")[0] == "out"
                and any(isinstance(n, ast.Name) and n.id == "__file__" for n in ast.walk(node.left))):
            yield node.lineno


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(TESTS)))
def test_no_test_reads_untracked_run_output(path):
    lines = list(reads_repository_output(ast.parse(path.read_text())))
    assert not lines, f"{path.name}:{lines} reads the repository's out/ folder, absent on a clean clone"
