"""Measured data from small models written here from the physical description — their own formulas,
regularisation and solver (scipy's Radau), never hydrolib's kernels — for calibration tests on
ground hydro did not make (issue 12).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

BAR, LPM = 1e5, 1 / 60000


def _orifice(xi, cv, dp, dp_lin=0.5e5):
    """Q = ξ Cv sqrt(Δp), linear below dp_lin (a cubic blend of our own, not hydrolib's law)."""
    a = abs(dp)
    if a >= dp_lin:
        return math.copysign(xi * cv * math.sqrt(a), dp)
    x = a / dp_lin
    return math.copysign(xi * cv * math.sqrt(dp_lin) * x * (1.5 - 0.5 * x * x), dp)


def cbv_bench_run(path, *, k_s=260 * BAR, flow_force=0.0, band=0.0, seed=0, noise=0.5, down=True):
    """The CBV bench of ../shared/reference/cbv_bench.md: Q ramps 0 → 100 l/min over 20 s from
    t = 1 s, holds 2 s and (down) ramps back to 0; p3 = 25 bar; p1 = 1 bar + 2 bar (Q/100 l/min)².
    Spool friction (band) as a play on the pressure balance with a 5 ms lag; a steady flow force
    K_f·ξ·Δp closing the valve. Writes the measured-data CSV; p2 with noise [bar]."""
    psi, p_cr, cv, v_in, beta = 5.0, 180 * BAR, 1.58e-6, 1e-3, 1e9
    t_end = 45.0 if down else 23.0

    def q_in(t):
        up = np.clip((t - 1.0) / 20.0, 0, 1)
        back = np.clip((t - 23.0) / 20.0, 0, 1) if down else 0.0
        return 100 * LPM * (up - back)

    def p1(t):
        return 1 * BAR + 2 * BAR * (q_in(t) / (100 * LPM)) ** 2

    def rhs(t, y):
        p2, x = y
        dp = p2 - p1(t)
        stiffness = k_s + flow_force * max(dp, 0.0)
        balance = (p2 + psi * 25 * BAR - p_cr) / stiffness
        if band > 0:
            half = 0.5 * band / stiffness
            target = balance - half if balance > x + half else balance + half if balance < x - half else x
            dx = (min(1.0, max(0.0, target)) - x) / 0.005
            xi = min(1.0, max(0.0, x))
        else:
            dx, xi = 0.0, min(1.0, max(0.0, balance))
        return [beta / v_in * (q_in(t) - _orifice(xi, cv, dp)), dx]

    t = np.arange(0.0, t_end, 0.01)
    sol = solve_ivp(rhs, (0, t_end), [p1(0.0), 0.0], method="Radau", t_eval=t, rtol=1e-8, atol=[1.0, 1e-9],
                    max_step=0.01)
    rng = np.random.default_rng(seed)
    p2 = sol.y[0] / BAR + rng.normal(0, noise, t.size)
    q, pl = np.array([q_in(x) for x in t]) / LPM, np.array([p1(x) for x in t]) / BAR
    rows = ["time [s],Q [l/min],p1 [bar],p3 [bar],p2 [bar]"]
    rows += [f"{a:.3f},{b:.5f},{c:.5f},25,{d:.4f}" for a, b, c, d in zip(t, q, pl, p2)]
    path.write_text("\n".join(rows) + "\n")
    return path


def orifice_lift_run(path, *, cv=1.2e-7, viscous=0.0, leakage=0.0, air=0.0, c_p=0.0, drag=0.0, breakaway=(0.0, 1.0),
                     seed=0, noise=(0.5, 0.5)):
    """tests/circuits/orifice_lift.yaml from its description: a 1000 kg load on a 63/36 mm cylinder
    fed through an orifice from a supply that steps 31.4 → 60 bar at 0.5 s, to 45 bar at 2 s and
    back to 60 bar at 3 s. Effects: viscous friction b·v, leakage C_l·p to the rod side (tank),
    free air (fraction at 1 bar, κ = 1.4), friction C_p·|F_h|; and two laws no catalogue effect
    has: a drag k·v·|v| (a seal's friction growing with the square of speed) and a Stribeck-like
    breakaway (F_b, v_b) = F_b·exp(−|v|/v_b), decaying exponentially, not as a Gaussian. Noise σ = (bar, mm)."""
    m, g, beta, a = 1000.0, 9.81, 1e9, math.pi / 4 * 0.063 ** 2
    v_dead, v0, p_atm = 0.5e-3, 5e-3, 1e5
    p_hold = m * g / a

    knots = [(0.0, p_hold), (0.5, p_hold), (0.55, 60 * BAR), (2.0, 60 * BAR), (2.05, 45 * BAR), (3.0, 45 * BAR),
             (3.05, 60 * BAR)]

    def ps(t):   # steps as 50 ms ramps, so that the data's samples describe them exactly
        return float(np.interp(t, [k[0] for k in knots], [k[1] for k in knots]))

    def beta_eff(p):
        if air <= 0:
            return beta
        p_abs = max(p + p_atm, 1e4)
        v_air = air * (p_atm / p_abs) ** (1 / 1.4)
        x = v_air / (1 - air + v_air)
        return 1 / ((1 - x) / beta + x / (1.4 * p_abs))

    def rhs(t, y):
        p, s, v = y
        q = _orifice(1.0, cv, ps(t) - p)
        f_h = p * a
        direction = math.tanh(2 * v / v0)
        f = f_h - c_p * abs(f_h) * direction - viscous * v - drag * v * abs(v) \
            - breakaway[0] * math.exp(-abs(v) / breakaway[1]) * direction
        return [beta_eff(p) / (v_dead + a * (s - 0.0)) * (q - a * v - leakage * p), v, f / m - g]

    t = np.arange(0.0, 4.0, 0.002)
    sol = solve_ivp(rhs, (0, 4.0), [p_hold, 0.1, 0.0], method="Radau", t_eval=t, rtol=1e-9,
                    atol=[1.0, 1e-10, 1e-10], max_step=0.002)
    rng = np.random.default_rng(seed)
    p = sol.y[0] / BAR + rng.normal(0, noise[0], t.size)
    s = sol.y[1] * 1e3 + rng.normal(0, noise[1], t.size)
    supply = np.array([ps(x) for x in t]) / BAR
    rows = ["time [s],ps [bar],p [bar],s [mm]"] + [f"{a_:.4f},{b:.5f},{c:.4f},{d:.4f}" for a_, b, c, d in zip(t, supply, p, s)]
    path.write_text("\n".join(rows) + "\n")
    return path
