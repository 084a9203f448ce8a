"""What the residual says: white at the sensor's noise, still structured, and the block bootstrap
that gives a selected effect its inclusion probability."""
from __future__ import annotations

import math

import numpy as np

from .residual import lag1


STRUCTURED = 0.5   # lag-1 autocorrelation above which a signal's residual is still structured


# A residual that is white (|lag-1| within WHITE standard errors 1/√n of a white series) at the
# sensor's noise (RMS within AT_NOISE σ) holds nothing a physical effect could explain, only noise
# an extra parameter would fit: the rounds stop there. On the crane with one missing effect this
# skips the confirming round that cost 40 % of the calibration. A fixed lag-1 of 0.1 was too
# lax: 2 % air in the loaded cylinder, absorbed by the declared fit, left lag-1 0.083 over 2 000
# samples (3.7 standard errors) and was not looked for.
WHITE, AT_NOISE = 3.0, 1.1


def white_at_noise(segments, floors=None) -> bool:
    """Every record's every weighted residual (model − data)/σ is white noise of about unit RMS; or,
    where the record's measured inputs are noisy, no larger than that noise and the sensor's
    together (floors: (record, signal) -> the inputs' share in units of σ). The inputs' share is
    slow (the circuit integrates or filters it), so such a residual is not white and need not be:
    an effect is looked for only where the residual is larger than the noise explains."""
    floors = floors or {}

    def at_noise(k, name, r):
        rms = float(np.sqrt(np.mean(r * r)))
        f = floors.get((k, name), 0.0)
        if f > 0.0:
            return rms < AT_NOISE * math.sqrt(1.0 + f * f)
        return abs(lag1(r)) < WHITE / math.sqrt(r.size) and rms < AT_NOISE
    return all(at_noise(k, name, r) for k, name, r in segments if r.size > 10)


def structured(segments) -> bool:
    """Some signal's residual in some record is not white: what a missing law leaves."""
    return any(lag1(r) > STRUCTURED for _, _, r in segments if r.size > 10)


BOOT_BLOCKS, BOOT_DRAWS = 20, 400   # blocks per record and signal; bootstrap resamples


def inclusion_probability(before, after, n_eff, k, threshold, seed) -> float:
    """Share of block-bootstrap resamples of the records on which the effect still lowers the BIC by
    more than the threshold: each record and signal cut into 20 time blocks (a block keeps the
    residual's autocorrelation), blocks drawn with replacement, the two fits' residuals compared on
    the same draw. The fits are not repeated (the fitted values held), so this measures how much
    the evidence hangs on a few parts of the data, not the fit's own variability."""
    def blocks(segments):
        return np.concatenate([[float(b @ b) for b in np.array_split(r, BOOT_BLOCKS)] for _, _, r in segments])
    rb, ra = blocks(before), blocks(after)
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, rb.size, (BOOT_DRAWS, rb.size))
    delta = n_eff * np.log(np.maximum(ra[draws].sum(1), 1e-300) / np.maximum(rb[draws].sum(1), 1e-300)) \
        + k * math.log(n_eff)
    return float(np.mean(delta < -threshold))
