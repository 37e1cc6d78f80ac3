"""Every data file the package reads at run time is declared as package data, so a non-editable
install (a wheel) has it too (editable installs, as in CI, would hide a missing one)."""

import fnmatch
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_scene_file_is_package_data():
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["confgas"]
    package = ROOT / "confgas"
    scenes = sorted(p.relative_to(package) for p in package.rglob("*.toml"))
    assert scenes
    missing = [p for p in scenes if not any(fnmatch.fnmatch(p.as_posix(), pattern) for pattern in patterns)]
    assert not missing, f"not in [tool.setuptools.package-data]: {missing}"
