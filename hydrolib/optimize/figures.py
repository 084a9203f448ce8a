"""Figures of an optimisation: convergence, the grid map, the optimum's pressures (Fig. 15-18)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plots import _save, plt


def convergence_figure(runs: list, path: Path) -> Path:
    """e of every evaluation and the best so far, one line per optimisation (concept, min load)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    for opt in runs:
        e = np.array([h[1] for h in opt.history])
        line, = ax.plot(np.minimum.accumulate(e), lw=1.4, label=f"{opt.concept}, min load {opt.min_load:.0f} kg")
        ax.plot(e, ".", ms=3, color=line.get_color(), alpha=0.4)
    ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("error e (eq. 34) [-]")
    ax.set_title("Complex method: every evaluation (dots) and the best so far (lines)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper right", ncol=2 if len(runs) > 6 else 1)
    return _save(fig, path)


def grid_figure(gm, best: dict | None, concept: str, max_load: float, path: Path) -> Path:
    """Heat maps of e at the maximum load, the minimum load, and eq. 34; ✕ = a constraint violated.

    With one free variable (the classical concept) the maps are a single row."""
    names = list(gm.axes)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), sharey=True, layout="constrained")
    panels = ((gm.e_max, f"e at max load {max_load:.0f} kg", ~gm.ok_max),
              (gm.e_min, f"e at min load {gm.min_load:.0f} kg", ~gm.ok_min),
              (gm.e, "e, eq. 34 (mean of both)", ~gm.feasible))
    if len(names) == 1:   # classical: ψ only, drawn as one row
        panels = tuple((p[:, None], t, b[:, None]) for p, t, b in panels)
        ys, ylabel = np.array([0.0]), "Cv_BT as declared"
    else:
        ys, ylabel = gm.axes[names[1]] * 1e6, "Cv_BT [1e-6 m³/s/√Pa]"
    xs = gm.axes[names[0]]
    for ax, (val, title, violated) in zip(axes, panels):
        im = ax.imshow(np.log10(np.clip(val.T, 1e-2, 1.0)), origin="lower", aspect="auto", cmap="viridis",
                       vmin=-2, vmax=0, extent=(-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5))
        bad = np.argwhere(violated)
        ax.plot(bad[:, 0], bad[:, 1], "x", color="w", ms=4, mew=0.8)
        if best is not None:
            bx = np.interp(best[names[0]], xs, np.arange(len(xs)))
            by = np.interp(best[names[1]] * 1e6, ys, np.arange(len(ys))) if len(names) > 1 else 0.0
            ax.plot(bx, by, "*", color="r", ms=14, mec="k", label="optimum (Complex)")
        ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
        step = max(1, len(ys) // 8)
        ax.set_yticks(range(0, len(ys), step) if len(names) > 1 else [],
                      [f"{y:.2f}" for y in ys[::step]] if len(names) > 1 else [])
        ax.set_xlabel("ψ (pilot area ratio) [-]")
        ax.set_title(title, fontsize=10)
    axes[0].set_ylabel(ylabel)
    axes[0].legend(loc="upper right", fontsize=7, framealpha=0.8)
    fig.colorbar(im, ax=axes.ravel().tolist(), label="log10 e [-]", shrink=0.9)
    fig.suptitle(f"concept {concept}: the design space (✕: a constraint violated, e = 1)", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def optimum_figure(sols: list, labels: list[str], title: str, path: Path) -> Path:
    """p1, p2, p3 of the optimum at each load, as the paper's Fig. 15-18."""
    fig, axes = plt.subplots(len(sols), 1, figsize=(8, 3.2 * len(sols)), sharex=True, squeeze=False)
    for ax, sol, label in zip(axes[:, 0], sols, labels):
        for name in ("p1", "p2", "p3"):
            ax.plot(sol.t[::5], sol[name][::5] / 1e5, lw=0.9, label=name)
        ax.set_ylabel("pressure [bar]")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=11)
    return _save(fig, path)
