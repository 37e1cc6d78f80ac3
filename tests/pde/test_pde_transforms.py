"""The transform backends (:mod:`confgas.pde.transforms`): their inverse transforms (scipy's field by field,
optionally skipping the k_y columns beyond the 2/3 band) equal scipy's batched irfft2, FFTW's leave their input
alone and return arrays of their own, both give the spectral scheme the same rate to rounding; the backend and the
thread count come from the model or the environment (CONFGAS_TRANSFORMS, CONFGAS_FFT_THREADS)."""

import contextlib
import io
import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.fft as sfft

from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde import transforms as tf
from confgas.pde.schemes import get
from confgas.pde.transforms import PER_FIELD_MIN

NO_FFTW = "pyfftw is not installed (the optional extra confgas[fftw])"
BACKENDS = ["scipy", *(pytest.param(b, marks=pytest.mark.skipif(not tf.FFTW.available(), reason=NO_FFTW))
                       for b in ("fftw", "fftw-measure"))]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", [64, 128])
def test_inverse_transform_equals_irfft2(n, backend):
    """On both sides of PER_FIELD_MIN: a full spectrum back to the fields, and a spectrum zeroed
    beyond the band with ``band`` (to round-off, 1e-12 of the O(1) fields)."""
    assert 64 * 64 < PER_FIELD_MIN <= 128 * 128
    disc = get("spectral")(make_grid([20.0, 15.0], (n, n)), None, transforms=backend)
    fields = np.random.default_rng(3).standard_normal((2, 3, n, n))
    spectra = disc.fft(fields)
    assert np.abs(disc.ifft(spectra) - fields).max() < 1e-12
    spectra[..., disc.band:] = 0.0
    assert disc.band < spectra.shape[-1]
    assert np.abs(disc.ifft(spectra, disc.band) - sfft.irfft2(spectra, s=(n, n))).max() < 1e-12


@pytest.mark.parametrize("value, ok", [("2", True), ("0", False), ("two", False)])
def test_fft_threads_from_the_environment_when_the_model_is_made(value, ok, monkeypatch):
    """CONFGAS_FFT_THREADS is read when a model is made (not at import), as the transforms' thread count;
    a value that is not an integer >= 1 is refused with a message naming the variable and the range."""
    from confgas.pde import ConfinedGasPDE, make_grid

    monkeypatch.setenv("CONFGAS_FFT_THREADS", value)
    if ok:
        pde = ConfinedGasPDE(0.9, 1e-3)
        assert pde.fft_threads == 2 and pde.discretisation(make_grid([10.0, 10.0], [8, 8])).workers == 2
    else:
        with pytest.raises(ValueError, match=r"CONFGAS_FFT_THREADS = .* must be an integer >= 1"):
            ConfinedGasPDE(0.9, 1e-3)


def test_fft_threads_given_to_the_model_win_over_the_environment(monkeypatch):
    from confgas.pde import ConfinedGasPDE, make_grid

    monkeypatch.setenv("CONFGAS_FFT_THREADS", "2")
    pde = ConfinedGasPDE(0.9, 1e-3, fft_threads=1)
    assert pde.discretisation(make_grid([10.0, 10.0], [8, 8])).workers == 1
    with pytest.raises(ValueError, match=r"fft_threads = '0' must be an integer >= 1"):
        ConfinedGasPDE(0.9, 1e-3, fft_threads=0)


@pytest.mark.parametrize("name", ["fftw", "fftw-measure"])
def test_fftw_leaves_its_input_and_returns_arrays_of_its_own(name):
    """The two traps of pyfftw's plans: a c2r plan overwrites its input array, and every plan reuses its output
    array; the backend copies in and allocates out, so a second call changes neither the input nor the first
    result (bit for bit), also for a spectrum given with ``band``."""
    pytest.importorskip("pyfftw", reason=NO_FFTW)
    fftw = tf.make(name, (32, 24), 1)
    rng = np.random.default_rng(5)
    fields = rng.standard_normal((2, 4, 32, 24))
    a, b = fftw.forward(fields), fftw.forward(2 * fields)
    assert np.array_equal(a, fftw.forward(fields)) and np.array_equal(b, 2 * a)   # a power of 2 scales exactly
    for band in (None, 7):
        spectra = rng.standard_normal(a.shape) + 1j * rng.standard_normal(a.shape)
        kept = spectra.copy()
        first = fftw.inverse(spectra, band)
        assert np.array_equal(spectra, kept)
        copy = first.copy()
        second = fftw.inverse(2 * spectra, band)
        assert np.array_equal(first, copy) and np.array_equal(second, 2 * first)


def test_fftw_and_scipy_give_the_spectral_rate_to_rounding():
    """The same state through both backends: the transforms differ by rounding only, and so do the rates.  Bound:
    an FFT of N = nx ny points carries an error <= c eps log2(N) of its result's 2-norm (Higham, Accuracy and
    Stability, 24.1; c <= 5 covers both libraries' algorithms), i.e. an error <= c eps log2(N) sqrt(N) max|f| in
    every value for O(1) fields f.  The gradients (8 inverse transforms times k <= k_max) enter the fluxes with
    O(1) coefficients (viscosity, conductivity, the fields), the flux spectra (6 forward transforms) the rate
    times k <= k_max: with max|u - u_H|, max|F| <= 1 here, |rate difference| <= c eps log2(N) sqrt(N) (k_max +
    k_max^2), 4e-12 on this grid; the rate itself is O(1), and a wrong normalisation or a lost mode would be off
    by that much."""
    pytest.importorskip("pyfftw", reason=NO_FFTW)
    grid = make_grid([20.0, 15.0], (32, 24))
    rates = []
    for backend in ("scipy", "fftw", "fftw-measure"):
        pde = ConfinedGasPDE(0.8, 0.02, transforms=backend)
        u = pde.project(initial.random_fields(grid, 0.2, 1.2, seed=7)).data
        rates.append(pde.make_rhs(grid)(u, 0.5))
    k_max = (2 / 3) * math.pi / min(grid.discretization)
    n = grid.num_cells
    bound = 5 * np.finfo(float).eps * math.log2(n) * math.sqrt(n) * (k_max + k_max ** 2)
    assert np.abs(rates[0]).max() > 1e-2
    assert np.abs(rates[1] - rates[0]).max() < bound and np.abs(rates[2] - rates[0]).max() < bound


@pytest.mark.parametrize("value", ["cufft", "SCIPY", ""])
def test_unknown_backend_is_refused_naming_the_parameter_and_the_allowed_values(value, monkeypatch):
    allowed = r"must be one of \['fftw', 'fftw-measure', 'scipy'\]"
    with pytest.raises(ValueError, match=rf"transforms = '{value}' {allowed}"):
        ConfinedGasPDE(0.9, 1e-3, transforms=value)
    monkeypatch.setenv("CONFGAS_TRANSFORMS", value)
    with pytest.raises(ValueError, match=rf"CONFGAS_TRANSFORMS = '{value}' {allowed}"):
        ConfinedGasPDE(0.9, 1e-3)


def test_backend_by_default_fftw_with_pyfftw_else_scipy_and_from_the_environment(monkeypatch):
    """No choice: "fftw" where pyfftw is installed, else "scipy"; CONFGAS_TRANSFORMS is read when a model is made,
    the model's argument wins; without pyfftw (here pretended) "fftw" is refused with a message that says how to
    install it."""
    monkeypatch.delenv("CONFGAS_TRANSFORMS", raising=False)
    assert ConfinedGasPDE(0.9, 1e-3).transforms == ("fftw" if tf.FFTW.available() else "scipy")
    monkeypatch.setenv("CONFGAS_TRANSFORMS", "scipy")
    pde = ConfinedGasPDE(0.9, 1e-3)
    assert pde.transforms == "scipy"
    assert pde.discretisation(make_grid([10.0, 10.0], [8, 8])).transforms.name == "scipy"
    monkeypatch.setattr(tf.FFTW, "available", staticmethod(lambda: False))
    monkeypatch.delenv("CONFGAS_TRANSFORMS")
    assert ConfinedGasPDE(0.9, 1e-3).transforms == "scipy"
    monkeypatch.setenv("CONFGAS_TRANSFORMS", "fftw")
    for name, kwargs in (("fftw", dict(transforms="fftw")), ("fftw-measure", dict(transforms="fftw-measure")),
                         ("fftw", {})):
        with pytest.raises(ValueError, match=rf"'{name}' needs pyfftw, which is not installed \(pip install "
                                             r'"confgas\[fftw\]"\)'):
            ConfinedGasPDE(0.9, 1e-3, **kwargs)
    assert ConfinedGasPDE(0.9, 1e-3, transforms="scipy").transforms == "scipy"


RATE_BITS = """
import hashlib
from confgas.pde import ConfinedGasPDE, initial, make_grid
grid = make_grid([20.0, 20.0], (64, 64))
pde = ConfinedGasPDE(0.8, 0.02, transforms="fftw")
u = pde.project(initial.random_fields(grid, 0.2, 1.2, seed=7)).data
print(hashlib.sha1(pde.make_rhs(grid)(u, 0.5).tobytes()).hexdigest())
"""


def test_fftw_rounds_the_same_in_a_fresh_process():
    """The bit-for-bit restart of a run (a new process) needs the same bits from the same state: "fftw" plans by
    FFTW's estimate ("fftw-measure", FFTW_MEASURE, timed its candidates and gave different bits in different
    processes: this test failed with it in two of two tries)."""
    pytest.importorskip("pyfftw", reason=NO_FFTW)
    runs = [subprocess.run([sys.executable, "-c", RATE_BITS], capture_output=True, text=True, check=True).stdout
            for _ in range(2)]
    namespace = {}
    with contextlib.redirect_stdout(io.StringIO()) as here:
        exec(RATE_BITS, namespace)
    assert runs[0] == runs[1] == here.getvalue()
