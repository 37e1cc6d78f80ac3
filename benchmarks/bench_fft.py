"""Real 2D transforms of a stack of fields, as the PDE's right-hand side needs them.

    .venv/bin/python benchmarks/bench_fft.py

Times (best of 30, wall, one thread) the inverse transform of 8 fields of n^2 (the spectral
scheme's gradients) three ways with scipy -- its batched ``irfft2``, one ``irfft2`` per field, and one
field at a time skipping the k_y columns beyond the 2/3 band (the ``"scipy"`` backend of
:mod:`confgas.pde.transforms` with ``band``) -- beside the forward batched ``rfft2`` of the same stack, the
peer of them all, and, with pyfftw installed, the ``"fftw"`` backend's forward and inverse (with ``band``) of the
same stacks, its copies in and out included.  Writes ``results/bench_fft.md``.
"""


import numpy as np
import scipy.fft as sfft
from timing import best_of, write_table

from confgas.pde import make_grid, transforms
from confgas.pde.schemes import get


def main():
    fftw = transforms.FFTW.available()
    fftw_head = " fftw forward | fftw inverse, band | forward / fftw | band / fftw |" if fftw else ""
    lines = ["# Real 2D transforms of 8 fields (best of 30, ms wall, 1 thread)", "",
             "| n | rfft2 batched (peer) | irfft2 batched | irfft2 per field | per field, 2/3 band | "
             "batched / band |" + fftw_head, "|---|---|---|---|---|---|" + ("---|---|---|---|" if fftw else "")]
    for n in (64, 128, 256, 512):
        disc = get("spectral")(make_grid([20.0, 20.0], (n, n)), None, workers=1, transforms="scipy")
        fields = np.random.default_rng(1).random((8, n, n))
        spectra = disc.fft(fields)
        spectra[..., disc.band:] = 0.0
        assert np.allclose(disc.ifft(spectra, disc.band), sfft.irfft2(spectra, s=(n, n)))
        peer = 1e3 * best_of(lambda: sfft.rfft2(fields, workers=1), 30, warm=True)
        batched = 1e3 * best_of(lambda: sfft.irfft2(spectra, s=(n, n), workers=1), 30, warm=True)
        per_field = 1e3 * best_of(lambda: disc.ifft(spectra), 30, warm=True)
        band = 1e3 * best_of(lambda: disc.ifft(spectra, disc.band), 30, warm=True)
        line = f"| {n} | {peer:.2f} | {batched:.2f} | {per_field:.2f} | {band:.2f} | {batched / band:.1f}x |"
        if fftw:
            t = transforms.make("fftw", (n, n), 1)
            assert np.allclose(t.inverse(spectra, disc.band), disc.ifft(spectra, disc.band))
            forward = 1e3 * best_of(lambda: t.forward(fields), 30, warm=True)
            inverse = 1e3 * best_of(lambda: t.inverse(spectra, disc.band), 30, warm=True)
            line += f" {forward:.2f} | {inverse:.2f} | {peer / forward:.2f}x | {band / inverse:.2f}x |"
        lines.append(line)
        print(lines[-1], flush=True)
    write_table("bench_fft.md", lines)


if __name__ == "__main__":
    main()
