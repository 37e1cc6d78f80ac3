"""Real 2D Fourier transforms of stacks of fields over their last two axes: a registry of backends.

``"scipy"`` (:mod:`scipy.fft`, always there), ``"fftw"`` and ``"fftw-measure"`` (pyfftw, the optional extra
``confgas[fftw]``; one plan per stack shape and layout, made on first use and kept).  A backend object belongs to one
:class:`~confgas.pde.schemes.Discretisation`, so to one thread (the model's per-thread solve state).  Both return
arrays that the caller owns, new ones or the inverse's ``out`` (FFTW: a c2r plan overwrites its input, so that is
copied into the plan's own array; every plan would reuse its output array, so each call gets a new one or ``out``).
The inverse with ``band`` takes the k_y columns from ``band`` on as zero (scipy skips them in the transform along x).

``"fftw"`` plans with FFTW_ESTIMATE, the same bits in every process.  ``"fftw-measure"`` with FFTW_MEASURE, which
picks its algorithms by timing them and so rounds differently in different processes (four fresh processes gave
three different rates on 64^2 and on 256^2): a restart does not continue such a run bit for bit.
The default (:func:`backend_name`) is ``"fftw"`` where pyfftw is installed, else ``"scipy"``: on that case
(``benchmarks/results/bench_transforms.md``) FFTW took 1.2-1.35x less CPU time at 32^2-128^2, 1.0-1.1x less at
256^2-512^2.
"""

import importlib.util
import os

import numpy as np
import scipy.fft as sfft

PER_FIELD_MIN = 128 * 128       # scipy: inverse transforms field by field from this many cells (Scipy.inverse)
BACKENDS = {}                   # name -> backend class


def register(cls):
    """Class decorator: make ``cls`` available as ``transforms=cls.name``."""
    BACKENDS[cls.name] = cls
    return cls


def backend_name(value=None) -> str:
    """The transform backend: ``value``, or if None the environment's ``CONFGAS_TRANSFORMS`` (read now, not at
    import), default ``"fftw"`` if pyfftw is installed, else ``"scipy"`` (module docstring); ValueError for a name
    not in :data:`BACKENDS` or a backend whose library is not installed."""
    default = "fftw" if FFTW.available() else "scipy"
    name, raw = ("transforms", value) if value is not None else (
        "CONFGAS_TRANSFORMS", os.environ.get("CONFGAS_TRANSFORMS", default))
    if raw not in BACKENDS:
        raise ValueError(f"{name} = {raw!r} must be one of {sorted(BACKENDS)}")
    if not BACKENDS[raw].available():
        raise ValueError(f"{name} = {raw!r} needs {BACKENDS[raw].requires}, which is not installed "
                         f'(pip install "confgas[{BACKENDS[raw].extra}]"); or use "scipy"')
    return raw


def field_stack(shape, dtype=float, skew=0):
    """An uninitialised array of ``shape`` (..., nx, ny) whose 2D fields are apart by one cache line more than their
    size, the first ``skew`` lines into a page-aligned buffer.  On a power-of-two grid C-ordered fields all start
    at the same offset within a page, so a pass over many of them at once (the nodal kernels read and write 25)
    maps them onto the same few cache sets.  With the gaps and a different ``skew`` per array the spectral scheme's
    nodal flux pass takes 11 ns a cell at 64^2-256^2 and 16 at 512^2, against 32, 63 and 59 ns in C order at 128^2,
    256^2 and 512^2 (as fast at 64^2)."""
    *lead, nx, ny = shape
    size = np.dtype(dtype).itemsize
    line = 64 // size
    stride = nx * ny + line
    count = int(np.prod(lead, dtype=int))
    buf = np.empty(count * stride + (skew + 64) * line, dtype)
    start = (-buf.ctypes.data % 4096) // size + skew * line
    strides = [stride * size]
    for m in reversed(lead[1:]):
        strides.insert(0, strides[0] * m)
    return np.lib.stride_tricks.as_strided(buf[start:], shape, (*strides, ny * size, size))


def make(name, shape, workers):
    """A backend ``name`` (:func:`backend_name` checks it) for fields of ``shape`` = (nx, ny) on ``workers``
    threads."""
    return BACKENDS[name](tuple(shape), workers)


@register
class Scipy:
    """scipy.fft; from :data:`PER_FIELD_MIN` cells the inverse one field at a time (scipy's batched ``irfft2`` of 8
    fields is 1.0-1.7x slower at 128^2-512^2 on an idle machine, 1.5-3x under load; as fast below:
    ``benchmarks/bench_fft.py``)."""

    name = "scipy"
    requires = extra = "scipy"

    @staticmethod
    def available():
        return True

    def __init__(self, shape, workers):
        self.shape, self.workers = shape, workers

    def forward(self, f):
        return sfft.rfft2(f, axes=(-2, -1), workers=self.workers)

    def inverse(self, f_hat, band=None, out=None):
        if self.shape[0] * self.shape[1] < PER_FIELD_MIN:
            if band is not None and band < f_hat.shape[-1] and np.any(f_hat[..., band:]):
                f_hat = f_hat.copy()
                f_hat[..., band:] = 0.0
            f = sfft.irfft2(f_hat, s=self.shape, axes=(-2, -1), workers=self.workers)
            if out is None:
                return f
            out[...] = f
            return out
        out = np.empty(f_hat.shape[:-2] + self.shape) if out is None else out
        band = None if band is None or band >= f_hat.shape[-1] else band
        work = None if band is None else np.zeros(f_hat.shape[-2:], dtype=complex)
        for idx in np.ndindex(f_hat.shape[:-2]):
            if band is None:
                out[idx] = sfft.irfft2(f_hat[idx], s=self.shape, workers=self.workers)
            else:
                work[:, :band] = sfft.ifft(f_hat[idx][:, :band], axis=0, workers=self.workers)
                out[idx] = sfft.irfft(work, n=self.shape[1], axis=1, workers=self.workers)
        return out


@register
class FFTW:
    """pyfftw's FFTW plans (FFTW_ESTIMATE), one per stack shape and layout, all fields of a stack in one plan.  The
    forward transform reads the caller's array (pyfftw copies it first only if it is not 32-byte aligned) and
    writes a new one; the inverse copies its input, scaled by 1/(nx ny), into the plan's own array, which the c2r
    transform overwrites, and writes a new array or ``out``.  No band path: a c2c transform along x of the band's
    columns and a c2r along y took 1.3-1.6x the time of the whole c2r transform at 64^2-256^2 (8 fields)."""

    name = "fftw"
    requires, extra = "pyfftw", "fftw"
    planner = "FFTW_ESTIMATE"

    @staticmethod
    def available():
        return importlib.util.find_spec("pyfftw") is not None

    def __init__(self, shape, workers):
        import pyfftw

        self._pyfftw, self.shape, self.workers, self._plans = pyfftw, shape, workers, {}

    def _plan(self, direction, lead, strides):
        """The plan of ``direction`` for a stack of shape ``lead`` whose real fields have ``strides`` (C order or
        :func:`field_stack`'s)."""
        key = (direction, lead, strides)
        plan = self._plans.get(key)
        if plan is None:
            (nx, ny), fftw = self.shape, self._pyfftw
            c_order = strides == np.empty(lead + (nx, ny)).strides
            real = fftw.empty_aligned(lead + (nx, ny)) if c_order else field_stack(lead + (nx, ny))
            spectrum = fftw.empty_aligned(lead + (nx, ny // 2 + 1), dtype=complex)
            a, b = (real, spectrum) if direction == "FFTW_FORWARD" else (spectrum, real)
            plan = self._plans[key] = fftw.FFTW(a, b, axes=(-2, -1), direction=direction, flags=(self.planner,),
                                                threads=self.workers)
        return plan

    def forward(self, f):
        plan = self._plan("FFTW_FORWARD", f.shape[:-2], f.strides)
        return plan(input_array=f, output_array=self._pyfftw.empty_aligned(plan.output_shape, dtype=complex))

    def inverse(self, f_hat, band=None, out=None):
        lead = f_hat.shape[:-2]
        out = self._pyfftw.empty_aligned(lead + self.shape) if out is None else out
        plan = self._plan("FFTW_BACKWARD", lead, out.strides)
        band = f_hat.shape[-1] if band is None else min(band, f_hat.shape[-1])
        # copied in with the 1/(nx ny) of the inverse (one pass instead of pyfftw's second one over the output)
        np.multiply(f_hat[..., :band], 1.0 / (self.shape[0] * self.shape[1]), out=plan.input_array[..., :band])
        plan.input_array[..., band:] = 0.0
        return plan(output_array=out, normalise_idft=False)


@register
class FFTWMeasure(FFTW):
    """:class:`FFTW` with plans by FFTW_MEASURE (module docstring): on the research-grid case 3-8 % less CPU time
    than by the estimate at 128^2-256^2 (medians; within the spread of the busy machine), but its bits differ from
    process to process, so a restarted run does not continue bit for bit and a rerun does not repeat one."""

    name = "fftw-measure"
    planner = "FFTW_MEASURE"
