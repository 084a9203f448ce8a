"""The canvas every figure draws on (results, optimisation, calibration): Agg, no pyplot, PNG."""
from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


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
