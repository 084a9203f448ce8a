"""Design metrics of section 5.3 (eq. 30-33) as the reference page defines them."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, sosfiltfilt

from .units import to_si


@dataclass(frozen=True)
class MetricSpec:
    lowering: tuple[float, float] = (13.0, 23.0)   # [s] t1, t2 of eq. 31
    steady: tuple[float, float] = (14.5, 21.5)     # [s] constant-speed lowering
    cutoff: float = 0.5                            # [Hz] low-pass giving p2_ss (eq. 30)

    @classmethod
    def from_circuit(cls, spec) -> "MetricSpec":
        m = spec.sections.get("metrics", {})
        win = lambda key, d: tuple(to_si(v, "time") for v in m[key]) if key in m else d  # noqa: E731
        cutoff = to_si(m["filter_cutoff"], "frequency") if "filter_cutoff" in m else cls.cutoff
        return cls(win("lowering", cls.lowering), win("steady", cls.steady), cutoff)


def low_pass(t: np.ndarray, x: np.ndarray, cutoff: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth (forward-backward), on a uniform grid."""
    fs = 1.0 / (t[1] - t[0])
    return sosfiltfilt(butter(2, cutoff, fs=fs, output="sos"), x)


def design_metrics(t, p2, p3, xi_cbv, ms: MetricSpec = MetricSpec()) -> dict[str, float]:
    """O [bar²·s] (eq. 30-31), steady p2/p3 maxima [bar], mean CBV opening ξ̄_cbv (eq. 33), and the
    least CBV opening at constant-speed lowering (1 when the CBV is held fully open throughout)."""
    p2_bar, p3_bar = p2 / 1e5, p3 / 1e5
    p2_ss, p3_ss = low_pass(t, p2_bar, ms.cutoff), low_pass(t, p3_bar, ms.cutoff)
    low = (t >= ms.lowering[0]) & (t <= ms.lowering[1])
    steady = (t >= ms.steady[0]) & (t <= ms.steady[1])
    osc = p2_bar - p2_ss
    return {
        "oscillation": float(np.trapezoid(osc[low] ** 2, t[low])),
        "p2_ss_max": float(p2_ss[steady].max()),
        "p3_ss_max": float(p3_ss[steady].max()),
        "xi_cbv_mean": float(xi_cbv[low].mean()),
        "xi_cbv_ss_min": float(xi_cbv[steady].min()),
    }


def solution_metrics(sol, ms: MetricSpec | None = None) -> dict[str, float]:
    ms = ms or MetricSpec.from_circuit(sol.model.spec)
    cbv = sol.model.spec.component_of_type("counterbalance_valve")
    xi = sol[f"{cbv[0].name}.opening"] if cbv else np.zeros_like(sol.t)
    return design_metrics(sol.t, sol["p2"], sol["p3"], xi, ms)
