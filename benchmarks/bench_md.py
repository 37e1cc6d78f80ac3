"""Benchmark of the event-driven MD (confgas.md): collisions per second and cost per collision.

    python benchmarks/bench_md.py [--quick]

Prints a table and writes ``benchmarks/results/bench_md.md`` and ``bench_md.png``:
* Numba compile time (cold cache) and cache-load time, each in a fresh interpreter;
* collisions per CPU second for N = 2000, n = 0.05: elastic, and the seed's run (alpha = 0.7,
  Delta = 1e-4 v0(0)/sqrt 2, tau = 0 -> 400 through the 1e7-fold cooling);
* cost per collision (elastic, n = 0.05) for N = 1e3 ... 1e6, and state memory per disk.
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from confgas.md import EDMD  # noqa: E402

RESULTS = Path(__file__).parent / "results"
FIRST_RUN = "import time; t = time.perf_counter(); from confgas.md import EDMD; " \
            "EDMD.random(100, 0.05, 1.0, seed=0, alpha=0.9, delta=0.01).run(100); print(time.perf_counter() - t)"


def startup_seconds(cache_dir):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    out = subprocess.run([sys.executable, "-c", FIRST_RUN], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout)


def rate(sim, collisions, chunk=None):
    """Collisions per CPU second over ``collisions`` collisions, run in chunks (like sampling).

    CPU time of this (single-threaded) process, so that other jobs on the shared cores do not
    count; they still share the caches, so repeat on a quiet machine for the best figures."""
    chunk = chunk or collisions
    t = time.process_time()
    for _ in range(collisions // chunk):
        sim.run(chunk)
    return collisions / (time.process_time() - t)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N up to 1e5 and shorter runs")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        cold, warm = startup_seconds(cache), startup_seconds(cache)
    rows.append(("Numba compile + first run (cold cache)", f"{cold:.1f} s"))
    rows.append(("start-up with cached kernels", f"{warm:.1f} s"))

    n = 2000
    elastic = EDMD.random(n, 0.05, 1.0, seed=1, alpha=1.0)
    elastic.run(n)
    r_el = rate(elastic, 400 * n // 2 if not args.quick else 50 * n, chunk=n // 4)
    rows.append(("N = 2000, n = 0.05, alpha = 1", f"{r_el:.3g} collisions per CPU second"))
    seed_run = EDMD.random(n, 0.05, 1.0, seed=1, alpha=0.7, delta=1e-4 * math.sqrt(2 * 1.0) / math.sqrt(2))  # 1e-4 v0(0)/sqrt 2
    r_seed = rate(seed_run, 400 * n // 2, chunk=n // 4)  # sampling every tau = 0.25, as the scenes
    t_ratio = 0.5 * (seed_run.velocities ** 2).sum(axis=1).mean()
    rows.append(("N = 2000, seed run alpha = 0.7, tau 0 -> 400", f"{r_seed:.3g} collisions per CPU second (T/T0 = {t_ratio:.3g})"))

    sizes = [10**3, 10**4, 10**5] + ([] if args.quick else [10**6])
    costs = []
    for size in sizes:
        t = time.perf_counter()
        sim = EDMD.random(size, 0.05, 1.0, seed=1, alpha=1.0)
        setup = time.perf_counter() - t
        sim.run(size // 2)  # one collision per particle to warm up
        r = rate(sim, max(200_000, size) if not args.quick else max(50_000, size // 2))
        costs.append(1e6 / r)
        memory = sim.nbytes / size
        rows.append((f"N = {size:.0e}, alpha = 1", f"{1e6 / r:.2f} us/collision (setup {setup:.1f} s, {memory:.0f} B/disk)"))

    width = max(len(r[0]) for r in rows)
    table = "\n".join(["| case | result |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows])
    print("\n".join(f"{a:<{width}}  {b}" for a, b in rows))
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_md.md").write_text(f"# confgas.md benchmark\n\n{table}\n\n"
                                         f"Machine: {os.cpu_count()} cores shared with other jobs (load average "
                                         f"{os.getloadavg()[0]:.1f} at the end); one core used.\n")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.semilogx(sizes, costs, "o-")
    ax.set(xlabel="N (n = 0.05, alpha = 1)", ylabel="cost per collision (us)", ylim=(0, 1.3 * max(costs)),
           title=f"confgas.md: {r_el:.3g} coll/s elastic, {r_seed:.3g} seed run (N = 2000)")
    ax.title.set_fontsize(8)
    fig.tight_layout()
    fig.savefig(RESULTS / "bench_md.png", dpi=120)


if __name__ == "__main__":
    main()
