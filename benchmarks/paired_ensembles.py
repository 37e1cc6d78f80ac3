"""Two ensembles of the same MD seeds with different PDEs, compared seed by seed.

    .venv/bin/python benchmarks/paired_ensembles.py RUN_A RUN_B [--names fh deterministic] [--late 100]

RUN_A, RUN_B: output folders of two sweeps over ``spontaneous.seed`` (e.g. the scenes
``ensemble_spontaneous_fh`` and ``ensemble_spontaneous`` with ``time_axis = "energy"``), whose MD runs are
the same trajectories.  On the seeds where both PDEs completed: the late (tau >= ``--late``) ensemble mean
of |A(k_min)| of the MD, A and B with the paired z of each against the MD, the largest paired z of A - B
over tau, and the late spreads over seeds.  Writes ``benchmarks/results/paired_<a>_<b>.md``.
"""

import argparse
import math
import re
from pathlib import Path

import numpy as np
from timing import write_table

from confgas.analysis import ensemble
from confgas.analysis.modes import FIELDS


def points(folder):
    """{seed: run file} of a sweep's points."""
    return {int(re.search(r"_(\d+)$", p.parent.name).group(1)): p for p in Path(folder).glob("sweep/*/run.h5")}


def complete(path):
    try:
        ensemble.collect([path])
        return True
    except ValueError:                  # its PDE stopped early
        return False


def paired_z(diff):
    """Mean over seeds (axis 0) over its standard error."""
    return diff.mean(axis=0) / (diff.std(axis=0, ddof=1) / math.sqrt(diff.shape[0]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs=2)
    parser.add_argument("--names", nargs=2, default=["fh", "deterministic"])
    parser.add_argument("--late", type=float, default=100.0)
    args = parser.parse_args()
    (a, b), (name_a, name_b) = (points(r) for r in args.runs), args.names
    seeds = sorted(s for s in set(a) & set(b) if complete(a[s]) and complete(b[s]))
    (tau, amp_a, _), (tau_b, amp_b, _) = (ensemble.collect([p[s] for s in seeds]) for p in (a, b))
    n = min(len(tau), len(tau_b))
    late = tau[:n] >= args.late
    lines = [f"# {name_a} against {name_b}: the same {len(seeds)} MD seeds, seed by seed", "",
             f"Runs: `{args.runs[0]}` ({name_a}), `{args.runs[1]}` ({name_b}); seeds where both PDEs completed: "
             f"{', '.join(map(str, seeds))}.", "",
             f"Late means (tau >= {args.late:g}) of |A(k_min)| (paired z against the MD), the largest paired z of "
             f"{name_a} - {name_b} over every tau (and its tau), late spreads over seeds.", "",
             f"| k | field | MD | {name_a} (z) | {name_b} (z) | {name_a} - {name_b}: max z (tau) | "
             f"spread MD / {name_a} / {name_b} |", "|---|---|---|---|---|---|---|"]
    for d in "xy":
        md, pa, pb = amp_a[d]["md"][:, :n], amp_a[d]["pde"][:, :n], amp_b[d]["pde"][:, :n]
        if not np.allclose(md, amp_b[d]["md"][:, :n]):
            raise ValueError("the two sweeps' MD runs differ: not the same seeds and system")
        z_ab = paired_z(pa - pb)
        for f, field in enumerate(FIELDS):
            late_of = [x[:, late, f].mean(axis=1) for x in (md, pa, pb)]
            za, zb = (paired_z(x - late_of[0]) for x in late_of[1:])
            j = int(np.nanargmax(np.abs(z_ab[:, f])))
            spread = " / ".join(f"{x[:, late, f].std(axis=0, ddof=1).mean():.4f}" for x in (md, pa, pb))
            lines.append(f"| {d} | {field} | {late_of[0].mean():.4f} | {late_of[1].mean():.4f} ({za:+.1f}) | "
                         f"{late_of[2].mean():.4f} ({zb:+.1f}) | {z_ab[j, f]:+.1f} ({tau[j]:.1f}) | {spread} |")
    write_table(f"paired_{name_a}_{name_b}.md", lines)


if __name__ == "__main__":
    main()
