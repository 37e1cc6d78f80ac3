"""Movie of a spontaneous-fluctuation comparison: the MD's particles beside the PDE's density
n/n_H and velocity w = u/v0_H fields, one frame per PDE snapshot.

``python -m confgas.analysis movie OUTDIR`` reads the folder a scene with ``[spontaneous]`` wrote
(:mod:`confgas.analysis.spontaneous`, run with ``snapshots = [...]``): ``run.h5`` (the s <-> tau
map of ``compare/spontaneous``), ``md/md.h5`` (particle snapshots) and ``pde/pde_fields.h5`` (the
PDE's snapshots, a py-pde ``FileStorage``).  The MD stores particles only at the scene's
``snapshots``, so the MD panel shows the snapshot nearest in tau; every panel names its own tau.
Lengths in l = 1/(n_H sigma) (MD positions times the number density).  The suffix of the output
picks matplotlib's writer: ``.mp4`` (ffmpeg) or ``.gif`` (Pillow, always there).
"""

import os
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
from matplotlib.animation import FFMpegWriter, PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from tqdm import tqdm

from ..params import check_int, check_positive

WRITERS = {".mp4": FFMpegWriter, ".gif": PillowWriter}


@dataclass(frozen=True)
class Frames:
    """What the movie shows: PDE snapshots and the MD's particle snapshots (lengths in l)."""

    tau: np.ndarray             # (F,) collisions per particle of each PDE snapshot
    density: np.ndarray         # (F, nx, ny) n/n_H
    w: np.ndarray               # (F, 2, nx, ny) u/v0_H(s)
    box: tuple                  # (Lx, Ly)
    md_tau: np.ndarray          # (M,) of the particle snapshots from tau_start on
    md_positions: np.ndarray    # (M, N, 2)


def load_frames(outdir, every=1) -> Frames:
    """The frames of the comparison in ``outdir``: every ``every``-th PDE snapshot."""
    from pde import FileStorage

    from ..pde.storage import snapshots_path

    every = check_int("every", every, 1)
    outdir = Path(outdir)
    fields = snapshots_path(outdir / "pde" / "pde.h5")
    if not fields.is_file():
        raise FileNotFoundError(f"{fields} is missing: the movie needs the PDE snapshots of a spontaneous "
                                "comparison run with snapshots = [tau, ...]")
    with h5py.File(outdir / "run.h5", "r") as h5:
        grp = h5["compare/spontaneous"]
        s_map, tau_map = grp["s"][()], grp["tau"][()]
    with FileStorage(fields, write_mode="readonly") as storage:
        s, data = storage.times[()][::every], storage.data[::every]
        box = tuple(float(b[1] - b[0]) for b in storage.grid.axes_bounds)
    with h5py.File(outdir / "md" / "md.h5", "r") as h5:
        n = int(h5["parameters"].attrs["N"])
        md_box = float(h5["particles/all/box/edges"][0])
        md_tau = 2 * h5["particles/all/position/step"][()] / n       # 2 collisions per collision event
        positions = h5["particles/all/position/value"][()] * (n / md_box**2)   # sigma -> l = 1/(n sigma)
    keep = md_tau >= tau_map[0] - 1e-9
    return Frames(np.interp(s, s_map, tau_map), 1 + data[:, 0], data[:, 1:3], box, md_tau[keep], positions[keep])


def write_movie(frames: Frames, path, fps=8, progress=True) -> Path:
    """Draw ``frames`` (MD particles | n/n_H | |w| with arrows) into ``path`` (.mp4 or .gif),
    written under a temporary name and renamed."""
    path = Path(path)
    if path.suffix not in WRITERS:
        raise ValueError(f"path = {str(path)!r}: the suffix picks the format, one of {sorted(WRITERS)}")
    writer = WRITERS[path.suffix](fps=float(check_positive("fps", fps)))
    if not writer.isAvailable():
        raise RuntimeError(f"{path.suffix} needs ffmpeg, which matplotlib does not find; write a .gif instead")
    fig = Figure(figsize=(13, 4.4))
    FigureCanvasAgg(fig)
    ax_md, ax_n, ax_w = fig.subplots(1, 3)
    lx, ly = frames.box
    extent = (0, lx, 0, ly)
    speed = np.hypot(frames.w[:, 0], frames.w[:, 1])
    nx, ny = frames.density.shape[1:]
    stride = max(1, nx // 16)                               # about 16 arrows along x
    cx, cy = (np.arange(nx)[::stride] + 0.5) * lx / nx, (np.arange(ny)[::stride] + 0.5) * ly / ny

    def arrows(i):
        return frames.w[i, 0, ::stride, ::stride].T, frames.w[i, 1, ::stride, ::stride].T

    dots = ax_md.scatter(*frames.md_positions[0].T, s=1.0, color="k", lw=0)
    im_n = ax_n.imshow(frames.density[0].T, origin="lower", extent=extent, cmap="viridis",
                       vmin=frames.density.min(), vmax=frames.density.max())
    im_w = ax_w.imshow(speed[0].T, origin="lower", extent=extent, cmap="magma", vmin=0, vmax=speed.max())
    # an arrow of the largest |w| of the movie is one arrow spacing long
    quiver = ax_w.quiver(cx, cy, *arrows(0), color="w", angles="xy", scale_units="xy",
                         scale=speed.max() / (stride * lx / nx) if speed.max() > 0 else 1.0)
    fig.colorbar(im_n, ax=ax_n, shrink=0.8)
    fig.colorbar(im_w, ax=ax_w, shrink=0.8)
    for ax in (ax_md, ax_n, ax_w):
        ax.set_xlim(0, lx)
        ax.set_ylim(0, ly)
        ax.set_aspect("equal")
        ax.set_xlabel("x / l")
    ax_md.set_ylabel("y / l")
    fig.tight_layout()
    tmp = path.with_name(f"{path.stem}.tmp{path.suffix}")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with writer.saving(fig, str(tmp), dpi=80):
            for i in tqdm(range(len(frames.tau)), desc="movie", disable=not progress):
                j = int(np.argmin(np.abs(frames.md_tau - frames.tau[i])))
                dots.set_offsets(frames.md_positions[j])
                im_n.set_data(frames.density[i].T)
                im_w.set_data(speed[i].T)
                quiver.set_UVC(*arrows(i))
                ax_md.set_title(f"MD particles, tau = {frames.md_tau[j]:.1f}", fontsize=9)
                ax_n.set_title(f"PDE n/n_H, tau = {frames.tau[i]:.1f}", fontsize=9)
                ax_w.set_title(f"PDE |w| and w, tau = {frames.tau[i]:.1f}", fontsize=9)
                writer.grab_frame()
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def spontaneous_movie(outdir, path=None, fps=8, every=1, progress=True) -> Path:
    """The movie of the spontaneous comparison in ``outdir`` (default ``outdir/spontaneous.mp4``,
    or ``.gif`` without ffmpeg); returns its path."""
    if path is None:
        path = Path(outdir) / ("spontaneous.mp4" if FFMpegWriter.isAvailable() else "spontaneous.gif")
    return write_movie(load_frames(outdir, every), path, fps, progress)
