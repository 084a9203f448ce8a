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


def cbv_bench_run(path, *, k_s=260 * BAR, flow_force=0.0, band=0.0, seat_leak=0.0, seed=0, noise=0.5, down=True,
                  input_noise=(0.0, 0.0)):
    """The CBV bench of ../shared/reference/cbv_bench.md: Q ramps 0 → 100 l/min over 20 s from
    t = 1 s, holds 2 s and (down) ramps back to 0; p3 = 25 bar; p1 = 1 bar + 2 bar (Q/100 l/min)².
    Spool friction (band) as a play on the pressure balance with a 5 ms lag; a steady flow force
    K_f·ξ·Δp closing the valve; a laminar leak past the seat, seat_leak·Δp [m³/s/Pa], which no
    catalogue effect has. Writes the measured-data CSV; p2 with noise [bar]; the measured inputs
    with input_noise = (σ of Q [l/min], σ of p1 and p3 [bar]), white, as a flow meter and two
    pressure sensors read them (the model is driven by what they read, not by the truth)."""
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
        return [beta / v_in * (q_in(t) - _orifice(xi, cv, dp) - seat_leak * dp), dx]

    t = np.arange(0.0, t_end, 0.01)
    sol = solve_ivp(rhs, (0, t_end), [p1(0.0), 0.0], method="Radau", t_eval=t, rtol=1e-8, atol=[1.0, 1e-9],
                    max_step=0.01)
    rng = np.random.default_rng(seed)
    p2 = sol.y[0] / BAR + rng.normal(0, noise, t.size)
    q, pl = np.array([q_in(x) for x in t]) / LPM, np.array([p1(x) for x in t]) / BAR
    q = q + rng.normal(0, input_noise[0], t.size)
    pl = pl + rng.normal(0, input_noise[1], t.size)
    p3 = 25.0 + rng.normal(0, input_noise[1], t.size)
    rows = ["time [s],Q [l/min],p1 [bar],p3 [bar],p2 [bar]"]
    rows += [f"{a:.3f},{b:.5f},{c:.5f},{e:.5f},{d:.4f}" for a, b, c, e, d in zip(t, q, pl, p3, p2)]
    path.write_text("\n".join(rows) + "\n")
    return path


def orifice_lift_run(path, *, cv=1.2e-7, viscous=0.0, leakage=0.0, air=0.0, c_p=0.0, drag=0.0, breakaway=(0.0, 1.0),
                     gaussian=(0.0, 1.0), root_leak=0.0, seed=0, noise=(0.5, 0.5)):
    """tests/circuits/orifice_lift.yaml from its description: a 1000 kg load on a 63/36 mm cylinder
    fed through an orifice from a supply that steps 31.4 → 60 bar at 0.5 s, to 45 bar at 2 s and
    back to 60 bar at 3 s. Effects: viscous friction b·v, leakage C_l·p to the rod side (tank),
    free air (fraction at 1 bar, κ = 1.4), friction C_p·|F_h|; and two laws no catalogue effect
    has: a drag k·v·|v| (a seal's friction growing with the square of speed) and a Stribeck-like
    breakaway (F_b, v_b) = F_b·exp(−|v|/v_b), decaying exponentially, not as a Gaussian; and the
    catalogue's own Stribeck law, `gaussian` (F_s, v_s) = F_s·exp(−(v/v_s)²); a leak to the rod
    side through a short gap, k·√p [m³/s, k in m³/s/√Pa], which the catalogue's laminar leakage
    does not describe. Noise σ = (bar, mm)."""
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
            - breakaway[0] * math.exp(-abs(v) / breakaway[1]) * direction \
            - gaussian[0] * math.exp(-(v / gaussian[1]) ** 2) * direction
        leak = leakage * p + root_leak * math.copysign(math.sqrt(abs(p)), p)
        return [beta_eff(p) / (v_dead + a * (s - 0.0)) * (q - a * v - leak), v, f / m - g]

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


def crane_run(path, *, psi=1.5, cv_bt=0.85e-6, air=0.0, leakage=0.0, viscous=0.0, overlap=0.0, hose=0.0,
              flow_force=0.0, band=0.0, uneven=0.0, cavitation=False, notch=0.0, seed=0, noise=(0.5, 0.5),
              rate=200):
    """The crane of ../shared/reference/crane.md from its description: boom, cylinder, CBV with its
    check valve, the 1.5 l line, the compensated 4-edge DCV with its 2nd-order spool, fed forward
    from the velocity trapezoid. Effects: free air (fraction at 1 bar, κ = 1.4) in every volume, a
    leak C_l·(p2 − p3) across the piston, viscous friction b·v; a spool whose every edge overlaps
    `overlap` more (each still fully open at full stroke); a hose resistance R = Δp/Q [Pa·s/m³]
    between the line's DCV end (p1, measured) and its CBV end, each with half the line's volume; a
    CBV flow force K_f·Δp adding to the spring's 300 bar per unit opening; CBV spool friction, a
    play of `band` [Pa] on the pilot balance with a 5 ms lag of the freed spool, its memory held in
    [0, 1] by the seat and the stop; a seal whose friction is `uneven` [N] larger extending than
    retracting (half of it added one way, taken off the other); cavitation: oil that cannot hold
    tension — a volume emptied at the vapour pressure (−0.97 bar) holds that pressure while a vapour
    volume (a state of its own) takes the missing oil, and refills it before the pressure rises
    again; below 0 bar gauge the oil's dissolved air comes out, 1 % by volume at the vapour pressure,
    linearly in between; a return edge B→T with a metering notch, opening notch·4ξ(1 − ξ) more than
    its linear table at every opening ξ (nothing closed or fully open), which no catalogue effect
    has. Writes u_ref and p1-p3 [bar] ± noise[0], s [mm] ± noise[1], at `rate` Hz."""
    beta, dp_t, p_s, p0 = 1e9, 0.2 * BAR, 210 * BAR, 7 * BAR
    cv, cv_cbv, cv_cv = 2e-6, 1.58e-6, 1.58e-6
    a_p = math.pi / 4 * 0.125 ** 2
    phi = 1 - (0.080 / 0.125) ** 2
    m, g, r_g, k_g, l_min, h = 5000.0, 9.81, 4.0, 1.5, 1.536, 1.0
    bx, by, rc = 0.70, -0.98, 2.0
    inertia = m * (r_g ** 2 + k_g ** 2)

    def q(xi, c, dp):    # the reference page's orifice law, with its laminar region
        return xi * c * dp / (dp * dp + dp_t * dp_t) ** 0.25

    def clip(x, lo=0.0, hi=1.0):
        return min(hi, max(lo, x))

    def late(y, start):   # an edge that starts at `start` opening `overlap` later, fully open at 1 still
        return start + (y - start - overlap) * (1 - start) / (1 - start - overlap)

    def xi_at(y):
        y = late(y, -0.02)
        if y <= -0.02:
            return 0.0
        if y <= 0.10:
            return 0.03 * (y + 0.02) / 0.12
        return min(1.0, 0.03 + 0.97 * (y - 0.10) / 0.90)

    def geometry(th):
        cx, cy = rc * math.cos(th), rc * math.sin(th)
        dx, dy = cx - bx, cy - by
        length = math.hypot(dx, dy)
        arm = (dx * -rc * math.sin(th) + dy * rc * math.cos(th)) / length
        return length - l_min, arm

    def v_ref(t):
        v_max, t_r = 1.0 / (10.0 - 1.5), 1.5

        def trap(tau):
            if tau <= 0 or tau >= 10.0:
                return 0.0
            return v_max * min(1.0, tau / t_r, (10.0 - tau) / t_r)
        return trap(t - 1.0) - trap(t - 13.0)

    def u_ref(t):
        v = v_ref(t)
        return clip((7.4 if v >= 0 else 4.3) * v, -1.0, 1.0)

    p_vap = -0.97 * BAR

    def stiffness(p):
        free = air + (0.01 * min(1.0, p / p_vap) if cavitation and p < 0 else 0.0)
        if free <= 0:
            return beta
        p_abs = max(p + 1e5, 1e4)
        v_air = free * (1e5 / p_abs) ** (1 / 1.4)
        x = v_air / (1 - free + v_air)
        return 1 / ((1 - x) / beta + x / (1.4 * p_abs))

    def chamber(p, vapour, volume, q_in):
        """(dp/dt, d(vapour volume)/dt) of a volume fed q_in: with vapour in it, or at the vapour
        pressure and still emptying, the pressure holds and the vapour takes the flow."""
        if cavitation and (vapour > 0 or (p <= p_vap and q_in < 0)):
            return 0.0, -q_in
        return stiffness(p) / volume * q_in, 0.0

    def rhs(t, z):
        p1, p2, p3, th, om, y, yd, p1c, x_mem, vap1, vap2, vap3, vap1c = z
        p1c = p1c if hose > 0 else p1      # the line's CBV end: one node without a resistance
        s, arm = geometry(th)
        v = arm * om
        ls = p1 if y > 0 else p3 if y < 0 else 0.0
        p_c = ls + min(p0, max(p_s - ls, 0.0))
        q_pb = q(clip((late(y, 0.1) - 0.1) / 0.9), cv, p_c - p1)
        q_pa = q(clip((late(-y, 0.1) - 0.1) / 0.9), cv, p_c - p3)
        xi_bt = xi_at(-y)
        q_bt = q(xi_bt + notch * 4 * xi_bt * (1 - xi_bt), cv_bt, p1)
        q_at = q(xi_at(y), cv, p3)
        spring = 300 * BAR + flow_force * max(p2 - p1c, 0.0)
        balance = (p2 + psi * p3 - 235 * BAR) / spring
        if band > 0:     # the spool moves only once the balance leaves ±band/2 around where it is
            half = 0.5 * band / spring
            target = balance - half if balance > x_mem + half else balance + half if balance < x_mem - half else x_mem
            dx_mem, xi_cbv = (clip(target) - x_mem) / 0.005, clip(x_mem)
        else:
            dx_mem, xi_cbv = 0.0, clip(balance)
        q_cbv = q(xi_cbv, cv_cbv, p2 - p1c)
        q_cv = q(clip((p1c - p2 - 2 * BAR) / BAR), cv_cv, p1c - p2)
        q_hose = (p1 - p1c) / hose if hose > 0 else q_cv - q_cbv   # towards the CBV end
        v_line = 0.75e-3 if hose > 0 else 1.5e-3
        v1 = max(0.5e-3 + a_p * s, 0.1e-3)
        v2 = max(1.8e-3 + phi * a_p * (h - s), 0.36e-3)
        f_h = (p2 - phi * p3) * a_p
        direction = clip(v / 0.005, -1.0, 1.0)
        friction = 580.0 + 0.02 * abs(f_h) + (0.5 * uneven if v > 0 else -0.5 * uneven)
        f = f_h - friction * direction - viscous * v
        q_l = leakage * (p2 - p3)
        if s < 0:
            f += max(0.0, -1e8 * s - 3e6 * v)
        elif s > h:
            f += min(0.0, -1e8 * (s - h) - 3e6 * v)
        d1, dv1 = chamber(p1, vap1, v_line, q_pb - q_bt - q_hose)
        d2, dv2 = chamber(p2, vap2, v1, q_cv - q_cbv - a_p * v - q_l)
        d3, dv3 = chamber(p3, vap3, v2, phi * a_p * v + q_pa - q_at + q_l)
        d1c, dv1c = chamber(p1c, vap1c, v_line, q_hose - q_cv + q_cbv) if hose > 0 else (0.0, 0.0)
        return [d1, d2, d3, om, (f * arm - m * g * r_g * math.cos(th)) / inertia,
                yd, 30.0 ** 2 * (u_ref(t) - y) - 2 * 0.8 * 30.0 * yd, d1c, dx_mem, dv1, dv2, dv3, dv1c]

    # at rest at s = 0, held by the closed CBV: the angle where l = l_min, p2 carrying the load
    lo, hi = -0.5, 0.5
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if geometry(mid)[0] < 0 else (lo, mid)
    th0 = 0.5 * (lo + hi)
    p2_0 = m * g * r_g * math.cos(th0) / (geometry(th0)[1] * a_p)
    t = np.arange(0.0, 25.0, 1.0 / rate)
    sol = solve_ivp(rhs, (0, 25.0), [0.0, p2_0, 0.0, th0, 0.0, 0.0, 0.0, 0.0, 0.0] + [0.0] * 4, method="LSODA",
                    t_eval=t, rtol=1e-8, atol=[1.0, 1.0, 1.0, 1e-10, 1e-10, 1e-9, 1e-9, 1.0, 1e-9] + [1e-12] * 4,
                    max_step=0.002)
    if not sol.success:
        raise RuntimeError(sol.message)
    rng = np.random.default_rng(seed)
    s = np.array([geometry(x)[0] for x in sol.y[3]])
    cols = {"time [s]": t, "u_ref [-]": np.array([u_ref(x) for x in t])}
    for k, name in enumerate(("p1", "p2", "p3")):
        cols[f"{name} [bar]"] = sol.y[k] / BAR + rng.normal(0, noise[0], t.size)
    cols["s [mm]"] = s * 1e3 + rng.normal(0, noise[1], t.size)
    rows = [",".join(cols)] + [",".join(f"{c[i]:.6g}" for c in cols.values()) for i in range(t.size)]
    path.write_text("\n".join(rows) + "\n")
    return path
