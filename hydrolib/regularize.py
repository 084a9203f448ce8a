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


def pwl(x, v, a, n):
    """Piecewise-linear opening table, clamped at both ends (a spool edge of Fig. 6).

    The n breakpoints are v[a:a+n] and their values v[a+n:a+2n]. Offsets, not slices: a slice is
    a new array object with a reference count, and eight of them cost half of a crane rhs call.
    """
    if x <= v[a]:
        return v[a + n]
    for i in range(1, n):
        if x <= v[a + i]:
            w = (x - v[a + i - 1]) / (v[a + i] - v[a + i - 1])
            return v[a + n + i - 1] + w * (v[a + n + i] - v[a + n + i - 1])
    return v[a + 2 * n - 1]


def table_at(t, tab, row):
    """Row `row` of a data table at time t: linear between the samples tab[0] (increasing) and
    held outside them, as np.interp; by index, since two row slices per call cost more than the
    binary search."""
    n = tab.shape[1]
    if t <= tab[0, 0]:
        return tab[row, 0]
    if t >= tab[0, n - 1]:
        return tab[row, n - 1]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tab[0, mid] <= t:
            lo = mid
        else:
            hi = mid
    w = (t - tab[0, lo]) / (tab[0, hi] - tab[0, lo])
    return tab[row, lo] + w * (tab[row, hi] - tab[row, lo])


def follow_band(target, current, band):
    """Hysteresis: the output moves only when the target leaves a band of ±band/2 around it."""
    half = 0.5 * band
    if target > current + half:
        return target - half
    if target < current - half:
        return target + half
    return current
