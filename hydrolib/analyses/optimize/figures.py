"""Figures of an optimisation: convergence, the grid map, the optimum's pressures (Fig. 15-18)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

import matplotlib

from ...figure_canvas import envelope, save as _save, subplots


def _axis_label(model, name) -> tuple[str, float]:
    """A design variable's axis label and display factor (its doc's first words, unit)."""
    from ...units import display_unit
    p = model.spec.parameters[name]
    unit, k = display_unit(p.quantity)
    return f"{name} [{unit or '-'}]", k


def convergence_figure(runs: list, path: Path, ospec) -> Path:
    """e of every evaluation and the best so far, one line per optimisation (concept, min load)."""
    unit, k = ospec.load_unit
    fig, ax = subplots(figsize=(8, 4))
    for opt in runs:
        e = np.array([h[1] for h in opt.history])
        case = "" if opt.min_load is None else f", min load {opt.min_load / k:.0f} {unit}"
        line, = ax.plot(np.minimum.accumulate(e), lw=1.4, label=f"{opt.concept}{case}")
        ax.plot(e, ".", ms=3, color=line.get_color(), alpha=0.4)
    ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("error e (eq. 34) [-]")
    ax.set_title("Complex method: every evaluation (dots) and the best so far (lines)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, ncol=2 if len(runs) > 12 else 1)
    return _save(fig, path)


def grid_figure(model, gm, best: dict | None, concept: str, ospec, path: Path) -> Path:
    """Heat maps of e at the maximum load, the minimum load, and eq. 34 (first two free variables);
    ✕ and grey = a constraint violated (e = penalty), so infeasible cells never look like bad
    feasible ones. With one free variable the maps are a single row."""
    names = list(gm.axes)[:2]
    unit, k = ospec.load_unit
    two_cases = ospec.load is not None
    fig, axes = subplots(1, 3 if two_cases else 1, figsize=(13 if two_cases else 5.5, 4.2), sharey=True,
                             layout="constrained", squeeze=False)
    axes = axes[0]
    panels = ((gm.e_max, f"e at max load {ospec.max_load / k:.0f} {unit}", ~gm.ok_max),
              (gm.e_min, f"e at min load {gm.min_load / k:.0f} {unit}", ~gm.ok_min),
              (gm.e, "e, eq. 34 (mean of both)", ~gm.feasible)) if two_cases else ((gm.e, "e", ~gm.feasible),)
    if gm.e.ndim > 2:   # more than two free variables: the best over the others
        panels = tuple((p.reshape(p.shape[0], p.shape[1], -1).min(axis=2), t, b.reshape(b.shape[0], b.shape[1], -1).all(axis=2))
                       for p, t, b in panels)
    xlabel, kx = _axis_label(model, names[0])
    if len(names) == 1:
        panels = tuple((p[:, None], t, b[:, None]) for p, t, b in panels)
        ys, ylabel, ky = np.array([0.0]), "other variables as declared", 1.0
    else:
        ylabel, ky = _axis_label(model, names[1])
        ys = gm.axes[names[1]] * ky
    xs = gm.axes[names[0]] * kx
    cmap = matplotlib.colormaps["viridis"].copy()
    cmap.set_bad("0.75")
    for ax, (val, title, violated) in zip(axes, panels):
        shown = np.ma.masked_where(violated.T, np.log10(np.clip(val.T, 1e-2, 1.0)))
        im = ax.imshow(shown, origin="lower", aspect="auto", cmap=cmap,
                       vmin=-2, vmax=0, extent=(-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5))
        bad = np.argwhere(violated)
        ax.plot(bad[:, 0], bad[:, 1], "x", color="k", ms=4, mew=0.8, label="constraint violated")
        if best is not None:
            bx = np.interp(best[names[0]] * kx, xs, np.arange(len(xs)))
            by = np.interp(best[names[1]] * ky, ys, np.arange(len(ys))) if len(names) > 1 else 0.0
            ax.plot(bx, by, "*", color="r", ms=14, mec="k", label="optimum (Complex)")
        step_x = max(1, len(xs) // 10)
        ax.set_xticks(range(0, len(xs), step_x), [f"{x:.3g}" for x in xs[::step_x]])
        step = max(1, len(ys) // 8)
        ax.set_yticks(range(0, len(ys), step) if len(names) > 1 else [],
                      [f"{y:.3g}" for y in ys[::step]] if len(names) > 1 else [])
        ax.set_xlabel(xlabel)
        ax.set_title(title, fontsize=10)
    axes[0].set_ylabel(ylabel)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8)
    fig.colorbar(im, ax=list(axes), label="log10 e [-] (grey: infeasible)", shrink=0.9)
    fig.suptitle(f"concept {concept}: the design space", fontsize=11)
    fig.savefig(path, dpi=110)
    return path


def optimum_figure(sols: list, labels: list[str], title: str, path: Path) -> Path:
    """The declared pressure outputs of the optimum at each case, as the paper's Fig. 15-18."""
    from ...compile.model import output_label, outputs_of
    fig, axes = subplots(len(sols), 1, figsize=(8, 3.2 * len(sols)), sharex=True, squeeze=False)
    for ax, sol, label in zip(axes[:, 0], sols, labels):
        (quantity, names), = list(outputs_of(sol.model, "pressure").items())[:1] or [("pressure", [])]
        for name in names:
            # every column's min and max (one sample in five hid the peaks the optimum is judged by)
            ax.plot(*envelope(sol.t, sol[name] / 1e5), lw=0.9, label=output_label(sol.model, name))
        ax.set_ylabel("pressure [bar]")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        if names:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=11)
    return _save(fig, path)
