"""Error against run time for the nonlinear PDE solver (confgas.pde).

    .venv/bin/python benchmarks/bench_pde.py [--quick]

Prints Markdown tables and writes ``benchmarks/results/bench_pde.{md,png}``:

* compile time (cold Numba cache) and start-up time (cached kernels), each in a fresh interpreter;
* small amplitude (Fig. 4 case, amplitudes 0.01 x the seed's): error against the linear theory
  ``confgas.theory.linear_modes`` to s = 100, for {fd, spectral} x {runge-kutta, imex} x grids x
  tolerances; stepping time only (py-pde's solver profiler, compile time apart);
* large amplitude (10 x the seed's, nonlinear) to s = 50: error of the k and 2k mode amplitudes
  against a converged spectral reference (64^2, tolerance 1e-13);
* stiffness: k = 2 (32^2) and Fig. 4 at 128^2, steps and mean step of RK against IMEX;
* the largest amplitude at which the Fig. 4 modes follow the linear theory within 1 %;
* research grids (``--only-scale``): the nonlinear case of issue 8 (alpha = 0.8,
  Delta*(0) = 0.02, box 20 l, a density mode along x and a shear mode along y of amplitude 0.2,
  s = 0 ... 20) on 64^2 ... 512^2 for every solver and tableau at several tolerances: steps,
  stepping time and the error of the mode amplitudes at s = 20 against a tight reference,
  the cost per step against N (with the N^2 log N line), and the peer ``peer_spectral.py``
  (scipy DOP853 + numpy FFT) in the same run, after the largest stable fixed step on a uniform
  flow; written to ``results/bench_pde_scale.{md,png}`` (``--only-step-limit`` redoes that
  section alone in the file).
"""

import argparse
import contextlib
import dataclasses
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

sys.path.insert(0, str(Path(__file__).parent))   # peer_spectral
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from pde import trackers  # noqa: E402

from confgas.pde import ConfinedGasPDE, imex, initial, make_grid, mode_amplitudes  # noqa: E402
from confgas.theory import linear_modes  # noqa: E402

RESULTS = Path(__file__).parent / "results"
ALPHA, D0, K = 0.9, 1e-3, 0.2
SEED_AMPS = dict(rho=1e-3, w_par=1e-3, w_perp=1e-4, theta=-1e-3)   # seed Fig. 4
START = """import time; t0 = time.perf_counter()
import numpy as np
from confgas.pde import ConfinedGasPDE, initial, make_grid
t1 = time.perf_counter()
out = []
for scheme in ("fd", "spectral"):
    pde = ConfinedGasPDE(0.9, 1e-3, scheme=scheme)
    grid = make_grid([31.4159, 31.4159], (32, 32))
    state = initial.with_modes(grid, [dict(k=2 * np.pi / 31.4159, rho=1e-3)])
    pde.solve(state, 0.1, tracker=None, dt=0.01, adaptive=False)
    pde.solve(state, 0.1, tracker=None, dt=0.01, adaptive=False, solver="imex")
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)"""


def fresh_process(cache_dir):
    """(import seconds, seconds to the first steps of all schemes and solvers) in a new process."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    out = subprocess.run([sys.executable, "-c", START], env=env, capture_output=True, text=True, check=True)
    return [float(v) for v in out.stdout.split()]


def evolve(scheme, solver, n, tol, amps, s, wavevectors, k=K, alpha=ALPHA, d0=D0):
    """Mode amplitudes (len(s), len(wavevectors), 4), stepping seconds and solver info."""
    pde = ConfinedGasPDE(alpha, d0, scheme=scheme)
    grid = make_grid([2 * np.pi / k] * 2, (n, n))
    state = pde.project(initial.with_modes(grid, [dict(k=k, **amps)]))
    got = []
    tracker = trackers.CallbackTracker(lambda f, t: got.append(mode_amplitudes(f.data, grid, wavevectors)),
                                       interrupts=s[1] - s[0])
    _, info = pde.solve(state, s[-1], tracker=[tracker], solver=solver, adaptive=True, tolerance=tol,
                        ret_info=True)
    return np.array(got[: len(s)]), info["controller"]["profiler"]["solver"], info["solver"]


def rel_error(got, ref):
    """max over samples and fields of |got - ref|, relative to each field's max |ref|."""
    return float((np.abs(got - ref).max(axis=0) / np.abs(ref).max(axis=0)).max())


def sweep(label, amps, s, wavevectors, reference, grids, tols):
    rows = []
    for scheme in ("fd", "spectral"):
        for solver in ("runge-kutta", "imex"):
            for n in grids:
                for tol in tols:
                    got, seconds, info = evolve(scheme, solver, n, tol, amps, s, wavevectors)
                    err = rel_error(got, reference)
                    rows.append((label, scheme, solver, n, tol, err, seconds, info["steps"]))
                    print(f"| {label} | {scheme} | {solver} | {n} | {tol:.0e} | {err:.2e} | {seconds:.3f} | "
                          f"{info['steps']} |", flush=True)
    return rows


def lookup_section():
    """Cost per cell and error of the per-evaluation resampled coefficient table
    (:func:`confgas.pde.transport.local_coefficients`) on 1024^2 cells, beside the direct table
    lookup (:func:`confgas.theory.lookup.coefficients_many`) in the same run."""
    from confgas.pde import transport
    from confgas.theory import TransportTable, lookup
    lines = ["## Transport coefficients per cell (1024^2 cells)", "",
             "Resampled table (`confgas.pde.transport`) against the direct lookup, same cells, same run.  Error: "
             "max over cells and the five prefactors of |resampled - direct| / max(|direct|, 0.1 x scale).", "",
             "| alpha | Delta*_H | T~ range | resampled [ns/cell] | direct [ns/cell] | ratio | max error |",
             "|---|---|---|---|---|---|---|"]
    rng = np.random.default_rng(1)
    for alpha, d_h, (t_lo, t_hi) in ((0.8, 0.02, (0.5, 2.0)), (0.7, 0.05, (2.5e-3, 4.0)), (0.9, 1e-3, (0.9, 1.1))):
        kd = TransportTable(alpha, delta_range=(0.0, 2.0)).kernel_data
        prim = np.ones((4, 1024, 1024))
        prim[0] = rng.uniform(0.5, 2.0, prim[0].shape)
        prim[3] = np.exp(rng.uniform(np.log(t_lo), np.log(t_hi), prim[3].shape))
        coef = np.empty((5, *prim.shape[1:]))
        transport.local_coefficients(prim, d_h, kd, coef)
        t0 = time.perf_counter()
        for _ in range(3):
            transport.local_coefficients(prim, d_h, kd, coef)
        fast = (time.perf_counter() - t0) / 3 / prim[0].size
        d = (d_h / np.sqrt(prim[3])).ravel()
        t0 = time.perf_counter()
        vals, _ = lookup.coefficients_many(*kd, d)
        slow = (time.perf_counter() - t0) / d.size
        n, t = prim[0].ravel(), prim[3].ravel()
        st = np.sqrt(t)
        ref = np.array([st * vals[:, 3], 0.5 * st * vals[:, 4], 0.5 * t * st * vals[:, 5] / n,
                        0.5 * n * n * t * st * vals[:, 2], 0.5 * vals[:, 6] * n * t])
        scale = np.maximum(np.abs(ref), 0.1 * np.abs(ref).max(axis=1, keepdims=True))
        err = float((np.abs(coef.reshape(5, -1) - ref) / scale).max())
        lines.append(f"| {alpha} | {d_h:g} | [{t_lo:g}, {t_hi:g}] | {fast * 1e9:.1f} | {slow * 1e9:.1f} | "
                     f"{slow / fast:.0f}x | {err:.1e} |")
        print(lines[-1], flush=True)
    return lines


SCALE = dict(alpha=0.8, d0=0.02, box=20.0, amplitude=0.2, t_end=20.0)


def scale_case(n):
    """(pde, initial state, tracked wavevectors) of the research-grid case on n^2."""
    k = 2 * np.pi / SCALE["box"]
    pde = ConfinedGasPDE(SCALE["alpha"], SCALE["d0"])
    grid = make_grid([SCALE["box"]] * 2, (n, n))
    a = SCALE["amplitude"]
    state = pde.project(initial.with_modes(grid, [dict(k=(k, 0), rho=a), dict(k=(0, k), w_perp=a)]))
    return pde, state, [(k, 0), (0, k), (2 * k, 0), (k, k), (3 * k, 0)]


@contextlib.contextmanager
def bare_l0(tableau, bare=True):
    """With ``bare``, IMEX ``tableau`` without the density diffusion in L0 (the solver before
    it: L0 the exact linearisation at every wavenumber)."""
    if not bare:
        yield
        return
    saved = imex.TABLEAUX[tableau]
    imex.TABLEAUX[tableau] = dataclasses.replace(saved, density_diffusion=False)
    try:
        yield
    finally:
        imex.TABLEAUX[tableau] = saved


def scale_run(n, solver, tableau, tol, bare=False):
    """Final amplitudes, stepping seconds, steps and peak memory growth [MB] of one run (with
    ``bare``, see :func:`bare_l0`)."""
    import tracemalloc
    pde, state, probes = scale_case(n)
    options = dict(tableau=tableau) if solver == "imex" else {}
    with bare_l0(tableau, bare):
        pde.solve(state, 0.05, tracker=None, solver=solver, adaptive=True, tolerance=tol, **options)   # warm-up
        tracemalloc.start()
        final, info = pde.solve(state, SCALE["t_end"], tracker=None, solver=solver, adaptive=True, tolerance=tol,
                                ret_info=True, **options)
        peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
        tracemalloc.stop()
    return (mode_amplitudes(final.data, state.grid, probes), info["controller"]["profiler"]["solver"],
            info["solver"]["steps"], peak)


def scale_section(quick, peer_only=False):
    """The research-grid benchmark (module docstring); returns the Markdown lines (only the peer
    comparison with ``peer_only``)."""
    import peer_spectral
    grids = [] if peer_only else [64, 128] if quick else [64, 128, 256, 512]
    # (solver, tableau, tolerances, largest grid, bare L0): tolerances that reach ~1e-6 of the amplitude
    runs = [("imex", "ark4", [2e-6], 128, False), ("imex", "ars443", [6e-7], 256, False),
            ("imex", "ext4", [5e-7], 512, True), ("imex", "ext4", [5e-7], 512, False),
            ("imex", "ext5", [1e-6, 2e-6], 512, False), ("runge-kutta", None, [2e-7], 64, False)]
    ref = scale_run(128, "imex", "ark4", 1e-11)[0]
    check = scale_run(96, "imex", "ark4", 1e-11)[0]
    a = SCALE["amplitude"]
    lines = ["## Research grids: the nonlinear case of issue 8", "",
             "alpha = 0.8, Delta*(0) = 0.02, box 20 l, rho mode along x + w_perp mode along y, amplitude 0.2 "
             "each, s = 0 ... 20, spectral scheme.  Error: max over the fields of the modes k, k_y, 2k, (k, k), 3k "
             "at s = 20 against ARK4 at tolerance 1e-11 on 128^2, relative to the amplitude; the reference is "
             f"spatially converged (96^2 against 128^2: {np.abs(check - ref).max() / a:.1e}).  Memory: peak "
             "Python allocations during the solve (tracemalloc).  Stepping: CPU seconds of the solver (py-pde's "
             "profiler, process time), which other load on the machine does not inflate.", "",
             "| grid | solver | tolerance | steps | stepping [s] | s per step | error / amplitude | memory [MB] |",
             "|---|---|---|---|---|---|---|---|"]
    rows = []
    for n in grids:
        for solver, tableau, tols, n_max, bare in runs:
            if n > n_max:
                continue
            for tol in tols:
                amps, seconds, steps, peak = scale_run(n, solver, tableau, tol, bare)
                err = np.abs(amps - ref).max() / a
                label = f"imex {tableau}" if tableau else "rk45 (py-pde)"
                label += ", L0 without density diffusion" if bare else ""
                rows.append((n, label, tol, steps, seconds, err))
                lines.append(f"| {n}^2 | {label} | {tol:.0e} | {steps} | {seconds:.2f} | {seconds / steps:.4f} | "
                             f"{err:.1e} | {peak:.0f} |")
                print(lines[-1], flush=True)
    peer_rows = []
    for n in ([32] if quick else [32, 64]):
        pde, state, probes = scale_case(n)
        u_end, seconds, nfev = peer_spectral.solve(SCALE["alpha"], SCALE["d0"], state.data, [SCALE["box"]] * 2,
                                                   SCALE["t_end"], 2e-7)
        err = np.abs(mode_amplitudes(u_end, state.grid, probes) - ref).max() / a
        ours = scale_run(n, "imex", imex.DEFAULT_TABLEAU, 2e-7)
        peer_rows.append((n, seconds, nfev, err, ours[1], np.abs(ours[0] - ref).max() / a))
    lines += ["", "Peer in the same run (`peer_spectral.py`: scipy DOP853 + numpy FFT, whole-array numpy "
              f"right-hand side, atol 2e-7) against confgas IMEX {imex.DEFAULT_TABLEAU} (the default) at tolerance "
              "2e-7:", "",
              "| grid | peer [s] | peer RHS evaluations | peer error | confgas [s] | confgas error | speed-up |",
              "|---|---|---|---|---|---|---|"]
    lines += [f"| {n}^2 | {ps:.2f} | {nf} | {pe:.1e} | {cs:.2f} | {ce:.1e} | {ps / cs:.1f}x |"
              for n, ps, nf, pe, cs, ce in peer_rows]
    if rows:
        plot_scale(rows, peer_rows)
    return lines


def transforms_section(grids, backends, reference_file, tol=1e-6):
    """The research-grid case at ``tol`` (ext5, the default) on each of ``grids`` with each transform backend of
    ``backends`` (None: the package's default): steps, right-hand sides, real transforms of one field, wall and CPU
    seconds of the solve, its CPU time in units of one scipy ``rfft2`` of one field of the grid (best wall time of
    100 before and 100 after the solve) measured in the same run ("rfft2-times", which carry over between machines
    better than seconds; CPU time, which a busy machine inflates less than wall time, by the shared caches only),
    and the error at s = 20
    against the tight reference of :func:`scale_section` (computed once, cached in ``reference_file``)."""
    import inspect
    import json

    import scipy.fft as sfft
    from timing import best_of
    path = Path(reference_file)
    if path.exists():
        ref = np.array(json.loads(path.read_text()))
        ref = ref[..., 0] + 1j * ref[..., 1]
    else:
        ref = scale_run(128, "imex", "ark4", 1e-11)[0]
        path.write_text(json.dumps(np.stack([ref.real, ref.imag], axis=-1).tolist()))
    has_backends = "transforms" in inspect.signature(ConfinedGasPDE).parameters
    lines = ["| grid | transforms | steps | RHS | real transforms | wall [s] | CPU [s] | rfft2 [ms] | "
             "rfft2-times | error / amplitude |", "|---|---|---|---|---|---|---|---|---|---|"]
    print("\n".join(lines), flush=True)
    for n in grids:
        for backend in backends:
            pde, state, probes = scale_case(n)
            if has_backends:
                pde = ConfinedGasPDE(SCALE["alpha"], SCALE["d0"], **({} if backend is None else
                                                                       dict(transforms=backend)))
            elif backend is not None:
                continue
            disc = pde.discretisation(state.grid)
            counts = dict(rhs=0, fields=0)
            fft, ifft, rate_hat = disc.fft, disc.ifft, pde.rate_hat

            def counted(transform):
                def call(f, *args):
                    counts["fields"] += int(np.prod(f.shape[:-2]))
                    return transform(f, *args)
                return call

            def counted_rate(*args):
                counts["rhs"] += 1
                return rate_hat(*args)

            disc.fft, disc.ifft, pde.rate_hat = counted(fft), counted(ifft), counted_rate
            pde.solve(state, 0.05, tracker=None, solver="imex", adaptive=True, tolerance=tol)   # warm-up
            counts.update(rhs=0, fields=0)
            field = np.random.default_rng(1).random((n, n))
            peer = best_of(lambda: sfft.rfft2(field, workers=1), 100 if n < 512 else 20, warm=True)   # noqa: B023
            wall, cpu = time.perf_counter(), time.process_time()
            final, info = pde.solve(state, SCALE["t_end"], tracker=None, solver="imex", adaptive=True, tolerance=tol,
                                    ret_info=True)
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            peer = min(peer, best_of(lambda: sfft.rfft2(field, workers=1), 100 if n < 512 else 20))   # noqa: B023
            err = np.abs(mode_amplitudes(final.data, state.grid, probes) - ref).max() / SCALE["amplitude"]
            name = getattr(disc, "transforms", None)
            lines.append(f"| {n}^2 | {getattr(name, 'name', 'scipy')} | {info['solver']['steps']} | {counts['rhs']} | "
                         f"{counts['fields']} | {wall:.2f} | {cpu:.2f} | {1e3 * peer:.3f} | {cpu / peer:.0f} | "
                         f"{err:.1e} |")
            print(lines[-1], flush=True)
    return lines


def step_limit_section(k=12.6, methods=("ars443", "ark4", "ext4", "ext5")):
    """The largest stable fixed step of each IMEX method (and, where L0 diffuses the density, of
    the method without it) for a perturbation at wavenumber ``k`` (the top of a 128^2 grid
    of side 20) on a uniform state moving at speed w: the real solver on an 8^2 grid of side
    2 pi/k, unstable where the k-mode of a 1e-9 perturbation grows 10x in ten steps (every mode at
    this k is damped in the equations)."""
    from confgas.pde import mode_amplitudes as modes
    steps = 0.025 * 2 ** (np.arange(17) / 2)   # 0.025 ... 6.4
    lines = ["## What limits the step on fine grids", "", step_limit_section.__doc__.split("\n\n")[0].replace(
        "\n   ", ""), "", "| method | " + " | ".join(f"w = {w}" for w in (0.0, 0.25, 0.5, 1.0)) + " |",
        "|---|---|---|---|---|"]
    pde = ConfinedGasPDE(SCALE["alpha"], SCALE["d0"])
    grid = make_grid([2 * np.pi / k] * 2, (8, 8))
    homogeneous = initial.with_modes(grid, [])
    pert = initial.with_modes(grid, [dict(k=k, rho=1e-9, w_par=1e-9, theta=1e-9)]).data - homogeneous.data
    for name in methods:
        for bare in (False, True) if imex.TABLEAUX[name].density_diffusion else (False,):
            row = []
            for w in (0.0, 0.25, 0.5, 1.0):
                base = initial.from_primitives(grid, 0.0, w, 0.0, 0.0).data
                stable = 0.0
                for dt in steps:
                    state = homogeneous.copy()
                    state.data[...] = base + pert
                    start = np.abs(modes(state.data, grid, [(k, 0)])).max()
                    try:
                        with bare_l0(name, bare):
                            out = pde.solve(state, 10 * dt, tracker=None, solver="imex", adaptive=False, dt=dt,
                                            tableau=name)
                        grown = np.abs(modes(out.data, grid, [(k, 0)])).max() > 10 * start
                    except Exception:
                        grown = True
                    if grown:
                        break
                    stable = dt
                row.append(f"{stable:.3g}" if stable < steps[-1] else f">= {steps[-1]:.3g}")
            lines.append(f"| {name}{', L0 without density diffusion' if bare else ''} | " + " | ".join(row) + " |")
            print(lines[-1], flush=True)
    return lines


def plot_scale(rows, peer_rows):
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    labels = sorted({r[1] for r in rows})
    for i, label in enumerate(labels):
        for n, marker in zip((64, 128, 256, 512), "osD^"):
            pts = sorted((r[4], r[5]) for r in rows if r[1] == label and r[0] == n)
            if pts:
                ax1.loglog(*zip(*pts), marker=marker, color=f"C{i}", ls="-", lw=0.8, label=f"{label} {n}^2")
        best = {}
        for r in rows:
            if r[1] == label and r[5] <= 1e-6:
                best[r[0]] = min(best.get(r[0], np.inf), r[4])
        if best:
            ns = sorted(best)
            ax2.loglog(ns, [best[n] for n in ns], "o-", color=f"C{i}", label=f"{label} (error <= 1e-6)")
    if peer_rows:
        ax1.loglog([p[1] for p in peer_rows], [p[3] for p in peer_rows], "kx", label="peer DOP853")
        ax2.loglog([p[0] for p in peer_rows], [p[1] for p in peer_rows], "kx-", label="peer DOP853")
    ns = np.array([64, 512])
    ref_time = min((r[4] for r in rows if r[0] == 64), default=1.0)
    ax2.loglog(ns, ref_time * (ns / 64) ** 2 * np.log(ns) / np.log(64), "k--", lw=0.8, label="N^2 log N")
    ax1.axhline(1e-6, color="k", lw=0.6, ls=":")
    ax1.set_xlabel("stepping time [s]")
    ax1.set_ylabel("error / amplitude at s = 20")
    ax1.legend(fontsize=6, ncol=2)
    ax2.set_xlabel("N (grid N^2)")
    ax2.set_ylabel("stepping time to error <= 1e-6 [s]")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "bench_pde_scale.png", dpi=110)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="fewer grids and tolerances")
    parser.add_argument("--only-scale", action="store_true", help="only the research-grid section")
    parser.add_argument("--only-peer", action="store_true", help="only the peer comparison of that section")
    parser.add_argument("--only-transforms", action="store_true",
                        help="only the cost of the research-grid case in rfft2-times (printed, not written)")
    parser.add_argument("--grids", type=int, nargs="+", default=[32, 64, 128, 256], help="with --only-transforms")
    parser.add_argument("--backends", nargs="+", default=["default"],
                        help="with --only-transforms: transform backends ('default': the package's choice)")
    parser.add_argument("--reference", default=str(Path(tempfile.gettempdir()) / "confgas_scale_reference.json"),
                        help="with --only-transforms: cache of the reference amplitudes")
    parser.add_argument("--only-step-limit", action="store_true",
                        help="only the step-limit section, replaced in results/bench_pde_scale.md")
    args = parser.parse_args()
    RESULTS.mkdir(exist_ok=True)
    if args.only_step_limit:
        path = RESULTS / "bench_pde_scale.md"
        text = path.read_text()
        start = text.index("## What limits the step on fine grids")
        end = text.index("\n## ", start + 1) + 1
        path.write_text(text[:start] + "\n".join(step_limit_section()) + "\n\n" + text[end:])
        return
    if args.only_transforms:
        transforms_section(args.grids, [None if b == "default" else b for b in args.backends], args.reference)
        return
    if args.only_peer:
        print("\n".join(scale_section(args.quick, peer_only=True)))
        return
    if args.only_scale:
        lines = ["# PDE benchmark: research grids (confgas.pde)", "", *lookup_section(), "", *step_limit_section(), "",
                 *scale_section(args.quick)]
        (RESULTS / "bench_pde_scale.md").write_text("\n".join(lines) + "\n")
        print("\n".join(lines))
        return
    lines = ["# PDE benchmark (confgas.pde)", "",
             f"Machine: {os.cpu_count()} cores (shared); times are wall seconds of stepping (py-pde's solver "
             "profiler), compile apart.  Fig. 4 case: alpha = 0.9, Delta*(0) = 1e-3, k = 0.2, box 2 pi/k.", ""]

    # ---- compile and start-up
    with tempfile.TemporaryDirectory() as cache:
        cold = fresh_process(cache)
        warm = fresh_process(cache)
    lines += ["## Compile and start-up (fresh interpreter, fd + spectral, RK + IMEX, 32^2)", "",
              "| cache | import [s] | build PDEs and take the first steps [s] |", "|---|---|---|",
              f"| cold (compile) | {cold[0]:.2f} | {cold[1]:.2f} |",
              f"| warm (cached kernels) | {warm[0]:.2f} | {warm[1]:.2f} |", ""]
    print("\n".join(lines[-6:]), flush=True)

    grids = [16, 32] if args.quick else [16, 32, 64]
    head = ["| case | scheme | solver | grid | tolerance | rel. error | stepping [s] | steps |",
            "|---|---|---|---|---|---|---|---|"]

    # ---- small amplitude vs linear theory
    s_lin = np.linspace(0, 100, 51)
    amps = {f: 0.01 * a for f, a in SEED_AMPS.items()}
    m = linear_modes(alpha=ALPHA, delta_star0=D0, k=K, s=s_lin, **amps)
    ref_lin = m.amplitudes()[:, None, :]
    print("\n".join(head))
    rows = sweep("linear", amps, s_lin, [(K, 0)], ref_lin, grids, [1e-10, 1e-12, 1e-13])

    # ---- large amplitude vs converged spectral reference
    s_nl = np.linspace(0, 50, 26)
    amps_nl = {f: 10 * a for f, a in SEED_AMPS.items()}
    probes = [(K, 0), (2 * K, 0)]
    ref_nl, _, _ = evolve("spectral", "runge-kutta", 64, 1e-13, amps_nl, s_nl, probes)
    rows += sweep("nonlinear", amps_nl, s_nl, probes, ref_nl, grids, [1e-6, 1e-8, 1e-10])
    lines += ["## Error against stepping time", "",
              "linear: amplitudes 0.01 x seed Fig. 4, s <= 100, error vs `linear_modes` (max over samples and "
              "the four fields, relative to each field's max).  nonlinear: 10 x seed, s <= 50, modes k and 2k vs "
              "spectral 64^2 at tolerance 1e-13.  Tolerance = py-pde's absolute error per step on the O(1) "
              "scaled fields.", ""] + head
    lines += [f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.0e} | {r[5]:.2e} | {r[6]:.3f} | {r[7]} |" for r in rows]

    # ---- stiffness
    lines += ["", "## Stiffness: explicit RK (held by diffusion) against IMEX", "",
              "| case | solver | tolerance | rel. error | stepping [s] | steps | mean dt |",
              "|---|---|---|---|---|---|---|"]
    for case, k, n in (("k = 2, 32^2", 2.0, 32), ("Fig. 4, 128^2", K, 128)):
        s = np.linspace(0, 20, 11)
        amps_s = {f: 0.1 * a for f, a in SEED_AMPS.items()}
        mm = linear_modes(alpha=ALPHA, delta_star0=D0, k=k, s=s, **amps_s)
        ref = mm.amplitudes()[:, None, :]
        for solver, tol in (("runge-kutta", 1e-9), ("imex", 1e-9), ("imex", 1e-11)):
            got, seconds, info = evolve("spectral", solver, n, tol, amps_s, s, [(k, 0)], k=k)
            dt_mean = info["dt_statistics"]["mean"]
            line = (f"| {case} | {solver} | {tol:.0e} | {rel_error(got, ref):.2e} | {seconds:.2f} | {info['steps']} | "
                    f"{dt_mean:.3g} |")
            lines.append(line)
            print(line, flush=True)

    # ---- amplitude limit of the linear theory (Fig. 4)
    lines += ["", "## Amplitude limit of the linear theory, Fig. 4 (spectral 32^2, s <= 300)", "",
              "| amplitude factor (x seed) | rho(0) | rel. error vs linear |", "|---|---|---|"]
    s_a = np.linspace(0, 300, 151)
    factors = [1, 3, 5, 8, 10, 15] if not args.quick else [1, 5, 10]
    errs = []
    for f in factors:
        amps_f = {k_: f * a for k_, a in SEED_AMPS.items()}
        mm = linear_modes(alpha=ALPHA, delta_star0=D0, k=K, s=s_a, **amps_f)
        ref = mm.amplitudes()[:, None, :]
        got, _, _ = evolve("spectral", "runge-kutta", 32, 1e-9 * f, amps_f, s_a, [(K, 0)])
        errs.append(rel_error(got, ref))
        lines.append(f"| {f} | {f * 1e-3:.1e} | {errs[-1]:.2e} |")
        print(lines[-1], flush=True)
    logf, loge = np.log(factors), np.log(errs)
    limit = float(np.exp(np.interp(np.log(0.01), loge, logf))) if errs[-1] > 0.01 > errs[0] else float("nan")
    lines += ["", f"Largest amplitude with <= 1 % deviation from the linear theory: {limit:.2f} x the seed's "
              f"(rho(0) = {limit * 1e-3:.1e}), interpolated in log-log.", ""]

    lines += ["", *lookup_section(), "", *scale_section(args.quick)]
    (RESULTS / "bench_pde.md").write_text("\n".join(lines) + "\n")
    plot(rows, factors, errs)
    print("\n".join(lines[-3:]))


def plot(rows, factors, errs):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, label in zip(axes[:2], ("linear", "nonlinear")):
        for scheme, marker in (("fd", "s"), ("spectral", "o")):
            for solver, color in (("runge-kutta", "C0"), ("imex", "C1")):
                for n, fill in zip((16, 32, 64), ("none", color, "k")):
                    pts = [(r[6], r[5]) for r in rows if r[:4] == (label, scheme, solver, n)]
                    if pts:
                        t, e = zip(*pts)
                        ax.loglog(t, e, marker=marker, color=color, mfc=fill, ls="-", lw=0.8,
                                  label=f"{scheme} {solver} {n}^2")
        ax.set_xlabel("stepping time [s]")
        ax.set_ylabel("relative error")
        ax.set_title(f"{label} (Fig. 4 case)")
    axes[0].legend(fontsize=6, ncol=2)
    axes[2].loglog(factors, errs, "o-")
    axes[2].axhline(0.01, color="k", lw=0.8, ls="--")
    axes[2].set_xlabel("amplitude / seed amplitude")
    axes[2].set_ylabel("nonlinear vs linear, relative")
    axes[2].set_title("linear-theory limit, Fig. 4")
    fig.tight_layout()
    fig.savefig(RESULTS / "bench_pde.png", dpi=110)


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"total {time.perf_counter() - t0:.0f} s")
