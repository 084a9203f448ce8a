"""Every non-smooth law regularised once, here (the paper's eq. 4, 8, 12-13 need them).

Plain float functions with no globals but each other and `math`: the compiler copies their source
into the generated module, so the same text runs as Python or is compiled by numba.
"""
import math


def signed_sqrt(dp, dp_t):
    """sign(dp)·sqrt|dp| with a laminar region below dp_t [Pa]: dp / (dp² + dp_t²)^(1/4) (eq. 4)."""
    return dp / math.sqrt(math.sqrt(dp * dp + dp_t * dp_t))


def clip01(x):
    """A relative opening ξ limited to [0, 1] (eq. 4)."""
    return min(1.0, max(0.0, x))


def sat(x, x0):
    """clip(x/x0, -1, 1): the friction direction of eq. 8 written as one expression."""
    return min(1.0, max(-1.0, x / x0))


def pwl(x, xs, ys):
    """Piecewise-linear opening table, clamped at both ends (a spool edge of Fig. 6)."""
    n = xs.shape[0]
    if x <= xs[0]:
        return ys[0]
    for i in range(1, n):
        if x <= xs[i]:
            w = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + w * (ys[i] - ys[i - 1])
    return ys[n - 1]


def follow_band(target, current, band):
    """Hysteresis: the output moves only when the target leaves a band of ±band/2 around it."""
    half = 0.5 * band
    if target > current + half:
        return target - half
    if target < current - half:
        return target + half
    return current
