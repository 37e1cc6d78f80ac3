"""Benchmark of the event-driven MD (confgas.md) beside a compact C peer, in one run.

    python benchmarks/bench_md.py [--quick]

Prints a table and writes ``benchmarks/results/bench_md.md`` and ``bench_md.png``:
* collisions per CPU second, N = 2000, n = 0.05, tau 0 -> 200, elastic and the seed's run
  (alpha = 0.7, Delta = 1e-4 v0(0)/sqrt 2), against ``edmd_peer.c`` (same algorithm with a binary
  heap; gcc -O3 -march=native -ffp-contract=off, at its best cell size) from the same initial
  state, best of 3 interleaved repeats; at one cell size both give the same final temperature
  (the same trajectory, collision by collision);
* cost per collision (elastic, n = 0.05) for N = 1e3 ... 1e6, and state memory per disk;
* sampling overhead of the seed scene (samples every tau = 0.25, N = 2000, tau 0 -> 400);
* wall time of ``python -m confgas.md seed`` (Figs. 5-8 and T from one run).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from importlib import resources
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from confgas.md import EDMD, random_state  # noqa: E402
from confgas.md.scene import run_scene  # noqa: E402

HERE = Path(__file__).parent
RESULTS = HERE / "results"
PEER_CELLS = (2.0, 3.0, 4.47)
CASES = {"elastic": (1.0, 0.0), "seed run": (0.7, 1e-4)}  # Delta = 1e-4 v0(0)/sqrt 2 at T0 = 1


def build_peer(tmp):
    exe = Path(tmp) / "edmd_peer"
    subprocess.run(["gcc", "-O3", "-march=native", "-ffp-contract=off", "-o", str(exe), str(HERE / "edmd_peer.c"),
                    "-lm"],
                   check=True)
    return exe


def peer_rate(exe, state, n, box, alpha, delta, collisions, cell):
    out = subprocess.run([str(exe), str(state), str(n), repr(box), repr(alpha), repr(delta), str(collisions),
                          repr(cell), str(20 * n)], capture_output=True, text=True, check=True).stdout.split()
    return int(out[0]) / float(out[1]), float(out[2])


def confgas_rate(pos, vel, box, alpha, delta, collisions, chunk, cell=None):
    sim = EDMD(pos, vel, box, alpha=alpha, delta=delta, cell_size=cell)
    t = time.process_time()
    for _ in range(collisions // chunk):
        sim.run(chunk)
    rate = collisions / (time.process_time() - t)
    return rate, 0.5 * np.mean(np.sum(sim.velocities**2, axis=1))


def seed_scene():
    return tomllib.loads((resources.files("confgas.md") / "scenes" / "seed.toml").read_text())["md"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N up to 1e5, one repeat")
    args = parser.parse_args()
    rows, repeats = [], 1 if args.quick else 3
    n, tau = 2000, 200
    pos, vel, box = random_state(n, 0.05, 1.0, seed=1)
    EDMD(pos, vel, box).run(100)  # load the kernels
    with tempfile.TemporaryDirectory() as tmp:
        exe = build_peer(tmp)
        state = Path(tmp) / "state.bin"
        np.concatenate([pos.ravel(), vel.ravel()]).tofile(state)
        best = {}
        for _ in range(repeats):
            for case, (alpha, delta) in CASES.items():
                r, t_end = confgas_rate(pos, vel, box, alpha, delta, tau * n // 2, n // 4)
                best.setdefault((case, "confgas"), []).append((r, t_end))
                for cell in PEER_CELLS:
                    rate = peer_rate(exe, state, n, box, alpha, delta, tau * n // 2, cell)
                    best.setdefault((case, cell), []).append(rate)
    rates = {}
    for case in CASES:
        ours, t_ours = max(best[(case, "confgas")])
        cell, (peer, t_peer) = max(((c, max(best[(case, c)])) for c in PEER_CELLS), key=lambda x: x[1][0])
        rates[case] = (ours, peer)
        rows.append((f"{case}: N = 2000, n = 0.05, tau 0 -> {tau}",
                     f"confgas {ours:.3g} coll/s, C peer {peer:.3g} coll/s (cell {cell}), ratio {ours / peer:.2f} "
                     f"(T/T0 at the end {t_ours:.6g} / {t_peer:.6g})"))

    # same cell size, same trajectory: the final temperatures agree to the last digit
    cell = PEER_CELLS[1]
    t_ours = confgas_rate(pos, vel, box, *CASES["seed run"], tau * n // 2, n // 4, cell)[1]
    t_peer = max(best[("seed run", cell)])[1]
    rows.append((f"seed run at cell size {cell} (both codes)", f"T/T0 at the end {t_ours:.10g} / {t_peer:.10g}"))

    sizes = [10**3, 10**4, 10**5] + ([] if args.quick else [10**6])
    costs = []
    for size in sizes:
        sim = EDMD.random(size, 0.05, 1.0, seed=1, alpha=1.0)
        sim.run(size // 2)
        collisions = max(200_000, size)
        t = time.process_time()
        sim.run(collisions)
        costs.append(1e6 * (time.process_time() - t) / collisions)
        rows.append((f"N = {size:.0e}, alpha = 1", f"{costs[-1]:.2f} us/collision, {sim.nbytes / size:.0f} B/disk"))
    rows.append(("cost per collision, N = 1e6 / 1e3" if not args.quick else "N = 1e5 / 1e3",
                 f"{costs[-1] / costs[0]:.2f}"))

    md = seed_scene()
    md["plots"] = []
    with tempfile.TemporaryDirectory() as tmp:
        timing = {}
        for label, every in (("sampled", md["sample_every"]), ("3 samples", 200.0)):
            t = time.process_time()
            run_scene({"md": {**md, "sample_every": every}}, Path(tmp) / label.replace(" ", ""), progress=False)
            timing[label] = time.process_time() - t
        share = 1 - timing["3 samples"] / timing["sampled"]
        rows.append(("seed scene, samples every tau = 0.25 (1601)",
                     f"{timing['sampled']:.2f} s, with 3 samples {timing['3 samples']:.2f} s: "
                     f"sampling {100 * share:.1f} %"))
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "confgas.md", "seed", "--out", str(Path(tmp) / "seed"), "--quiet"],
                       check=True, capture_output=True)
        rows.append(("python -m confgas.md seed (Figs. 5-8 + T, one run)", f"{time.perf_counter() - t:.1f} s wall"))

    width = max(len(r[0]) for r in rows)
    print("\n".join(f"{a:<{width}}  {b}" for a, b in rows))
    table = "\n".join(["| case | result |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows])
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_md.md").write_text(
        f"# confgas.md benchmark\n\n{table}\n\nMachine: {os.cpu_count()} cores shared with other jobs (load "
        f"average {os.getloadavg()[0]:.1f} at the end); one core used; CPU time of each process.\n")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.semilogx(sizes, costs, "o-")
    ax.set(xlabel="N (n = 0.05, alpha = 1)", ylabel="cost per collision (us)", ylim=(0, 1.3 * max(costs)),
           title="confgas.md: " + ", ".join(f"{c} {o / p:.2f}x C" for c, (o, p) in rates.items()) + " (N = 2000)")
    ax.title.set_fontsize(8)
    fig.tight_layout()
    fig.savefig(RESULTS / "bench_md.png", dpi=120)


if __name__ == "__main__":
    main()
