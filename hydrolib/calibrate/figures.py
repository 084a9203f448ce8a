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


def term_figure(sel, trial, exps, path: Path) -> Path:
    """The sum of shapes over the rod speed (at the data's median chamber pressure), beside the
    binned residual force where a measured output is that cylinder's force: the two should agree
    where the term explains what was left."""
    from ..components.cylinder import friction_terms
    from .compare import predict
    comp = trial.candidate.component
    preds_before, th_before, th = trial.before
    model = sel.model if trial.accepted else _with_term_code(sel.model, trial)
    lay = model.layout
    k0 = lay.param_index[f"{comp}.{trial.candidate.effect}.coulomb"]
    v0 = th[lay.param_index[f"{comp}.friction_velocity"]]
    sols = [predict(model, x, th)[1] for x in exps]
    vs = np.concatenate([s[f"{comp}.velocity"] for s in sols if s is not None])
    chambers = [f"{net}.p" for net, ports in model.spec.nets.items() if (comp, "piston") in ports or (comp, "rod") in ports]
    pm = float(np.median(np.concatenate([np.mean([s[c] for c in chambers], axis=0) for s in sols if s is not None])))
    v = np.linspace(np.min(vs), np.max(vs), 401)   # over the speeds the data visited
    g = np.array([friction_terms(x, v0, pm, pm, th, k0) for x in v])
    fig, ax = subplots(figsize=(8, 4.2))
    ax.plot(v * 1e3, g, lw=1.5, color="tab:red", label="fitted sum of shapes")
    for name, x, pred in ((n, x, p) for x, p in zip(exps, preds_before) if p is not None for n in x.outputs):
        if model.spec.outputs.get(name) is not None and model.spec.outputs[name].ref == f"{comp}.force":
            sol = predict(model, x, th_before)[1]
            vel = np.interp(x.t, sol.t, sol[f"{comp}.velocity"])
            miss = pred[name] - x.outputs[name]   # friction the model before the term lacks (it subtracts)
            edges = np.linspace(v[0], v[-1], 41)
            idx = np.digitize(vel, edges)
            centre = [0.5 * (edges[i - 1] + edges[i]) for i in range(1, edges.size) if np.any(idx == i)]
            mean = [float(np.nanmean(miss[idx == i])) for i in range(1, edges.size) if np.any(idx == i)]
            ax.plot(np.array(centre) * 1e3, mean, "o", ms=3, label=f"friction the model lacked, binned ({x.name})")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(f"{comp} speed v [mm/s]")
    ax.set_ylabel("friction beyond the catalogue [N]")
    ax.set_title(f"{comp}.{trial.candidate.effect}: {'accepted' if trial.accepted else 'not taken'}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def _with_term_code(model, trial):
    from ..compiler import compile_circuit
    return compile_circuit(model.spec, emit=frozenset({f"{trial.candidate.component}.{trial.candidate.effect}"}))
