"""The canvas every figure draws on (results, optimisation, calibration): Agg, no pyplot, PNG."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


ENVELOPE_BINS = 2000   # columns of a figure's time axis that each keep their min and max (a 9 in figure is ~900 px)


def envelope(t, x, bins: int = ENVELOPE_BINS) -> tuple[np.ndarray, np.ndarray]:
    """(t, x) as a screen shows them: where x has more than 2·bins samples, each of about `bins`
    stretches of time keeps its lowest and its highest sample, in their order. A stride would skip
    what lies between its samples (a pressure spike, an outlier in a residual); this keeps every
    peak and draws as fast. A stretch that is all NaN stays NaN (a break in the line)."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    if x.size <= 2 * bins:
        return t, x
    k = x.size // bins
    pad = -x.size % k          # the last, partial stretch filled with its own last sample: drawn too
    xb = np.concatenate([x, np.repeat(x[-1:], pad)]).reshape(-1, k)
    tb = np.concatenate([t, np.repeat(t[-1:], pad)]).reshape(-1, k)
    nan = np.isnan(xb)
    lo, hi = np.argmin(np.where(nan, np.inf, xb), axis=1), np.argmax(np.where(nan, -np.inf, xb), axis=1)
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    rows = np.arange(xb.shape[0])
    return (np.column_stack([tb[rows, first], tb[rows, second]]).ravel(),
            np.column_stack([xb[rows, first], xb[rows, second]]).ravel())


def subplots(*args, figsize=(8, 4), layout=None, **kwargs):
    """(figure, axes) drawn by the non-interactive Agg canvas: no pyplot, no GUI backend, no global
    figure registry (pyplot costs a quarter of a second to import and keeps figures alive)."""
    fig = Figure(figsize=figsize, layout=layout)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(*args, **kwargs)


def save(fig, path: Path, margins: dict | None = None) -> Path:
    """Save as PNG at 110 dpi. Given margins, the axes are placed by them: tight_layout draws the figure
    once more only to measure it, a third of a figure's cost."""
    fig.subplots_adjust(**margins) if margins else fig.tight_layout()
    # zlib level 1: a sixth of the PNG encoding time of the default 6, for files ~20 % larger
    fig.savefig(path, dpi=110, pil_kwargs={"compress_level": 1})
    return path
