"""Figures of a comparison or calibration: overlays, residuals, the candidate ranking."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plots import _save, subplots
from .compare import signal_unit


def overlay_figure(model, exp, curves: dict, path: Path, title: str) -> Path:
    """Measured vs model (one curve per label, e.g. before/after), and the residuals below."""
    names = list(exp.outputs)
    fig, axes = subplots(len(names), 2, figsize=(12, 2.6 * len(names)), squeeze=False, sharex=True)
    step = max(1, exp.t.size // 4000)
    for row, name in enumerate(names):
        unit, k = signal_unit(model, name)
        meas = exp.outputs[name]
        a, b = axes[row]
        a.plot(exp.t[::step], k * meas[::step], ".", ms=1.5, color="0.45", label="measured")
        for label, pred in curves.items():
            if pred is None:
                continue
            a.plot(exp.t[::step], k * pred[name][::step], lw=1.0, label=label)
            b.plot(exp.t[::step], k * (pred[name] - meas)[::step], lw=0.7, label=label)
        a.set_ylabel(f"{name} [{unit}]")
        b.set_ylabel(f"residual {name} [{unit}]")
        b.axhline(0, color="k", lw=0.5)
        for ax in (a, b):
            ax.grid(alpha=0.3)
        if row == 0:
            # one legend, right of the right-hand panel: off the data of both
            b.legend(*a.get_legend_handles_labels(), loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
                     frameon=False)
            a.set_title("measured and model")
            b.set_title("model − measured")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title, fontsize=11)
    return _save(fig, path)


def ranking_figure(trials, path: Path, threshold: float) -> Path:
    """ΔBIC of every candidate in each round; accepted ones in red; the acceptance line."""
    labels = [f"r{t.round}: {t.candidate.component}.{t.candidate.effect}"
              + (f" + {t.partner.component}.{t.partner.effect}" if t.partner else "") for t in trials]
    delta = np.array([t.delta_bic for t in trials])
    shown = np.sign(delta) * np.log10(1 + np.abs(delta))
    fig, ax = subplots(figsize=(8, 0.32 * len(trials) + 1.6))
    colors = ["tab:red" if t.accepted else "tab:gray" for t in trials]
    ax.barh(range(len(trials)), shown, color=colors)
    ax.axvline(-np.log10(1 + threshold), color="k", ls="--", lw=0.8, label=f"ΔBIC = −{threshold:g} (accept below)")
    ax.set_yticks(range(len(trials)), labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("sign(ΔBIC)·log10(1 + |ΔBIC|) [-]")
    ax.set_title("candidate effects (red: accepted)")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3, axis="x")
    return _save(fig, path)
