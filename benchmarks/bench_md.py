"""Benchmark of the event-driven MD (confgas.md) beside two compact C peers, in one run.

    python benchmarks/bench_md.py [--quick] [--scaling]

Prints a table and writes ``benchmarks/results/bench_md.md`` and ``bench_md.png``:
* collisions per CPU second, N = 2000, n = 0.05, tau 0 -> 200, elastic and the seed's run
  (alpha = 0.7, Delta = 1e-4 v0(0)/sqrt 2), against ``edmd_peer.c`` (the same event scheme with a
  binary heap) and ``edmd_peer_pairs.c`` (the other common scheme: one heap entry per predicted
  pair, valid while both collision counters match, three new cells after a crossing), both
  gcc -O3 -march=native -ffp-contract=off at their best cell size, from the same initial state,
  best of 3 interleaved repeats; at one cell size confgas and ``edmd_peer.c`` give the same final
  temperature (the same trajectory, collision by collision);
* where the cooling run loses against the elastic one: its rate and events per collision (cell
  crossings, stale predictions, overflow refilings, calendar re-timings) in blocks of tau = 25;
* cost per collision (elastic, n = 0.05) for N = 1e3 ... 1e6, and state memory per disk, beside
  the C peer's from the same initial state (its cost from the difference of two run lengths, so
  that neither its set-up nor its first prediction of all events counts), and a profile at
  N = 1e4 and the largest N: single kernel operations on random disks (a 3 x 3 neighbour scan, a
  calendar filing, a cell move) and the cost with the disks numbered at random instead of in
  cell order; ``--scaling`` runs only this part;
* sampling overhead of the seed scene (samples every tau = 0.25, N = 2000, tau 0 -> 400; best of
  the repeats);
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
from numba import njit  # noqa: E402

from confgas.md import EDMD, kernels, random_state  # noqa: E402
from confgas.md.scene import run_scene  # noqa: E402

HERE = Path(__file__).parent
RESULTS = HERE / "results"
PEER_CELLS = (2.0, 2.5, 3.0, 4.47)
PEERS = ("edmd_peer", "edmd_peer_pairs")
CASES = {"elastic": (1.0, 0.0), "seed run": (0.7, 1e-4)}  # Delta = 1e-4 v0(0)/sqrt 2 at T0 = 1


def build_peer(tmp, name="edmd_peer"):
    exe = Path(tmp) / name
    subprocess.run(["gcc", "-O3", "-march=native", "-ffp-contract=off", "-o", str(exe), str(HERE / f"{name}.c"),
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


def peer_cost(exe, tmp, size, collisions):
    """The C peer's CPU time per collision, elastic, n = 0.05, cell size 4.47 (its best at
    n = 0.05): difference of two runs from one state, so set-up and initial prediction drop out."""
    pos, vel, box = random_state(size, 0.05, 1.0, seed=1)
    state = Path(tmp) / "state.bin"
    np.concatenate([pos.ravel(), vel.ravel()]).tofile(state)
    short, long_ = (peer_rate(exe, state, size, box, 1.0, 0.0, c, PEER_CELLS[-1])
                    for c in (collisions // 2, collisions // 2 + collisions))
    return ((collisions // 2 + collisions) / long_[0] - (collisions // 2) / short[0]) / collisions


def cost_vs_n(sizes, rows):
    """Cost per collision against N (elastic, n = 0.05), confgas beside the C peer."""
    costs, peer = [], []
    with tempfile.TemporaryDirectory() as tmp:
        exe = build_peer(tmp)
        for size in sizes:
            sim = EDMD.random(size, 0.05, 1.0, seed=1, alpha=1.0)
            sim.run(size // 2)
            collisions = max(200_000, size)
            t = time.process_time()
            sim.run(collisions)
            costs.append(1e6 * (time.process_time() - t) / collisions)
            peer.append(1e6 * peer_cost(exe, tmp, size, collisions))
            rows.append((f"N = {size:.0e}, alpha = 1", f"{costs[-1]:.2f} us/collision, {sim.nbytes / size:.0f} B/disk "
                                                       f"(C peer {peer[-1]:.2f} us/collision)"))
    rows.append((f"cost per collision, N = {sizes[-1]:.0e} / 1e3",
                 f"{costs[-1] / costs[0]:.2f} (C peer {peer[-1] / peer[0]:.2f})"))
    return costs, peer


@njit
def _operations(op, order, now, f, k, cells, bucket, cal, dt, L, ncell):
    """Apply one kernel operation to each disk of ``order``: 0 a 3 x 3 scan from scratch, 1 a
    calendar filing, 2 a cell move out of and back into its cell."""
    for p in order:
        if op == 0:
            f[p, kernels.TC] = kernels.INF
            kernels.scan(p, now, f, k, cells, L, ncell, -1, 1, -1, 1)
        elif op == 1:
            kernels.schedule(p, f, k, bucket, cal, dt)
        else:
            c = k[p, kernels.CELL]
            kernels.cell_remove(p, cells, k)
            kernels.cell_insert(p, c, cells, k)


def profile(sizes, rows):
    """Where the cost per collision grows: kernel operations on random disks (each event of a run
    sits at a random place) at N = 1e4 and the largest N, and the Morton numbering's share."""
    ops = ("3 x 3 scan", "calendar filing", "cell move")
    times = {}
    for size in (10**4, sizes[-1]):
        sim = EDMD.random(size, 0.05, 1.0, seed=1, alpha=1.0)
        sim.run(size // 2)
        order = np.random.default_rng(0).integers(0, size, 1_000_000)
        for op in range(len(ops)):
            _operations(op, order[:10], sim._clock, *sim._st, *sim._geo[:2])
            t = time.process_time()
            _operations(op, order, sim._clock, *sim._st, *sim._geo[:2])
            times[size, op] = 1e9 * (time.process_time() - t) / order.size
    rows.append((f"profile, N = 1e4 -> {sizes[-1]:.0e} (random disks)",
                 ", ".join(f"{name} {times[10**4, op]:.0f} -> {times[sizes[-1], op]:.0f} ns"
                           for op, name in enumerate(ops))))
    sims = {}
    for label in ("in cell order", "at random"):
        sim = EDMD.random(sizes[-1], 0.05, 1.0, seed=1, alpha=1.0)
        if label == "at random":  # until the next sync, 20 N collisions on
            sim.renumber(np.random.default_rng(1).permutation(sim.N))
        sim.run(sim.N // 2)
        sims[label] = sim
    cost = {label: [] for label in sims}
    for _ in range(2):
        for label, sim in sims.items():
            t = time.process_time()
            sim.run(max(100_000, sim.N // 2))
            cost[label].append(1e6 * (time.process_time() - t) / max(100_000, sim.N // 2))
    rows.append((f"N = {sizes[-1]:.0e}, disks numbered " + " / ".join(sims),
                 " / ".join(f"{min(c):.2f}" for c in cost.values()) + " us/collision (best of 2)"))


def dense_rows(exe, tmp, rows, n=2000, collisions=400_000):
    """Elastic disks at higher density: confgas (default cell 0.2/n, at least 1) beside edmd_peer.c
    at its best cell size, and the events per collision."""
    for density in (0.2, 0.5):
        pos, vel, box = random_state(n, density, 1.0, seed=2)
        state = Path(tmp) / f"dense{density}.bin"
        np.concatenate([pos.ravel(), vel.ravel()]).tofile(state)
        sim = EDMD(pos, vel, box)
        t = time.process_time()
        sim.run(collisions)
        ours = collisions / (time.process_time() - t)
        counts = {key: v / collisions for key, v in sim.event_counts.items()}
        peer, cell = max((peer_rate(exe, state, n, box, 1.0, 0.0, collisions, c)[0], c) for c in (1.0, 1.25, 1.5, 2.0))
        rows.append((f"elastic, N = {n}, n = {density}",
                     f"confgas {ours:.3g} coll/s ({counts['crossings']:.2f} crossings, {counts['stale']:.2f} stale "
                     f"per collision), edmd_peer {peer:.3g} (cell {cell}): ratio {ours / peer:.2f}"))


def cooling_blocks(pos, vel, box, rows, block=25.0, tau=200.0):
    """The seed's run in blocks of tau: rate and events per collision, beside the elastic run's."""
    n = len(pos)
    for case, (alpha, delta) in CASES.items():
        sim = EDMD(pos, vel, box, alpha=alpha, delta=delta)
        cells = []
        for _ in range(int(tau / block)):
            before, t = sim.event_counts, time.process_time()
            sim.run(int(block * n / 2))
            rate = block * n / 2 / (time.process_time() - t)
            per = {key: (v - before[key]) / (block * n / 2) for key, v in sim.event_counts.items()}
            cells.append(f"{rate / 1e5:.2f}e5 ({per['crossings']:.1f}, {per['stale']:.2f}, {per['refiled']:.2f}, "
                         f"{per['retimes'] * 1e4:.1f}e-4)")
        rows.append((f"{case}, tau blocks of {block:g}: coll/s (crossings, stale, refiled, re-timings per collision)",
                     "; ".join(cells)))


def write_results(rows, sizes, costs, peer, rates):
    width = max(len(r[0]) for r in rows)
    print("\n".join(f"{a:<{width}}  {b}" for a, b in rows))
    table = "\n".join(["| case | result |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows])
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_md.md").write_text(
        f"# confgas.md benchmark\n\n{table}\n\nMachine: {os.cpu_count()} cores shared with other jobs (load "
        f"average {os.getloadavg()[0]:.1f} at the end); one core used; CPU time of each process.\n")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.semilogx(sizes, costs, "o-", label="confgas.md")
    ax.semilogx(sizes, peer, "s--", label="C peer (edmd_peer.c)")
    ax.set(xlabel="N (n = 0.05, alpha = 1)", ylabel="cost per collision (us)", ylim=(0, 1.3 * max(costs + peer)))
    if rates:
        ax.set_title("confgas.md at N = 2000: " + ", ".join(f"{c} {o / p:.2f}x {name}" for (c, name), (o, p)
                                                           in rates.items()), fontsize=6)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(RESULTS / "bench_md.png", dpi=120)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N up to 1e5, one repeat")
    parser.add_argument("--scaling", action="store_true", help="only the cost per collision against N")
    args = parser.parse_args()
    rows, repeats, rates = [], 1 if args.quick else 3, {}
    sizes = [10**3, 10**4, 10**5] + ([] if args.quick else [10**6])
    EDMD.random(1000, 0.05, 1.0, seed=1).run(100)  # load the kernels
    if args.scaling:
        costs, peer = cost_vs_n(sizes, rows)
        profile(sizes, rows)
        write_results(rows, sizes, costs, peer, rates)
        return
    n, tau = 2000, 200
    pos, vel, box = random_state(n, 0.05, 1.0, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        exes = {name: build_peer(tmp, name) for name in PEERS}
        state = Path(tmp) / "state.bin"
        np.concatenate([pos.ravel(), vel.ravel()]).tofile(state)
        best = {}
        for _ in range(repeats):
            for case, (alpha, delta) in CASES.items():
                r, t_end = confgas_rate(pos, vel, box, alpha, delta, tau * n // 2, n // 4)
                best.setdefault((case, "confgas"), []).append((r, t_end))
                for name, exe in exes.items():
                    for cell in PEER_CELLS:
                        rate = peer_rate(exe, state, n, box, alpha, delta, tau * n // 2, cell)
                        best.setdefault((case, name, cell), []).append(rate)
        # same cell size, same trajectory as edmd_peer.c: the final temperatures agree to the last digit
        same_cell = PEER_CELLS[2]
        t_same = confgas_rate(pos, vel, box, *CASES["seed run"], tau * n // 2, n // 4, same_cell)[1]
        dense = []
        dense_rows(exes["edmd_peer"], tmp, dense)
    for case in CASES:
        ours, t_ours = max(best[(case, "confgas")])
        cells = []
        for name in PEERS:
            cell, (peer, t_peer) = max(((c, max(best[(case, name, c)])) for c in PEER_CELLS), key=lambda x: x[1][0])
            cells.append(f"{name} {peer:.3g} (cell {cell}, ratio {ours / peer:.2f}, T/T0 {t_peer:.4g})")
            rates[case, name] = (ours, peer)
        rows.append((f"{case}: N = 2000, n = 0.05, tau 0 -> {tau}",
                     f"confgas {ours:.3g} coll/s (T/T0 at the end {t_ours:.4g}); " + "; ".join(cells)))
    rows.append((f"seed run at cell size {same_cell} (confgas, edmd_peer)",
                 f"T/T0 at the end {t_same:.10g} / {max(best[('seed run', 'edmd_peer', same_cell)])[1]:.10g}"))
    cooling_blocks(pos, vel, box, rows)
    rows += dense

    costs, peer = cost_vs_n(sizes, rows)
    profile(sizes, rows)

    md = seed_scene()
    md["plots"] = []
    with tempfile.TemporaryDirectory() as tmp:
        timing = {}
        for rep in range(repeats):  # best of the interleaved repeats: CPU time still varies with the load
            for label, every in (("sampled", md["sample_every"]), ("3 samples", 200.0)):
                t = time.process_time()
                run_scene({"md": {**md, "sample_every": every}}, Path(tmp) / f"{label.replace(' ', '')}{rep}",
                          progress=False)
                timing[label] = min(timing.get(label, np.inf), time.process_time() - t)
        share = 1 - timing["3 samples"] / timing["sampled"]
        rows.append(("seed scene, samples every tau = 0.25 (1601)",
                     f"{timing['sampled']:.2f} s, with 3 samples {timing['3 samples']:.2f} s: "
                     f"sampling {100 * share:.1f} %"))
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "confgas.md", "seed", "--out", str(Path(tmp) / "seed"), "--quiet"],
                       check=True, capture_output=True)
        rows.append(("python -m confgas.md seed (Figs. 5-8 + T, one run)", f"{time.perf_counter() - t:.1f} s wall"))

    write_results(rows, sizes, costs, peer, rates)


if __name__ == "__main__":
    main()
