"""Cost of the Enskog equations in the nonlinear PDE (docs/enskog.md#nonlinear-equations) beside the dilute ones,
measured in the same run: one right-hand side of ``spectral`` and ``weno`` (all parts) on the seed's clustering
state (alpha = 0.7, random fields of rms 0.2 on the 10 l box), and the per-cell coefficients alone
(:meth:`confgas.pde.transport.LocalTransport.fill`), at n sigma^2 = 0.05 against the dilute table.

    .venv/bin/python benchmarks/bench_enskog_pde.py [--grids 64 128 256]

Writes ``benchmarks/results/bench_enskog_pde.md``; only the ratios carry over between machines.
"""

import argparse
import sys

import numpy as np
from timing import best_of, write_table

from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde import equations as eq
from confgas.theory import D_FAR, TransportTable


def timings(table, n):
    """Best-of-7 wall ms of (spectral RHS, weno RHS, coefficients) on n^2 with ``table``."""
    grid = make_grid([10.0, 10.0], (n, n))
    state = initial.random_fields(grid, 0.2, 2.0, seed=1)
    out = {}
    for scheme in ("spectral", "weno"):
        pde = ConfinedGasPDE(0.7, 0.02, scheme=scheme, table=table)
        u = pde.project(state).data
        rhs = pde.make_rhs(grid)
        out[scheme] = 1e3 * best_of(lambda: rhs(u, 0.0), repeat=7, warm=True)
    prim, coef = np.empty((4, n, n)), np.empty((eq.N_COEF, n, n))
    eq.primitives(u, prim)
    out["coefficients"] = 1e3 * best_of(lambda: pde.transport.fill(prim, 0.02, coef), repeat=7, warm=True)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[64, 128, 256])
    args = parser.parse_args()
    tables = {"dilute": TransportTable(0.7, delta_range=(0.0, D_FAR)),
              "enskog": TransportTable(0.7, delta_range=(0.0, D_FAR), density=0.05)}
    lines = ["# Cost of the Enskog equations in the PDE (benchmarks/bench_enskog_pde.py)", "",
             "alpha = 0.7, random fields (rms 0.2, |k| <= 2/l) on a 10 l box; best of 7 wall ms per call, the two "
             "models alternately in one process (n sigma^2 = 0.05 for Enskog).", "",
             "| grid | part | dilute ms | Enskog ms | Enskog/dilute |", "|---|---|---|---|---|"]
    for n in args.grids:
        got = {model: timings(table, n) for model, table in tables.items()}
        for part in got["dilute"]:
            d, e = got["dilute"][part], got["enskog"][part]
            lines.append(f"| {n}^2 | {part} | {d:.2f} | {e:.2f} | {e / d:.2f} |")
            print(lines[-1], flush=True)
    write_table("bench_enskog_pde.md", lines)


if __name__ == "__main__":
    sys.exit(main())
