"""Time correlations of mode amplitudes and the mode rates fitted to them
(docs/fluctuations.md#sound-heat-and-shear-rates).

With the coefficients constant in time (equilibrium, a steady state) the normalised correlation of a mode
is a sum of exponentials of the generator's eigenvalues (:func:`confgas.theory.mode_rates`):

    C_rho(s)    = A e^{-Gamma_h s} + (1 - A) e^{-Gamma_s s} (cos omega s + b sin omega s)
    C_w_perp(s) = e^{-Gamma_perp s}

(the heat mode and the sound pair; the transverse velocity decouples).  :func:`fit_rates` fits these
forms; :func:`jackknife_rates` gives the rates of an ensemble's mean correlation with leave-one-out
errors (the seeds are independent, the lags of one seed are not).
"""

import warnings

import numpy as np
from scipy.optimize import OptimizeWarning, curve_fit

RATES = ("omega", "gamma_sound", "gamma_heat", "gamma_shear")   # the columns of fit_rates


def correlation(series, lags) -> np.ndarray:
    """Re<A(t + lag) A(t)*>/<|A|^2> of complex ``series`` (n, ...) at integer ``lags``, averaged over
    the trailing axes."""
    c0 = np.mean(np.abs(series) ** 2)
    return np.array([np.mean((series[lag:] * np.conj(series[:len(series) - lag])).real) / c0 for lag in lags])


def density_form(s, a, gamma_heat, gamma_sound, omega, b):
    """The heat mode and the sound pair in C_rho (module docstring)."""
    sound = np.exp(-gamma_sound * s) * (np.cos(omega * s) + b * np.sin(omega * s))
    return a * np.exp(-gamma_heat * s) + (1 - a) * sound


def fit_rates(lag_s, c_rho, c_perp, guess) -> np.ndarray:
    """(omega, Gamma_s, Gamma_h, Gamma_perp) of the forms in the module docstring fitted (least squares,
    equal weights) to the correlations ``c_rho``, ``c_perp`` at ``lag_s``; ``guess``: a
    :class:`~confgas.theory.ModeRates` to start from.  NaN for a form that does not fit (e.g. an overdamped
    sound pair)."""
    lag_s = np.asarray(lag_s, float)
    out = np.full(len(RATES), np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)   # the parameters' covariance is not used
        if np.isfinite(guess.sound):
            p0 = [0.5, guess.heat_damping, guess.sound_damping, guess.frequency, 0.0]
            try:
                p, _ = curve_fit(density_form, lag_s, c_rho, p0=p0, maxfev=20000)
                out[:3] = abs(p[3]), p[2], p[1]
            except RuntimeError:   # no convergence: left NaN
                pass
        try:
            p, _ = curve_fit(lambda s, g: np.exp(-g * s), lag_s, c_perp, p0=[-guess.shear], maxfev=20000)
            out[3] = p[0]
        except RuntimeError:
            pass
    return out


def jackknife_rates(lag_s, c_rho, c_perp, guess) -> tuple[np.ndarray, np.ndarray]:
    """Rates of the mean correlations of ``c_rho``, ``c_perp`` (M, L) over M seeds, and their jackknife
    standard errors (NaN for M < 2)."""
    c_rho, c_perp = np.asarray(c_rho), np.asarray(c_perp)
    m = len(c_rho)
    full = fit_rates(lag_s, c_rho.mean(axis=0), c_perp.mean(axis=0), guess)
    if m < 2:
        return full, np.full_like(full, np.nan)
    keep = ~np.eye(m, dtype=bool)
    leave_out = np.array([fit_rates(lag_s, c_rho[k].mean(axis=0), c_perp[k].mean(axis=0), guess) for k in keep])
    err = np.sqrt((m - 1) / m * np.sum((leave_out - leave_out.mean(axis=0)) ** 2, axis=0))
    return full, err
