"""``report --rerun-benchmarks`` and missing benchmark pages: quick reruns go below the report's
folder and never touch the committed full results in ``benchmarks/results/``."""

from confgas.analysis import report

# a stand-in benchmark script: writes results/<stem>.md beside itself, as the real ones do
SCRIPT = """import sys
from pathlib import Path
out = Path(__file__).parent / "results"
out.mkdir(exist_ok=True)
(out / "{stem}.md").write_text("# quick {stem} " + " ".join(sys.argv[1:]) + "\\n")
"""


def fake_benchmarks(root, *, full):
    """A benchmarks/ folder with the report's scripts, and committed full results for ``full``."""
    (root / "results").mkdir(parents=True)
    for script, stem in report.PAGES.items():
        (root / script).write_text(SCRIPT.format(stem=stem))
        if stem in full:
            (root / "results" / f"{stem}.md").write_text(f"# full {stem}\n")
    return root


def test_rerun_leaves_the_full_results_and_reports_the_quick_ones(tmp_path, monkeypatch):
    bench = fake_benchmarks(tmp_path / "benchmarks", full=set(report.PAGES.values()))
    monkeypatch.setattr(report, "BENCHMARKS", bench)
    committed = {p.name: p.read_text() for p in (bench / "results").iterdir()}
    outdir = tmp_path / "report"
    outdir.mkdir()
    pages = report.benchmark_pages(outdir, rerun=True)
    assert {p.name: p.read_text() for p in (bench / "results").iterdir()} == committed
    assert all(page.startswith("quick") for page in pages), pages
    assert "quick bench_md --quick" in "\n".join(pages)          # the quick form was run
    assert (outdir / "benchmarks" / "results" / "bench_md.md").exists()


def test_a_missing_page_is_run_quick_below_the_report(tmp_path, monkeypatch):
    bench = fake_benchmarks(tmp_path / "benchmarks", full={"theory"})
    monkeypatch.setattr(report, "BENCHMARKS", bench)
    outdir = tmp_path / "report"
    outdir.mkdir()
    pages = report.benchmark_pages(outdir, rerun=False)
    assert pages[0].startswith("full theory")                     # committed page used as it is
    assert [p.startswith("quick") for p in pages[1:]] == [True, True]
    assert sorted(p.name for p in (bench / "results").iterdir()) == ["theory.md"]
