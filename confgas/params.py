"""Validation of user parameters: every check raises ``ValueError`` naming the parameter and the
allowed range, so bad input never turns into a NaN, a hang or a silent clamp."""

import math

import numpy as np


def check_range(name, value, lo=-math.inf, hi=math.inf, *, lo_open=False, hi_open=False):
    """Return ``value`` (scalar or array) if every element is finite and inside the interval.

    The interval is ``[lo, hi]``, with ends excluded where ``lo_open``/``hi_open``.
    """
    arr = np.asarray(value, dtype=float)
    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    allowed = f"{left}{lo:g}, {hi:g}{right}"
    if arr.size == 0:
        raise ValueError(f"{name} is empty; it must hold values in {allowed}")
    if not np.all(np.isfinite(arr)) and not (np.isinf(hi) and not hi_open and np.all(arr > lo)):
        raise ValueError(f"{name} = {_show(value)} is not finite; allowed range {allowed}")
    bad = (arr <= lo) if lo_open else (arr < lo)
    bad |= (arr >= hi) if hi_open else (arr > hi)
    if np.any(bad):
        shown = arr.flat[np.argmax(bad.ravel())]
        raise ValueError(f"{name} = {float(shown)!r} is outside the allowed range {allowed}")
    return value


def _show(value):
    """A value for an error message: plain floats rather than numpy reprs."""
    arr = np.asarray(value, dtype=float)
    return repr(float(arr)) if arr.ndim == 0 else repr(arr.tolist())


def with_defaults(table, sec, defaults) -> dict:
    """``sec`` (the scene table ``[table]``) over ``defaults``; ValueError naming any key ``defaults`` lacks."""
    unknown = set(sec) - set(defaults)
    if unknown:
        raise ValueError(f"{table}: unknown keys {sorted(unknown)}; allowed {sorted(defaults)}")
    return {**defaults, **sec}


def check_alpha(alpha):
    """Coefficient of normal restitution, 0 < alpha <= 1."""
    return float(check_range("alpha", alpha, 0.0, 1.0, lo_open=True))


def check_positive(name, value):
    """Strictly positive and finite."""
    return check_range(name, value, 0.0, math.inf, lo_open=True, hi_open=True)


def check_nonnegative(name, value):
    """Non-negative and finite."""
    return check_range(name, value, 0.0, math.inf, hi_open=True)


def check_int(name, value, lo, hi=None):
    """An integer in ``[lo, hi]`` (``hi=None``: no upper bound)."""
    if isinstance(value, bool) or not np.isfinite(value) or int(value) != value:
        raise ValueError(f"{name} = {value!r} must be an integer >= {lo}")
    value = int(value)
    if value < lo or (hi is not None and value > hi):
        upper = "" if hi is None else f" and <= {hi}"
        raise ValueError(f"{name} = {value} must be an integer >= {lo}{upper}")
    return value


def complex_amplitude(name, value) -> complex:
    """A complex amplitude given as a number or a pair ``[re, im]`` (TOML has no complex type)."""
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise ValueError(f"{name} = {value!r}: give a number or [re, im]")
        value = complex(float(value[0]), float(value[1]))
    z = complex(value)
    if not (np.isfinite(z.real) and np.isfinite(z.imag)):
        raise ValueError(f"{name} = {value!r} is not finite")
    return z


class HydrodynamicsWarning(UserWarning):
    """A setting at the edge of where a hydrodynamic description holds (:func:`check_hydrodynamic_box`)."""


K_WARN = 1.0        # k_min l above which the box holds fewer than 2 pi mean free paths: warned
K_MAX = math.pi     # k_min l above which the box is under 2 mean free paths: refused


def check_hydrodynamic_box(where, N, density):
    """The box of ``N`` disks at ``density`` as a hydrodynamic system: its side in mean free paths
    ``l = 1/(n sigma)`` is ``sqrt(N n)`` and its smallest wavenumber ``k_min l = 2 pi/sqrt(N n)``.
    ValueError above :data:`K_MAX` (fewer than two mean free paths: no hydrodynamics), a
    :class:`HydrodynamicsWarning` above :data:`K_WARN` (gradients on the scale of one free path,
    where Navier–Stokes order is not accurate).  Returns ``k_min l``."""
    k = 2 * math.pi / math.sqrt(N * density)
    shown = f"{where}: N = {N} disks at density {density:g} make a box of {math.sqrt(N * density):.3g} l"
    if k > K_MAX:
        raise ValueError(f"{shown} (k_min l = {k:.3g} > pi): fewer than two mean free paths, no hydrodynamics; "
                         f"use N >= {math.ceil(4 / density)} at this density")
    if k > K_WARN:
        import warnings

        warnings.warn(f"{shown} (k_min l = {k:.3g} > 1): the modes vary on the scale of a mean free path, where "
                      f"Navier-Stokes hydrodynamics is inaccurate (N >= {math.ceil(4 * math.pi**2 / density)} gives "
                      "k_min l <= 1)", HydrodynamicsWarning, stacklevel=2)
    return k
