"""Steady-state design rules of the paper's section 4 (eq. 1-3, 6, 20-29), as pure functions.

SI in, SI out. `size_circuit` applies them to a circuit's `sizing:` section and its components.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import HydroError
from .circuit import si_at
from .units import fmt


def piston_diameter_min(f_max, eta, p_in, p_ret, phi) -> float:
    """D_p [m] ≥ sqrt(4/π · F_max / (η (p2 - φ p3))) (eq. 1, the root of the whole right side)."""
    return math.sqrt(4.0 / math.pi * f_max / (eta * (p_in - phi * p_ret)))


def rod_diameter_min(f_s, l2f_max, e) -> float:
    """D_r [m] ≥ (64 f_s (l² F)_max / (π³ E))^(1/4): Euler buckling of the rod (eq. 2)."""
    return (64.0 * f_s * l2f_max / (math.pi ** 3 * e)) ** 0.25


def max_velocity(stroke, dt, t_ramp) -> float:
    """v_max [m/s] = Δs / (Δt - t_ramp) of a trapezoidal profile (eq. 3)."""
    return stroke / (dt - t_ramp)


def max_flow(v_max, a_p) -> float:
    """Q_max [m³/s] = v_max A_p (eq. 20)."""
    return v_max * a_p


def next_rated(q, sizes) -> float | None:
    """The smallest rated flow ≥ q in a catalogue (section 4.1), None if none is large enough."""
    bigger = [s for s in sorted(sizes) if s >= q * (1 - 1e-9)]
    return bigger[0] if bigger else None


def flow_coefficient(q_nom, dp_nom) -> float:
    """Cv [m³/s/Pa^0.5] = Q_nom / sqrt(Δp_nom) from a datasheet point (eq. 6)."""
    return q_nom / math.sqrt(dp_nom)


def crack_pressure_min(p_load_max, factor=1.3) -> float:
    """p_cr,cbv [Pa] ≥ 1.3 p_load,max (eq. 22, Sun Hydraulics)."""
    return factor * p_load_max


def pilot_ratio_max(p_cr, f, eta, a_p, p3, phi) -> float:
    """ψ ≤ (p_cr - F η / A_p) / p3 - φ: no cavitation on the rod side when lowering (eq. 23-25)."""
    return (p_cr - f * eta / a_p) / p3 - phi


def feedforward_gain(a_q, q_max) -> float:
    """K_v [s/m] = A_Q / Q_max (eq. 26-29): A_p lifting, φ A_p lowering."""
    return a_q / q_max


def natural_frequency(beta, a_p, phi, v1, v2, m_eq) -> float:
    """ω_sys [rad/s] = sqrt(β A_p²/(V1 m_eq) + β (φA_p)²/(V2 m_eq)) (Fig. 9; closed CBV, DCV as flow source)."""
    return math.sqrt(beta * a_p ** 2 / (v1 * m_eq) + beta * (phi * a_p) ** 2 / (v2 * m_eq))


@dataclass
class Result:
    value: float
    quantity: str
    equation: str
    declared: float | None = None
    ok: bool | None = None
    what: str = ""

    def as_json(self, unit) -> dict:
        return {"value": float(self.value), "unit": unit, "display": fmt(self.value, self.quantity),
                "equation": self.equation, "declared": None if self.declared is None else float(self.declared),
                "ok": None if self.ok is None else bool(self.ok), "what": self.what}


NEEDS = {  # sizing input -> (quantity, equation that needs it)
    "max_force": ("force", "eq. 1-2, 25"), "efficiency": ("dimensionless", "eq. 1, 25"),
    "inlet_pressure": ("pressure", "eq. 1"), "return_pressure": ("pressure", "eq. 1"),
    "buckling_safety": ("dimensionless", "eq. 2"), "youngs_modulus": ("pressure", "eq. 2"),
    "rod_side_margin": ("pressure", "eq. 25"), "crack_factor": ("dimensionless", "eq. 22"),
}
LISTS = {"valve_sizes": ("flow", "eq. 20"), "pilot_ratios": ("dimensionless", "eq. 25"),
         "load_cases": ("mass", "eq. 21, Fig. 9")}
DATASHEET = {"cbv_datasheet": "eq. 6"}


def read_inputs(spec) -> dict:
    """The `sizing:` section in SI; a missing input names the equation that needs it."""
    src, sec = spec.source, spec.sections.get("sizing")
    if not isinstance(sec, dict):
        raise HydroError("no 'sizing:' section; hydro size needs the design inputs of section 4", spec.source.filename)
    out = {}
    for key, (q, eq) in NEEDS.items():
        out[key] = _get(src, sec, key, q, eq)
    for key, (q, eq) in LISTS.items():
        raw = sec.get(key)
        if not isinstance(raw, list) or not raw:
            raise src.error(("sizing",), f"missing sizing input '{key}' (a list of {q}s), needed by {eq}")
        out[key] = [si_at(src, ("sizing", key, i), v, q) for i, v in enumerate(raw)]
    ds = sec.get("cbv_datasheet")
    if not isinstance(ds, dict) or set(ds) != {"flow", "pressure_drop"}:
        raise src.error(("sizing",), "missing sizing input 'cbv_datasheet' {flow, pressure_drop}, needed by eq. 6")
    out["cbv_datasheet"] = (si_at(src, ("sizing", "cbv_datasheet", "flow"), ds["flow"], "flow"),
                            si_at(src, ("sizing", "cbv_datasheet", "pressure_drop"), ds["pressure_drop"], "pressure"))
    unknown = set(sec) - set(NEEDS) - set(LISTS) - set(DATASHEET)
    if unknown:
        k = sorted(unknown)[0]
        raise src.error(("sizing", k), f"unknown sizing input '{k}'")
    return out


def _get(src, sec, key, q, eq):
    if key not in sec:
        raise src.error(("sizing",), f"missing sizing input '{key}' ({q.replace('_', ' ')}), needed by {eq}")
    return si_at(src, ("sizing", key), sec[key], q)


def _one(spec, type_):
    comps = spec.component_of_type(type_)
    if len(comps) != 1:
        raise HydroError(f"hydro size needs exactly one {type_} in the circuit (found {len(comps)})", spec.source.filename)
    return comps[0]


def size_circuit(spec) -> tuple[dict[str, Result], list[str], dict]:
    """Apply section 4 to the circuit. Returns results by name, reading notes, and Fig. 9 data."""
    from .components.mechanics import boom_angle, boom_kinematics, static_force

    x = read_inputs(spec)
    cyl, cbv, dcv = (_one(spec, t).values for t in ("cylinder", "counterbalance_valve", "directional_valve"))
    boom, ref = _one(spec, "boom").values, _one(spec, "velocity_reference").values
    beta = spec.fluid.values["bulk_modulus"]
    d_p, d_r, h = cyl["piston_diameter"], cyl["rod_diameter"], cyl["stroke"]
    a_p, phi = math.pi / 4 * d_p ** 2, 1 - (d_r / d_p) ** 2
    r: dict[str, Result] = {}
    r["piston_diameter_min"] = Result(piston_diameter_min(x["max_force"], x["efficiency"], x["inlet_pressure"],
                                      x["return_pressure"], phi), "length", "eq. 1", d_p, None, "piston diameter D_p")
    l_max = boom["min_length"] + h
    r["rod_diameter_min"] = Result(rod_diameter_min(x["buckling_safety"], l_max ** 2 * x["max_force"],
                                   x["youngs_modulus"]), "length", "eq. 2", d_r, None, "rod diameter D_r (F_max at l_max)")
    v_max = max_velocity(ref["stroke"], ref["duration"], ref["ramp_time"])
    r["v_max"] = Result(v_max, "velocity", "eq. 3", None, None, "maximum velocity")
    q_max = max_flow(v_max, a_p)
    r["q_max"] = Result(q_max, "flow", "eq. 20", None, None, "required flow")
    rated = next_rated(q_max, x["valve_sizes"])
    r["valve_rated_flow"] = Result(rated or float("nan"), "flow", "eq. 20, next rated size", None, rated is not None,
                                   "DCV rated flow from the catalogue")
    rated = rated or q_max
    r["dcv_cv"] = Result(flow_coefficient(rated, dcv["compensator_pressure"]), "flow_coefficient", "eq. 6",
                         dcv["flow_coefficient"], None, "DCV Cv at the rated flow and p_0")
    r["cbv_cv"] = Result(flow_coefficient(*x["cbv_datasheet"]), "flow_coefficient", "eq. 6",
                         cbv["flow_coefficient"], None, "CBV Cv from its datasheet point")
    p_load = x["max_force"] / a_p
    r["crack_pressure_min"] = Result(crack_pressure_min(p_load, x["crack_factor"]), "pressure", "eq. 22",
                                     cbv["crack_pressure"], None, "CBV cracking pressure, 1.3·F_max/A_p")
    psi_max = pilot_ratio_max(cbv["crack_pressure"], x["max_force"], x["efficiency"], a_p, x["rod_side_margin"], phi)
    r["pilot_ratio_max"] = Result(psi_max, "dimensionless", "eq. 25", cbv["pilot_ratio"], None, "CBV pilot ratio bound")
    allowed = [p for p in x["pilot_ratios"] if p <= psi_max]
    r["pilot_ratio_choice"] = Result(max(allowed) if allowed else float("nan"), "dimensionless",
                                     "eq. 25, largest available", cbv["pilot_ratio"], bool(allowed),
                                     "largest available ψ within the bound")
    r["kv_lift"] = Result(feedforward_gain(a_p, rated), "inverse_velocity", "eq. 29", None, None, "K_v1")
    r["kv_lower"] = Result(feedforward_gain(phi * a_p, rated), "inverse_velocity", "eq. 29", None, None, "K_v2")
    ctrl = spec.component_of_type("controller")
    if ctrl:
        r["kv_lift"].declared, r["kv_lower"].declared = ctrl[0].values["kv_lift"], ctrl[0].values["kv_lower"]
    # Fig. 9: natural frequency over the stroke for each load case; eq. 21 against the valve bandwidth
    strokes = np.linspace(0, h, 101)
    curves = {}
    for m in x["load_cases"]:
        val = {**boom, "mass": m}.get
        w = []
        for s in strokes:
            th = boom_angle(s, val)
            arm = boom_kinematics(th, boom["base_x"], boom["base_y"], boom["rod_eye_distance"], boom["min_length"])[1]
            m_eq = m * (boom["cog_distance"] ** 2 + boom["gyration_radius"] ** 2) / arm ** 2
            v1 = max(cyl["piston_dead_volume"] + a_p * s, 0.2 * cyl["piston_dead_volume"])
            v2 = max(cyl["rod_dead_volume"] + phi * a_p * (h - s), 0.2 * cyl["rod_dead_volume"])
            w.append(natural_frequency(beta, a_p, phi, v1, v2, m_eq))
        curves[m] = np.array(w)
    m_big = max(x["load_cases"])
    omega_v = dcv["bandwidth"]
    r["natural_frequency_min"] = Result(float(curves[m_big].min()), "angular_frequency", "Fig. 9", None, None,
                                        f"lowest ω_sys over the stroke at {m_big:g} kg")
    r["natural_frequency_max"] = Result(float(curves[m_big].max()), "angular_frequency", "Fig. 9", None, None,
                                        f"highest ω_sys over the stroke at {m_big:g} kg")
    w_all = max(c.max() for c in curves.values())
    r["valve_bandwidth"] = Result(3 * w_all, "angular_frequency", "eq. 21: ω_v ≥ 3 ω_sys", omega_v, None,
                                  "DCV bandwidth required by the servo rule")
    forces = [static_force(s, {**boom}.get) for s in strokes]
    r["static_force_max"] = Result(max(forces), "force", "statics", None, None, "largest static cylinder force")
    _judge(r)
    notes = reading_notes(x, a_p, phi, cbv, psi_max, forces, strokes)
    return r, notes, {"stroke": strokes, "curves": curves, "bandwidth": omega_v}


def _judge(r):
    """ok: declared meets required (≥ for minima, ≤ for maxima, ≈ for values)."""
    for name, res in r.items():
        if res.declared is None or res.ok is not None:
            continue
        if name.endswith("_min") or name == "valve_bandwidth":
            res.ok = res.declared >= res.value * (1 - 1e-9)
        elif name.endswith("_max"):
            res.ok = res.declared <= res.value * (1 + 1e-9)
        else:
            res.ok = abs(res.declared - res.value) <= 0.02 * abs(res.value)


def reading_notes(x, a_p, phi, cbv, psi_max, forces, strokes) -> list[str]:
    p_load = x["max_force"] / (x["efficiency"] * a_p)
    psi_alt = (cbv["crack_pressure"] - p_load) / 15e5 - phi  # eq. 25 with the load pressure in place of Fη/A_p
    i = int(np.argmax(forces))
    return [
        "eq. 1 is read as the square root of the whole right side (only that gives D_p ≈ 124 mm).",
        f"Table 1's E = 2.1e9 Pa is a misprint for steel's 2.1e11 Pa; the circuit uses {x['youngs_modulus']:.3g} Pa.",
        f"eq. 25 with F = F_max and p3 = {x['rod_side_margin'] / 1e5:g} bar gives ψ ≤ {psi_max:.2f}; with the load pressure "
        f"F_max/(η A_p) = {p_load / 1e5:.1f} bar and p3 = 15 bar it gives ψ ≤ {psi_alt:.2f}: the paper's ψ = 3 is a "
        "rounded-down choice.",
        f"The largest static cylinder force is {forces[i] / 1e3:.1f} kN at s = {strokes[i]:.2f} m "
        f"(the reference page quotes it as 'at s = 0'; at s = 0 it is {forces[0] / 1e3:.1f} kN).",
        "eq. 21 (ω_v ≥ 3 ω_sys) is the servo-valve rule; as the paper says (section 4.1), for cranes with "
        "compensated DCVs the valve is slower than the mechanics, so it fails by design here.",
        "Table 1-2: D_p = 125 mm and D_r = 80 mm are the catalogue sizes chosen near eq. 1-2's 123.8 mm and "
        "83.8 mm: the rod is below the buckling requirement with f_s = 4 (f_s ≈ 3.3 with 80 mm).",
        "Table 2's K_v1 = 7.4, K_v2 = 4.3 are eq. 29's 7.36 and 4.35 rounded.",
    ]
