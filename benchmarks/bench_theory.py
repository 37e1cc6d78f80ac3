"""Error against run time for the theory solvers: the Delta* table and the linear-mode solver.

    .venv/bin/python benchmarks/bench_theory.py

Prints Markdown tables and writes ``benchmarks/results/theory.{md,png}``.  Numba and cache
warm-up are done first and reported apart.
"""

import os
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

os.environ["CONFGAS_CACHE_DIR"] = tempfile.mkdtemp()   # cold disk cache for this run
from timing import best_of  # noqa: E402

from confgas.theory import TransportTable, linear_modes, lookup, table  # noqa: E402

OUT = Path(__file__).parent / "results"
ALPHA = 0.8


def bench_table():
    t = time.perf_counter()
    TransportTable(0.5, cache=False)(0.1)
    warm = time.perf_counter() - t
    ref = TransportTable(ALPHA, points=16000, cache=False)
    d = np.geomspace(1e-6, 2.0, 20011)
    d = d[np.abs(d - ref.steady.delta_star) > 1e-6]
    yref = ref(d)
    rows = []
    for n in (250, 500, 1000, 2000, 4000, 8000):
        build = best_of(lambda: TransportTable(ALPHA, points=n, cache=False), 3)
        tab = TransportTable(ALPHA, points=n, cache=False)
        c = tab(d)
        err = max(np.max(np.abs(getattr(c, f) - getattr(yref, f))) / np.max(np.abs(getattr(yref, f)))
                  for f in ("a2", "da2", "eta", "kappa", "mu", "zeta1"))
        rows.append((n, build, max(tab.interpolation_error.values()), err))
    TransportTable(ALPHA)                       # write the cache once

    def read_from_disk():
        table._MEMORY.clear()
        TransportTable(ALPHA)

    read = best_of(read_from_disk)
    tab = TransportTable(ALPHA)
    out = np.empty(lookup.N_COEFF)
    data = tab.kernel_data
    lookup.coefficients(*data, 0.1, out)
    many = np.random.default_rng(0).uniform(1e-4, 2.0, 100_000)
    per_call = best_of(lambda: lookup.coefficients_many(*data, many)) / many.size
    return warm, rows, read, per_call


def bench_linear():
    s = np.linspace(0, 400, 801)
    kw = dict(alpha=0.9, delta_star0=1e-3, k=0.2, s=s, rho=1e-3, w_par=1e-3, w_perp=1e-4, theta=-1e-3)
    TransportTable(0.9)
    linear_modes(**kw)
    ref = linear_modes(**kw, rtol=1e-13)
    rows = []
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
        wall = best_of(lambda: linear_modes(**kw, rtol=rtol))
        m = linear_modes(**kw, rtol=rtol)
        err = max(np.max(np.abs(getattr(m, f) - getattr(ref, f))) / np.max(np.abs(getattr(ref, f)))
                  for f in ("rho", "w_par", "w_perp", "theta"))
        rows.append((rtol, wall, err))
    return rows


def main():
    warm, trows, read, per_call = bench_table()
    lrows = bench_linear()
    lines = ["# Theory benchmarks", "",
             f"Numba warm-up (compile or load the lookup kernels, first table): {warm:.2f} s", "",
             f"## TransportTable, alpha = {ALPHA} (error vs a 16000-point table on 20000 Delta* in [1e-6, 2])", "",
             "| points/branch | build [s] | midpoint error (self) | max error vs reference |", "|---|---|---|---|"]
    lines += [f"| {n} | {b:.3f} | {e1:.2e} | {e2:.2e} |" for n, b, e1, e2 in trows]
    lines += ["", f"cache read: {1e3 * read:.1f} ms; Numba lookup: {1e9 * per_call:.0f} ns per Delta*", "",
              "## linear_modes, Fig. 4 case (alpha = 0.9, Delta*(0) = 1e-3, k = 0.2, s in [0, 400], 801 samples)", "",
              "| rtol | wall [ms] | max error vs rtol = 1e-13 (rel. to field max) |", "|---|---|---|"]
    lines += [f"| {r:.0e} | {1e3 * w:.1f} | {e:.2e} |" for r, w, e in lrows]
    text = "\n".join(lines) + "\n"
    print(text)
    OUT.mkdir(exist_ok=True)
    (OUT / "theory.md").write_text(text)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.loglog([r[1] for r in trows], [r[3] for r in trows], "o-", label="vs reference table")
    a.loglog([r[1] for r in trows], [r[2] for r in trows], "s--", label="self-measured (midpoints)")
    for n, bt, _, e in trows:
        a.annotate(str(n), (bt, e), fontsize=7)
    a.set_xlabel("build time [s]")
    a.set_ylabel("max relative error")
    a.set_title("TransportTable (points per branch)")
    a.legend(fontsize=8)
    b.loglog([r[1] * 1e3 for r in lrows], [r[2] for r in lrows], "o-")
    for r, w, e in lrows:
        b.annotate(f"rtol={r:.0e}", (w * 1e3, e), fontsize=7)
    b.set_xlabel("wall time [ms]")
    b.set_ylabel("max relative error")
    b.set_title("linear_modes, Fig. 4 case")
    fig.tight_layout()
    fig.savefig(OUT / "theory.png", dpi=120)


if __name__ == "__main__":
    main()
