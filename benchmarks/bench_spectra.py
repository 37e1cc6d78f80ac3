"""Fourier components of the MD fields at many wavevectors: the non-uniform FFT against the direct sum, and
against the MD that produces the samples, in the same run.

    .venv/bin/python benchmarks/bench_spectra.py [--N 20000] [--harmonics 14] [--tau 0.25]

N disks at n = 0.05, the modes of :func:`confgas.md.spectra.lattice` up to ``harmonics`` (|m| <= h: K of
them), (a) :class:`confgas.md.spectra.Spectra` (the plan made once, as a trajectory does), (b) the
direct sum (numpy, complex exponentials in blocks of 64 modes), (c) the EDMD run of ``tau`` collisions
per particle between two samples (alpha = 1). Best of three wall times each. Writes
``benchmarks/results/bench_spectra.md``.
"""

import argparse
import math

import numpy as np
from timing import best_of, write_table

from confgas.md import EDMD
from confgas.md.spectra import SINGLE_EPS, Spectra, lattice


def direct(pos, vel, box, m):
    k = 2 * math.pi * m / box
    e = 0.5 * np.sum(vel * vel, axis=1)
    out = np.empty((len(m), 4), dtype=complex)
    for lo in range(0, len(m), 64):
        phase = np.exp(-1j * (pos @ k[lo:lo + 64].T))
        out[lo:lo + 64] = np.stack([phase.sum(0), vel[:, 0] @ phase, vel[:, 1] @ phase, e @ phase], axis=1)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=20000)
    ap.add_argument("--harmonics", type=int, default=14)
    ap.add_argument("--tau", type=float, default=0.25)
    ap.add_argument("--eps", type=float, nargs="+", default=[1e-9, 1e-6, 1e-5])
    args = ap.parse_args()
    sim = EDMD.random(args.N, 0.05, 1.0, seed=1)
    sim.run(args.N)                                    # warm the kernels, relax the start
    box = sim.box
    m = lattice(box, 2 * math.pi / box * args.harmonics)
    pos, vel = sim.state()
    ref = direct(pos, vel, box, m)
    t_direct = best_of(lambda: direct(*sim.state(), box, m))
    step = int(args.tau * args.N / 2)
    t_md = best_of(lambda: sim.run(step))
    lines = [f"N = {args.N}, n = 0.05, K = {len(m)} modes (|m| <= {args.harmonics}), one sample every tau = "
             f"{args.tau:g} ({step} collisions); best of 3, wall seconds on this machine, same run", "",
             "| what | seconds | / direct sum | / EDMD between two samples | max error / N |", "|---|---|---|---|---|",
             f"| direct sum (numpy) | {t_direct:.4f} | 1 | {t_direct / t_md:.2f} | |",
             f"| EDMD between two samples | {t_md:.4f} | {t_md / t_direct:.3f} | 1 | |"]
    for eps in args.eps:
        spectra = Spectra(box, m, eps=eps)
        err = np.abs(spectra(pos, vel) - ref).max() / args.N
        t = best_of(lambda: spectra(*sim.state()))   # noqa: B023 - timed right here
        label = f"NUFFT, eps = {eps:g}{' (single)' if eps >= SINGLE_EPS else ''} (plan reused)"
        lines.append(f"| {label} | {t:.4f} | {t / t_direct:.3f} | {t / t_md:.2f} | {err:.1e} |")
    write_table("bench_spectra.md", lines)


if __name__ == "__main__":
    main()
