"""Figures a person would rather look at than read: the declared outputs by quantity, any circuit."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..figure_canvas import envelope, save as _save, subplots
from ..component import hook
from ..compile.model import output_label, outputs_of  # noqa: F401  (read from here too)


class _Envelope:
    """A solution drawn as a screen shows it (figure_canvas.envelope): every peak of an
    oscillation stays drawn however long the run, and draws fast."""

    def __init__(self, sol):
        self.sol = sol

    def series(self, name, scale):
        """(t, values·scale) of a signal, enveloped where it is long."""
        return envelope(self.sol.t, self.sol[name] * scale)


# figure file per quantity of the declared outputs (position.png keeps the paper's Fig. 10-11 name)
GROUPS = {"pressure": ("pressures.png", "pressure [bar]", 1e-5, "pressures"),
          "length": ("position.png", "position [m]", 1.0, "positions"),
          "velocity": ("velocity.png", "velocity [m/s]", 1.0, "velocities"),
          "flow": ("flows.png", "flow [l/min]", 6e4, "flows"),
          "force": ("forces.png", "force [kN]", 1e-3, "forces"),
          "angle": ("angles.png", "angle [deg]", 57.29577951308232, "angles"),
          "openings": ("openings.png", "opening, spool position [-]", 1.0, "openings and spool positions")}


def _component_series(model) -> dict[str, list[tuple[str, str]]]:
    """Signals the components offer for the figures (a CBV's opening, a reference's position)."""
    groups: dict[str, list[tuple[str, str]]] = {}
    for comp in model.spec.components.values():
        for signal, label, group in hook(comp, "figure_signals", ()):   # (record, legend label, group)
            groups.setdefault(group, []).append((f"{comp.name}.{signal}", f"{label} — {comp.name}"))
    return groups


class _Sheet:
    """One figure drawn again for each group: its axes, ticks and grid are made once (a fresh
    figure's are a fifth of its cost), the lines and the legend replaced each time."""

    def __init__(self):
        self.fig, self.ax = subplots(figsize=(9, 4.2))
        self.ax.set_xlabel("time [s]")
        self.ax.grid(alpha=0.3)

    def plot(self, series, ylabel, title, path) -> Path:
        ax = self.ax
        for line in list(ax.lines):
            line.remove()
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        ax.set_prop_cycle(None)                 # each figure's colours from the first again
        for (t, y), label in series:
            ax.plot(t, y, label=label, lw=0.9)
        ax.relim()
        ax.autoscale_view()
        ax.set_ylabel(ylabel)
        ax.set_title(title.strip())
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)  # off the data
        # room for the legend from its longest label (8 pt text: about 4.6 pt a character, plus the line)
        legend_in = (4.6 * max(len(label) for _, label in series) + 40) / 72
        return _save(self.fig, path, {"left": 0.08, "bottom": 0.12, "top": 0.92,
                                      "right": max(0.45, 1 - 0.015 - legend_in / self.fig.get_figwidth())})


def simulation_figures(sol, out: Path, title: str = "") -> list[Path]:
    """One figure per quantity of the declared outputs, with the signals components offer."""
    from ..units import si_factor
    model, files = sol.model, []
    offered = _component_series(model)
    sol = _Envelope(sol)
    sheet = None
    declared = outputs_of(model)   # the declared outputs' figures first, in the outputs' order
    for group, names in {**declared, **{g: [] for g in offered if g not in declared}}.items():
        filename, ylabel, k, what = GROUPS.get(group, ("signals.png", "value", 1.0, "other outputs"))
        series = []
        for n in names:
            unit = model.spec.outputs[n].unit
            scale = 1.0 / si_factor(unit) if unit not in ("", "-") else 1.0
            series.append((sol.series(n, scale), output_label(model, n)))
            if group in GROUPS and unit not in ("", "-"):
                ylabel = f"{ylabel.split(' [')[0]} [{unit}]"
        series += [(sol.series(n, k), label) for n, label in offered.get(group, [])]
        if series:
            sheet = sheet or _Sheet()
            files.append(sheet.plot(series, ylabel, f"{title} {what}", out / filename))
    return files


def natural_frequency_figure(fig9: dict, out: Path) -> Path:
    """Fig. 9: ω_sys over the stroke for each load case, with the valve bandwidth drawn in."""
    fig, ax = subplots(figsize=(7, 4.2))
    for m, w in sorted(fig9["curves"].items(), reverse=True):
        ax.plot(fig9["stroke"], w, label=f"{m:g} kg")
    if "bandwidth" in fig9:
        ax.axhline(fig9["bandwidth"], color="k", ls="--", label=f"DCV bandwidth ω_v = {fig9['bandwidth']:g} rad/s")
    ax.set_xlabel("piston position s [m]")
    ax.set_ylabel("natural frequency ω_sys [rad/s]")
    ax.set_title("hydraulic-mechanical natural frequency (Fig. 9)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax.grid(alpha=0.3)
    return _save(fig, out / "natural_frequency.png")


def bode_figure(omega, g, param: str, output: str, path: Path) -> Path:
    """Bode plot of G(jω) from a parameter to an output: magnitude (dB of SI per SI) and phase."""
    import numpy as np
    fig, (ax1, ax2) = subplots(2, 1, figsize=(8, 5.5), sharex=True)
    ax1.semilogx(omega, 20 * np.log10(np.maximum(np.abs(g), 1e-300)), lw=1.0)
    ax1.set_ylabel("|G| [dB, SI]")
    ax1.set_title(f"frequency response {param} → {output}")
    ax2.semilogx(omega, np.degrees(np.unwrap(np.angle(g))), lw=1.0)
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel("ω [rad/s]")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
    return _save(fig, path)


def damping_map_figure(dm: dict, path: Path) -> Path:
    """Least damping ratio at the operating point over two design variables; ζ < 0 crossed."""
    import numpy as np
    names = list(dm["axes"])
    z = np.array([np.nan if v is None else v for v in dm["least_damping_ratio"]], float).reshape(dm["shape"])
    if z.ndim == 1:
        z = z[:, None]
    rows, cols = dm["axes"][names[0]], dm["axes"][names[1]] if len(names) > 1 else [0.0]
    fig, ax = subplots(figsize=(7.5, 4.5))
    im = ax.pcolormesh(np.arange(len(cols)), np.arange(len(rows)), z, shading="nearest", cmap="RdYlGn",
                       vmin=-0.1, vmax=0.1)
    bad = np.argwhere(z < 0)
    ax.plot(bad[:, 1], bad[:, 0], "kx", ms=5, lw=0.8, label="ζ < 0: oscillates by itself")
    ax.set_yticks(np.arange(len(rows)), [f"{v:g}" for v in rows])
    ticks = np.linspace(0, len(cols) - 1, min(6, len(cols))).round().astype(int)
    ax.set_xticks(ticks, [f"{cols[i]:.3g}" for i in ticks])
    ax.set_ylabel(names[0])
    if len(names) > 1:
        ax.set_xlabel(names[1])
    ax.set_title(f"least damping ratio ζ at the operating point near t = {dm['at']:g} s")
    ax.legend(loc="upper left", bbox_to_anchor=(1.25, 1.0), fontsize=8, frameon=False)
    fig.colorbar(im, ax=ax, label="ζ")
    return _save(fig, path)


def energy_figure(audit: dict, path: Path, title: str = "") -> Path:
    """Where the supplied energy goes, one stacked bar per phase: each component's loss, the work
    on the loads, the oil's storage, as shares of what the sources supplied (the largest named, the
    rest as 'other')."""
    phases = list(audit["phases"])
    parts: dict[str, list[float]] = {}
    for k, phase in enumerate(phases):
        row = audit["phases"][phase]
        supplied = row["supplied_J"] or 1.0
        for name, c in row["components"].items():
            value = c["loss_J"] if c["role"] in ("loss", "source") else c["net_J"] if c["role"] in ("load", "storage") else 0.0
            label = {"load": f"{name} (work on the load)", "source": f"{name} (its own losses)"}.get(c["role"], name)
            parts.setdefault(label, [0.0] * len(phases))[k] = 100.0 * value / supplied
        parts.setdefault("oil stored", [0.0] * len(phases))[k] = 100.0 * row["stored_J"] / supplied
    ranked = sorted(parts, key=lambda n: -max(abs(v) for v in parts[n]))
    shown, rest = ranked[:9], ranked[9:]
    if rest:
        parts["other"] = [sum(parts[n][k] for n in rest) for k in range(len(phases))]
        shown.append("other")
    fig, ax = subplots(figsize=(9, max(3.4, 1.2 + 0.6 * len(phases))))
    left_pos, left_neg = np.zeros(len(phases)), np.zeros(len(phases))
    for name in shown:
        v = np.array(parts[name])
        start = np.where(v >= 0, left_pos, left_neg)
        ax.barh(phases, v, left=start, label=name, height=0.6)
        left_pos, left_neg = left_pos + np.maximum(v, 0), left_neg + np.minimum(v, 0)
    ax.set_xlabel("share of the energy the sources supplied [%]")
    ax.set_title(f"{title} where the energy goes".strip())
    ax.invert_yaxis()
    ax.grid(alpha=0.3, axis="x")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    legend_in = (4.6 * max(len(n) for n in shown) + 40) / 72
    return _save(fig, path, {"left": 0.12, "bottom": 0.5 / fig.get_figheight() + 0.1, "top": 0.85,
                             "right": max(0.45, 1 - 0.015 - legend_in / fig.get_figwidth())})
