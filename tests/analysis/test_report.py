"""The solvers' report: every extreme case runs or stops with a clear error, none crashes."""

import json

from confgas.analysis.report import write_report


def test_report_quick(tmp_path):
    path = write_report(tmp_path, quick=True)
    text = path.read_text()
    for heading in ("## 1. Error against run time", "## 2. MD statistical error", "## 3. Stiff and extreme"):
        assert heading in text
    rows = json.loads((tmp_path / "extremes.json").read_text())
    assert not [r for r in rows if r["status"] == "CRASHED"]
    stopped = {r["case"]: r["message"] for r in rows if r["status"] == "stopped"}
    # the promised clear errors: collapse, a supersonic blow-up, bad input
    assert any("inelastic collapse" in m for m in stopped.values())
    assert any("outside the transport table" in m or "<= 0" in m for m in stopped.values())
    assert any("overlap" in m for m in stopped.values())
    assert (tmp_path / "md_error.png").exists()
    # the measured MD error falls like 1/sqrt(cost): blocks of 1 vs 4 members, ratio 2; the
    # spread of 4 block means is itself uncertain by ~40 %, so accept [1, 4]
    rows = {line.split("|")[1].strip(): float(line.split("|")[3]) for line in text.splitlines()
            if line.startswith(("| 1 |", "| 4 |"))}
    assert 1.0 < rows["1"] / rows["4"] < 4.0
