"""The discretisations' inverse transforms (field by field, optionally skipping the k_y columns
beyond the 2/3 band) equal scipy's batched irfft2; their thread count comes from
CONFGAS_FFT_THREADS."""


import numpy as np
import pytest
import scipy.fft as sfft

from confgas.pde import make_grid
from confgas.pde.schemes import PER_FIELD_MIN, get


@pytest.mark.parametrize("n", [64, 128])
def test_inverse_transform_equals_irfft2(n):
    """On both sides of PER_FIELD_MIN: a full spectrum back to the fields, and a spectrum zeroed
    beyond the band with ``band`` (to round-off, 1e-12 of the O(1) fields)."""
    assert 64 * 64 < PER_FIELD_MIN <= 128 * 128
    disc = get("spectral")(make_grid([20.0, 15.0], (n, n)), None)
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
