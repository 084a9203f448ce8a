"""Figures of a comparison or calibration: overlays, residuals, the candidate ranking."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...component import Run, hook
from ...figure_canvas import ENVELOPE_BINS, envelope, save as _save, subplots
from .compare import signal_unit


GAP = 5.0   # a sample interval this many times the median one is a gap in the record


def _gaps(t: np.ndarray) -> np.ndarray:
    """Indices of the samples that follow a gap in the record (an interval GAP times the median)."""
    dt = np.diff(t)
    return np.flatnonzero(dt > GAP * np.median(dt)) + 1 if dt.size else np.array([], int)


def broken_at_gaps(t: np.ndarray, *ys: np.ndarray) -> tuple:
    """t and each y with a NaN put into every gap of the record, so that a line is not drawn across
    time without data (the seal bench pauses for seconds: a straight line there looks measured)."""
    gaps = _gaps(t)
    return tuple(np.insert(np.asarray(x, float), gaps, np.nan) for x in (t, *ys))


def drawn(t: np.ndarray, y: np.ndarray) -> tuple:
    """(t, y) as the figure draws them: each piece of the record between its gaps enveloped (its
    share of the screen's columns keeps its min and max), a NaN between pieces (broken_at_gaps):
    every spike of a record, or of its residual, stays in the figure, where a stride would show
    one sample in a few."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    cuts = _gaps(t)
    out_t, out_y = [], []
    for pt, py in zip(np.split(t, cuts), np.split(y, cuts)):
        et, ey = envelope(pt, py, max(1, round(ENVELOPE_BINS * pt.size / max(t.size, 1))))
        out_t += [et, [np.nan]]
        out_y += [ey, [np.nan]]
    return np.concatenate(out_t[:-1]), np.concatenate(out_y[:-1])


def overlay_figure(model, exp, curves: dict, path: Path, title: str, fine=None) -> Path:
    """Measured vs model (one curve per label, e.g. before/after), and the residuals below; `fine`
    (a solution on a uniform grid) draws the model between the data's samples too."""
    names = list(exp.outputs)
    fig, axes = subplots(len(names), 2, figsize=(12, 2.6 * len(names)), squeeze=False, sharex=True)
    for row, name in enumerate(names):
        unit, k = signal_unit(model, name)
        meas = exp.outputs[name]
        a, b = axes[row]
        a.plot(*drawn(exp.t, k * meas), ".", ms=1.5, color="0.45", label="measured")
        for label, pred in curves.items():
            if pred is None:
                continue
            a.plot(*drawn(exp.t, k * pred[name]), lw=1.0, label=label)
            b.plot(*drawn(exp.t, k * (pred[name] - meas)), lw=0.7, label=label)
        if fine is not None:
            a.plot(*envelope(fine.t, k * fine[name]), lw=0.6, color="k", alpha=0.6, label="model between samples")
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
    # placed by fixed margins (inches: the y labels, the legend's 1.9 in at the right, the titles):
    # tight_layout draws the figure once more only to measure it, a third of its cost
    w, h = fig.get_figwidth(), fig.get_figheight()
    return _save(fig, path, {"left": 0.8 / w, "right": 1 - 1.9 / w, "bottom": 0.5 / h, "top": 1 - 0.65 / h,
                             "wspace": 0.22, "hspace": 0.18})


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
    # fixed margins: the longest label at 8 pt (about 4.2 pt a character) sets the left one
    w, h = fig.get_figwidth(), fig.get_figheight()
    left = min(0.6, (4.2 * max(len(x) for x in labels) + 20) / 72 / w)
    return _save(fig, path, {"left": left, "right": 0.97, "bottom": 0.6 / h, "top": 1 - 0.4 / h})


def term_figure(sel, trial, exps, path: Path) -> Path:
    """A sparse term's fitted sum over its variable (the component draws it), beside the binned
    residual where a measured output is the quantity it acts on: the two agree where the term
    explains what was left."""
    from .compare import predict
    cname, effect = trial.candidate.component, trial.candidate.effect
    preds_before, th_before, th = trial.before
    model = sel.model if trial.accepted else _with_term_code(sel.model, trial)
    comp, lay = model.spec.components[cname], model.layout
    value = lambda n: float(th[lay.param_index[f"{cname}.{effect}.{n}"]])  # noqa: E731
    sol = predict(model, exps[0], th)[1]
    own = hook(comp, "term_curve")   # (x record, x, y, x label, y label, y record), or None
    curve = own(effect, value, Run.of(sol)) if sol is not None and own is not None else None
    fig, ax = subplots(figsize=(8, 4.2))
    if curve is not None:
        x_rec, x, y, x_label, y_label, y_rec = curve
        if isinstance(y, dict):   # one sum per part of the component (a valve's edges): points, by x
            for label, values in y.items():
                ax.plot(x, values, ".", ms=2, label=f"fitted sum of shapes, {label}")
        else:
            ax.plot(x, y, lw=1.5, color="tab:red", label="fitted sum of shapes")
        for exp, pred in zip(exps, preds_before):
            for name in exp.outputs:
                out = model.spec.outputs.get(name)
                if pred is None or out is None or out.ref != f"{cname}.{y_rec}":
                    continue
                before = predict(model, exp, th_before)[1]
                xs = np.interp(exp.t, before.t, before[f"{cname}.{x_rec}"])
                lacking = pred[name] - exp.outputs[name]   # what the model before the term lacks (it subtracts)
                edges = np.linspace(x[0], x[-1], 41)
                idx = np.digitize(xs, edges)
                bins = [i for i in range(1, edges.size) if np.any(idx == i)]
                ax.plot([0.5 * (edges[i - 1] + edges[i]) for i in bins],
                        [float(np.nanmean(lacking[idx == i])) for i in bins], "o", ms=3,
                        label=f"what the model lacked, binned ({exp.name})")
        ax.set_xlabel(x_label)
        ax.set_ylabel(y_label)
        ax.legend(fontsize=8)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_title(f"{cname}.{effect}: {'accepted' if trial.accepted else 'not taken'}")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def _with_term_code(model, trial):
    from ...compile.compiler import compile_circuit
    return compile_circuit(model.spec, emit=frozenset({f"{trial.candidate.component}.{trial.candidate.effect}"}))
