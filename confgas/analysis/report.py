"""The solvers' report: error against run time for every solver and the extreme-case matrix,
gathered into one Markdown page with plots (``python -m confgas.analysis report``).

Sections:

1. the benchmark pages of ``benchmarks/results/`` (Delta* table and linear solver, PDE, MD), re-run
   in their ``--quick`` form when asked or missing, below ``<outdir>/benchmarks/`` (the committed
   full results are never overwritten);
2. MD statistical error against run length: the standard error of the imposed-mode ensemble
   (:mod:`confgas.analysis.imposed`) against the number of members and their CPU time;
3. the stiff / extreme-case matrix (:mod:`confgas.analysis.extremes`).
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..io import package_versions
from . import extremes, imposed

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
PAGES = {"bench_theory.py": "theory", "bench_pde.py": "bench_pde", "bench_md.py": "bench_md"}


def benchmark_pages(outdir, rerun):
    """Markdown of each benchmark page: the committed full result in ``benchmarks/results/``, or,
    if asked or missing, a ``--quick`` rerun.  Reruns run a copy of ``benchmarks/`` in
    ``outdir/benchmarks/`` (the scripts write ``results/`` beside themselves), so they never
    overwrite the committed full results."""
    if not BENCHMARKS.is_dir():
        return ["*benchmarks/ not found: the package is installed without its repository.*"]
    quick = Path(outdir) / "benchmarks"
    parts, copied = [], False
    for script, stem in PAGES.items():
        page = BENCHMARKS / "results" / f"{stem}.md"
        if rerun or not page.exists():
            if not copied:   # the current scripts, beside the quick results of an earlier report
                shutil.copytree(BENCHMARKS, quick, ignore=shutil.ignore_patterns("results", "__pycache__"),
                                dirs_exist_ok=True)
                copied = True
            args = [sys.executable, str(quick / script)] + (["--quick"] if script != "bench_theory.py" else [])
            res = subprocess.run(args, capture_output=True, text=True)
            if res.returncode != 0:
                parts.append(f"*{script} failed:*\n\n```\n{res.stderr[-2000:]}\n```")
                continue
            page = quick / "results" / f"{stem}.md"
        text = page.read_text()
        png = page.with_suffix(".png")
        if png.exists():
            shutil.copy(png, outdir / png.name)
            text += f"\n![{stem}]({png.name})\n"
        parts.append(text.replace("\n# ", "\n### ").replace("\n## ", "\n#### ").lstrip("# "))
    return parts


def md_error_vs_cost(outdir, ensemble_dir=None):
    """Measured statistical error of the imposed ensemble's w_perp(tau_max) against the number of
    members averaged: the spread of the means of disjoint blocks of m members (16 members)."""
    sec = {**imposed.DEFAULTS, "N": 2000, "seeds": 16, "tau_max": 20.0, "executor": "local"}
    ensemble_dir = Path(ensemble_dir or outdir / "md_ensemble")
    members, _, _, outcomes = imposed.run_md_ensemble(sec, 0.9, 1e-3, ensemble_dir)
    cpu = np.mean([o.seconds for o in outcomes if o.status == "ok"] or [np.nan]) * 2   # a member is a pair
    final = members[:, -1, 2].real
    rows = []
    for m in (1, 2, 4, 8):
        blocks = final[: len(final) // m * m].reshape(-1, m).mean(axis=1)
        rows.append((m, m * cpu, blocks.std(ddof=1)))
    fig = Figure(figsize=(4.8, 3.6))
    ax = fig.subplots()
    ax.loglog([r[1] for r in rows], [r[2] for r in rows], "o-", label="measured")
    ax.loglog([r[1] for r in rows], rows[0][2] * np.sqrt(rows[0][1] / np.array([r[1] for r in rows])), "k:",
              label=r"$\propto t^{-1/2}$")
    ax.set_xlabel("MD CPU time [s]")
    ax.set_ylabel(r"error of $\omega_\perp(\tau=20)$")
    ax.set_title(f"imposed-mode ensemble, N = {sec['N']}", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(outdir / "md_error.png", dpi=120)
    lines = [f"Imposed w_perp mode (amplitude {sec['amplitude']}) at alpha = 0.9, Delta*(0) = 1e-3, N = {sec['N']}, "
             f"tau = {sec['tau_max']:g}; antithetic pairs, mean CPU time per pair {cpu:.2f} s. The error is "
             "the spread of the means of disjoint blocks of m members (16 members in all).", "",
             "| members | CPU time [s] | error |", "|---|---|---|"]
    lines += [f"| {m} | {t:.2f} | {e:.2e} |" for m, t, e in rows]
    return "\n".join(lines) + "\n\n![md error](md_error.png)\n"


def matrix_markdown(rows):
    lines = ["| component | case | status | message | steps | wall [s] |", "|---|---|---|---|---|---|"]
    for comp, label, status, message, steps, wall in rows:
        msg = message.replace("|", "\\|").replace("\n", " ")
        lines.append(f"| {comp} | {label} | **{status}** | {msg[:220]} | {'' if steps is None else steps} "
                     f"| {wall:.2f} |")
    crashed = sum(r[2] == "CRASHED" for r in rows)
    lines.append("")
    lines.append(f"{len(rows)} cases: {sum(r[2] == 'ran' for r in rows)} ran, "
                 f"{sum(r[2] == 'stopped' for r in rows)} stopped with a clear error, {crashed} crashed.")
    return "\n".join(lines) + "\n"


def write_report(outdir="out/report", *, quick=False, rerun_benchmarks=False) -> Path:
    """Run the report and write ``outdir/report.md`` (with its PNGs); return the path."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    matrix = extremes.run_matrix(outdir / "extremes", quick=quick)
    text = ["# confgas solver report", "",
            "Versions: " + ", ".join(f"{k} {v}" for k, v in package_versions().items()), "",
            "## 1. Error against run time", "", *benchmark_pages(outdir, rerun_benchmarks), "",
            "## 2. MD statistical error against run length", "", md_error_vs_cost(outdir),
            "## 3. Stiff and extreme cases", "", matrix_markdown(matrix)]
    path = outdir / "report.md"
    path.write_text("\n".join(text))
    (outdir / "extremes.json").write_text(json.dumps(
        [dict(zip(("component", "case", "status", "message", "steps", "seconds"), r)) for r in matrix], indent=1))
    return path
