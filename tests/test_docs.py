"""Every reference to the physics documentation (``docs/<page>.md#<anchor>``) in the code, the
tests and the README names an existing page and heading, so a clone can follow it."""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REF = re.compile(r"docs/([\w./-]+?\.md)(?:#([\w-]+))?")


def slug(heading):
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page):
    return {slug(line.lstrip("#")) for line in page.read_text().splitlines() if line.startswith("#")}


def test_docs_references_resolve():
    files = subprocess.run(["git", "ls-files", "confgas", "tests", "benchmarks", "README.md", "docs"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    refs = {(f, m.group(1), m.group(2)) for f in files if f.endswith((".py", ".md", ".toml"))
            for m in REF.finditer((ROOT / f).read_text())}
    assert len(refs) > 20   # the code does cite the documentation
    missing = [(f, page, anchor) for f, page, anchor in sorted(refs, key=str)
               if not (ROOT / "docs" / page).exists() or (anchor and anchor not in anchors(ROOT / "docs" / page))]
    assert not missing, missing
