"""The eq. 30 low-pass written out (hydrolib/analyses/filters.py) against scipy.signal, the reference."""
import numpy as np
import pytest
from scipy.signal import butter, savgol_filter, sosfiltfilt

from hydrolib.analyses.filters import butter2, lowpass_filtfilt, savgol_slope


@pytest.mark.parametrize("cutoff, fs", [(0.5, 1000.0), (2.0, 1000.0), (5.0, 200.0), (40.0, 100.0)])
def test_the_butterworth_coefficients_are_scipys(cutoff, fs):
    sos = butter(2, cutoff, fs=fs, output="sos")[0]
    np.testing.assert_allclose(butter2(cutoff, fs), [sos[0], sos[1], sos[2], sos[4], sos[5]], rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("seed", range(4))
def test_the_forward_backward_filter_is_sosfiltfilt(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(20, 30000))
    t = np.arange(n) * 1e-3
    x = 100 * np.sin(2 * np.pi * 0.3 * t) + 30 * np.sin(2 * np.pi * 7 * t) + rng.normal(0, 5, n) + 150
    cutoff = float(rng.uniform(0.2, 20))
    expect = sosfiltfilt(butter(2, cutoff, fs=1000.0, output="sos"), x)
    np.testing.assert_allclose(lowpass_filtfilt(x, cutoff, 1000.0), expect, rtol=1e-9, atol=1e-9 * np.abs(x).max())


def test_a_constant_passes_unchanged_and_a_fast_sine_is_removed():
    t = np.arange(20000) * 1e-3
    assert np.allclose(lowpass_filtfilt(np.full(t.size, 42.0), 1.0, 1000.0), 42.0, atol=1e-9)
    y = lowpass_filtfilt(np.sin(2 * np.pi * 50 * t), 1.0, 1000.0)
    assert np.abs(y[2000:-2000]).max() < 1e-3       # |H|² at 50 f_c: (1/50)^8 of it is left


@pytest.mark.parametrize("seed", range(4))
def test_the_savitzky_golay_slope_is_scipys(seed):
    rng = np.random.default_rng(seed)
    size, n, dt = int(rng.integers(12, 20000)), int(rng.choice([5, 7, 9, 11, 21])), float(rng.uniform(1e-3, 0.02))
    t = np.arange(size) * dt
    x = 30 * np.sin(2 * np.pi * 0.7 * t) + rng.normal(0, 0.05, size) + 5 * t ** 2
    expect = savgol_filter(x, n, 2, deriv=1, delta=dt)
    np.testing.assert_allclose(savgol_slope(x, n, dt), expect, rtol=1e-9, atol=1e-9 * np.abs(expect).max())


def test_the_slope_of_a_parabola_is_exact():
    t = np.arange(200) * 0.01
    np.testing.assert_allclose(savgol_slope(3 * t ** 2 - t + 2, 9, 0.01), 6 * t - 1, atol=1e-9)
