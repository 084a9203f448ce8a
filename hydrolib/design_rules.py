"""The steady-state design rules of the paper's section 4 (eq. 1-3, 6, 20-29), as pure functions.

SI in, SI out. The components apply them to a circuit (their `size` methods, through sizing.py).
"""
from __future__ import annotations

import math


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


# --- supply and rotation (textbook rules beside the paper's; Merritt ch. 4, Jelali & Kroll ch. 3) ---

def relief_setting_min(p_working, margin) -> float:
    """p_cr,relief [Pa] ≥ p_working + margin: a relief valve that cracks in normal running wastes the
    flow as heat and caps the force (the margin, often 10-15 % of the working pressure, is the user's)."""
    return p_working + margin


def pump_displacement_min(q_required, speed, eta_v) -> float:
    """D [m³/rad] ≥ Q_required / (η_v n): the pump delivers the flow the actuator needs at speed n."""
    return q_required / (eta_v * speed)


def motor_displacement_min(torque, dp, eta_hm) -> float:
    """D [m³/rad] ≥ T / (η_hm Δp): the motor holds and turns the load torque at the available Δp."""
    return torque / (eta_hm * dp)


def accumulator_volume_min(dv, p0, p1, p2, n) -> float:
    """V0 [m³] ≥ ΔV / ((p0/p1)^(1/n) - (p0/p2)^(1/n)), absolute pressures: the gas volume at precharge
    p0 that gives the oil volume ΔV between the lowest working pressure p1 and the highest p2
    (polytropic gas, p V^n constant)."""
    return dv / ((p0 / p1) ** (1.0 / n) - (p0 / p2) ** (1.0 / n))


def acceleration_torque(inertia, speed, t_acc, b, t_c) -> float:
    """T [N·m] a rotating load asks: J·ω/t_acc to reach ω in t_acc, plus its friction at ω (b·ω + T_c)."""
    return inertia * speed / t_acc + b * speed + t_c


def metering_drop(q_required, cv) -> float:
    """Δp [Pa] an edge of Cv needs, fully open, to pass the required flow: (Q/Cv)² (eq. 4)."""
    return (q_required / cv) ** 2


def laminar_line_drop(q, length, d, rho, nu) -> float:
    """Δp [Pa] of laminar flow Q through a line: 128 ρ ν L Q / (π d⁴) (Hagen-Poiseuille)."""
    return 128.0 * rho * nu * length * q / (math.pi * d ** 4)
