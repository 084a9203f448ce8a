"""Measured-like data from the tool's own circuits: one effect switched on, sensor noise added."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from hydrolib.api import load_model
from hydrolib.analyses.calibrate.data import derivative
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS

STABLE = {"psi": "1.5", "cv_bt": "0.85e-6"}   # the crane's CBV+DCV design: no limit cycle to chase


def write_csv(path: Path, columns: dict[str, np.ndarray]) -> Path:
    with path.open("w") as fh:
        fh.write(",".join(columns) + "\n")
        np.savetxt(fh, np.column_stack(list(columns.values())), delimiter=",", fmt="%.9g")
    return path


def crane_data(path: Path, values: dict, seed=0, noise=True) -> Path:
    """The crane cycle at 200 Hz: u_ref as it drove the valve; p1-p3 ± 0.5 bar, s ± 0.5 mm."""
    model, _ = load_model(CIRCUITS / "crane.yaml", STABLE)
    sol = simulate(model, values=values)
    rng = np.random.default_rng(seed)
    k = slice(None, None, 5)
    t = sol.t[k]
    noisy = lambda x, sd: x + (rng.normal(0, sd, x.size) if noise else 0)  # noqa: E731
    cols = {"time [s]": t, "u_ref [-]": sol["u_ref"][k]}
    for name in ("p1", "p2", "p3"):
        cols[f"{name} [bar]"] = noisy(sol[name][k] / 1e5, 0.5)
    cols["s [mm]"] = noisy(sol["s"][k] * 1e3, 0.5)
    return write_csv(path, cols)


def cbv_bench_data(path: Path, values: dict, seed=0, noise=True) -> Path:
    """The bench of section 3.4 with the flow ramped up and back down; p2 ± 0.5 bar."""
    model, _ = load_model(CIRCUITS / "cbv_bench.yaml")
    t = np.linspace(0, 45, 4501)
    q = np.interp(t, [0, 1, 21, 23, 43, 45], [0, 0, 100, 100, 0, 0]) / 60000
    p1 = 1e5 + 2e5 * (q / (100 / 60000)) ** 2
    p3 = np.full_like(t, 25e5)
    sol = simulate(model, 45.0, values=values, data={"Q": (t, q), "p1": (t, p1), "p3": (t, p3)}, t_out=t)
    p2 = sol["p2"] / 1e5 + (np.random.default_rng(seed).normal(0, 0.5, t.size) if noise else 0)
    return write_csv(path, {"time [s]": t, "Q [l/min]": q * 60000, "p1 [bar]": p1 / 1e5, "p3 [bar]": p3 / 1e5,
                            "p2 [bar]": p2})


def seal_data(folder: Path, values: dict, seed=0) -> list[Path]:
    """The seal bench at 1 and 5 bar with a rod speed that varies (so b·v differs from F_s); F ± 0.2 N."""
    model, _ = load_model(CIRCUITS / "seal_friction.yaml")
    t = np.linspace(0, 20, 2001)
    s = 0.018 * (1 - np.cos(2 * np.pi * t / 5)) * (1 + 0.5 * np.sin(2 * np.pi * t / 7))
    rng, paths = np.random.default_rng(seed), []
    for bar in (1.0, 5.0):
        p = np.full_like(t, bar * 1e5)
        sol = simulate(model, 20.0, values=values, data={"s": (t, s), "v": (t, derivative(t, s)), "p": (t, p)},
                       t_out=t)
        paths.append(write_csv(folder / f"seal_{bar:.0f}bar.csv", {
            "time [s]": t, "s [mm]": s * 1e3, "p [bar]": p / 1e5, "F [N]": sol["F"] + rng.normal(0, 0.2, t.size)}))
    return paths
