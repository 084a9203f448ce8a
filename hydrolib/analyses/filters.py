"""The zero-phase 2nd-order Butterworth low-pass of eq. 30, in two small functions, and the
Savitzky-Golay slope that turns a measured position into a velocity.

scipy.signal's `butter(2, fc, fs=fs, output="sos")` and `sosfiltfilt` do this, but importing
scipy.signal costs 0.6-1.4 s (it pulls scipy.stats), longer than a whole crane simulation; a
command that only needs this filter should not pay it. The same steps, written out: the bilinear
transform with pre-warping, and a forward-backward pass of one direct-form-II-transposed biquad,
odd-extended by 9 samples and started from the step's steady state (sosfiltfilt's defaults).
The slope is savgol_filter(x, n, 2, deriv=1, delta=dt) of the same module, written out for the
same reason (a calibration of the seal bench paid 0.7-1.2 s of its 10 s for the import).
tests/test_filters.py checks all three against scipy.signal to rounding.
"""
from __future__ import annotations

import functools
import math

import numpy as np

BIQUAD_C = """
void biquad(const double *x, double *y, long n, const double *c, double z0, double z1) {
    const double b0 = c[0], b1 = c[1], b2 = c[2], a1 = c[3], a2 = c[4];
    for (long i = 0; i < n; i++) {
        const double xi = x[i], yi = b0 * xi + z0;
        z0 = b1 * xi - a1 * yi + z1;
        z1 = b2 * xi - a2 * yi;
        y[i] = yi;
    }
}
"""
PAD = 9   # sosfiltfilt's padlen for one biquad: 3 (2 sections + 1)


def butter2(cutoff: float, fs: float) -> np.ndarray:
    """(b0, b1, b2, a1, a2) of the 2nd-order Butterworth low-pass at `cutoff` Hz, sampled at `fs` Hz."""
    k = math.tan(math.pi * cutoff / fs)
    norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
    b0 = k * k * norm
    return np.array([b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - math.sqrt(2.0) * k + k * k) * norm])


def steady_state(c: np.ndarray) -> tuple[float, float]:
    """The biquad's two delay states for a unit input held forever (scipy.signal.lfilter_zi)."""
    b0, b1, b2, a1, a2 = c
    r1, r2 = b1 - a1 * b0, b2 - a2 * b0
    # (I - A) z = r with I - A = [[1 + a1, -1], [a2, 1]]
    z0 = (r1 + r2) / (1.0 + a1 + a2)
    return z0, r2 - a2 * z0


def _biquad_py(x, c, z0, z1):
    """One direct-form-II-transposed biquad over x from the delay states (z0, z1)."""
    b0, b1, b2, a1, a2 = c[0], c[1], c[2], c[3], c[4]
    y = np.empty_like(x)
    for i in range(x.size):
        xi = x[i]
        yi = b0 * xi + z0
        z0 = b1 * xi - a1 * yi + z1
        z1 = b2 * xi - a2 * yi
        y[i] = yi
    return y


@functools.cache
def _kernel():
    """The biquad compiled: C through ctypes where a compiler is (once per machine, no numba
    import: 0.6 s of a simulate command), else numba, else the Python loop."""
    from ..compile import csolver
    cc = csolver.compiler()
    if cc is not None:
        import ctypes
        fn = ctypes.CDLL(str(csolver.build(BIQUAD_C, cc, "hydro_biquad"))).biquad
        d = ctypes.POINTER(ctypes.c_double)
        fn.argtypes = [d, d, ctypes.c_long, d, ctypes.c_double, ctypes.c_double]
        fn.restype = None

        def run(x, c, z0, z1):
            y = np.empty_like(x)
            fn(x.ctypes.data_as(d), y.ctypes.data_as(d), x.size, c.ctypes.data_as(d), z0, z1)
            return y
        return run
    try:
        from numba import njit
        return njit(cache=True)(_biquad_py)
    except ImportError:  # pragma: no cover - numba is a dependency
        return _biquad_py


def _biquad(x, c, z0, z1):
    return _kernel()(np.ascontiguousarray(x, float), np.ascontiguousarray(c, float), float(z0), float(z1))


def lowpass_filtfilt(x: np.ndarray, cutoff: float, fs: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass of x (sosfiltfilt(butter(2, ...)), padtype odd)."""
    x = np.ascontiguousarray(x, dtype=float)
    if x.size <= PAD:
        raise ValueError(f"a signal of {x.size} samples is too short for the filter (needs more than {PAD})")
    c = butter2(cutoff, fs)
    s0, s1 = steady_state(c)
    ext = np.concatenate((2 * x[0] - x[PAD:0:-1], x, 2 * x[-1] - x[-2:-PAD - 2:-1]))
    y = _biquad(ext, c, s0 * ext[0], s1 * ext[0])
    y = _biquad(np.ascontiguousarray(y[::-1]), c, s0 * y[-1], s1 * y[-1])[::-1]
    return y[PAD:-PAD]


def savgol_slope(x: np.ndarray, n: int, dt: float) -> np.ndarray:
    """dx/dt of evenly sampled x by a quadratic Savitzky-Golay fit over n (odd) samples, as
    scipy.signal.savgol_filter(x, n, 2, deriv=1, delta=dt) with its default mode "interp".

    Inside, the slope at a window's centre: for a symmetric window the quadratic term does not
    touch it, so it is the least-squares line's, Σ k·x[i+k] / (dt·Σ k²). In the first and last
    n // 2 samples, the slope of the quadratic fitted to the first (last) n samples.
    """
    m = n // 2
    k = np.arange(-m, m + 1, dtype=float)
    out = np.empty(x.size)
    out[m:x.size - m] = np.correlate(x, k / (dt * float(k @ k)), mode="valid")
    tau = k * dt                     # the edge windows, timed from their centre
    for window, rows, at in ((x[:n], slice(0, m), tau[:m]), (x[-n:], slice(x.size - m, x.size), tau[-m:])):
        c2, c1, _ = np.polyfit(tau, window, 2)
        out[rows] = 2.0 * c2 * at + c1
    return out


SPIKE_WINDOW = 7      # samples of the running median a spike stands out of (3 either side)
SPIKE_NOISE = 50.0    # (chosen) times the record's own scatter about that median
SPIKE_RANGE = 2.0     # (chosen) and twice the signal's robust range (1st to 99th percentile): a real
                      # peak, however sharp, stays within the range the record spans


def worst_spike(x: np.ndarray) -> tuple[int, float] | None:
    """(index, ratio) of the sample that stands furthest out of its neighbours, where the record's
    own noise cannot explain it; None where none does.

    A sample is a spike when it leaves the running median of SPIKE_WINDOW samples by more than
    SPIKE_NOISE times the scatter of the whole record about that median (1.4826·MAD, floored at
    the record's quantisation step) and by more than SPIKE_RANGE times the signal's robust range:
    a step or a ramp follows its running median, and a peak however sharp stays within the range
    the record spans; a torn or corrupt field does neither. ratio is its distance over that scatter."""
    ok = np.nonzero(np.isfinite(x))[0]
    v = x[ok]
    if v.size < 2 * SPIKE_WINDOW:
        return None
    h = SPIKE_WINDOW // 2
    padded = np.concatenate([np.full(h, v[0]), v, np.full(h, v[-1])])
    med = np.median(np.lib.stride_tricks.sliding_window_view(padded, SPIKE_WINDOW), axis=1)
    r = np.abs(v - med)
    steps = np.abs(np.diff(v))
    quantum = float(steps[steps > 0].min()) if (steps > 0).any() else 0.0
    scatter = max(1.4826 * float(np.median(r)), quantum, 1e-300)
    lo, hi = np.percentile(v, [1, 99])
    k = int(np.argmax(r))
    if r[k] > SPIKE_NOISE * scatter and r[k] > SPIKE_RANGE * max(hi - lo, 1e-300):
        return int(ok[k]), float(r[k] / scatter)
    return None
