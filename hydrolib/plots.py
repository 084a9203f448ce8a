"""Figures a person would rather look at than read: the paper's Fig. 10-13 for any crane-like run."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _has(sol, name) -> bool:  # noqa: D103
    try:
        sol[name]
        return True
    except KeyError:
        return False


class _Every:
    """Every k-th sample of a solution: 200 Hz still draws a 10 Hz oscillation, and draws fast."""

    def __init__(self, sol, k):
        self.sol, self.k, self.t = sol, k, sol.t[::k]

    def __getitem__(self, name):
        return self.sol[name][::self.k]


def _time_plot(t, series, ylabel, title, path, height) -> Path:
    fig, ax = plt.subplots(figsize=(8, height))
    for y, label in series:
        ax.plot(t, y, label=label, lw=0.9)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title.strip())
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def simulation_figures(sol, out: Path, title: str = "") -> list[Path]:
    """Fig. 10-11 (references vs position), Fig. 12-13 (p1, p2, p3), spool and CBV opening."""
    spec, files = sol.model.spec, []
    ref = next((c.name for c in spec.components.values() if c.type == "velocity_reference"), None)
    sol = _Every(sol, max(1, int(round(1.0 / (200.0 * (sol.t[1] - sol.t[0]))))))
    t = sol.t
    if ref and _has(sol, "s"):
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        a1.plot(t, sol[f"{ref}.velocity"], label="v_ref")
        a1.set_ylabel("velocity [m/s]")
        a1.legend(loc="upper right")
        a1.set_title(f"{title} velocity reference (Fig. 10) and position (Fig. 11)".strip())
        a2.plot(t, sol[f"{ref}.position"], "--", label="s_ref")
        a2.plot(t, sol["s"], label="s")
        a2.set_xlabel("time [s]")
        a2.set_ylabel("position [m]")
        a2.legend(loc="upper right")
        files.append(_save(fig, out / "position.png"))
    pressures = [n for n in ("p1", "p2", "p3") if n in spec.outputs]
    if pressures:
        files.append(_time_plot(t, [(sol[n] / 1e5, n) for n in pressures], "pressure [bar]",
                                f"{title} system pressures (Fig. 12-13)", out / "pressures.png", 4.5))
    openings = [(f"{c.name}.opening", f"ξ_cbv ({c.name})") for c in spec.component_of_type("counterbalance_valve")]
    openings += [(f"{c.name}.spool", f"spool y ({c.name})") for c in spec.component_of_type("directional_valve")]
    if openings:
        files.append(_time_plot(t, [(sol[n], label) for n, label in openings], "opening, spool position [-]",
                                f"{title} spool position and CBV opening", out / "openings.png", 3.8))
    return files


def natural_frequency_figure(fig9: dict, out: Path) -> Path:
    """Fig. 9: ω_sys over the stroke for each load case, with the valve bandwidth drawn in."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for m, w in sorted(fig9["curves"].items(), reverse=True):
        ax.plot(fig9["stroke"], w, label=f"{m:g} kg")
    ax.axhline(fig9["bandwidth"], color="k", ls="--", label=f"DCV bandwidth ω_v = {fig9['bandwidth']:g} rad/s")
    ax.set_xlabel("piston position s [m]")
    ax.set_ylabel("natural frequency ω_sys [rad/s]")
    ax.set_title("hydraulic-mechanical natural frequency (Fig. 9)")
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    return _save(fig, out / "natural_frequency.png")
