"""The double-acting cylinder: chambers that add volume to their nets, friction, end stops (eq. 8-11)."""
import math

import numpy as np

from ..component import HYDRAULIC, MECHANICAL, SIGNAL, Component, Effect, Param, Port, register, port_pressure
from ..smooth_laws import sat, signed_sqrt
from ..design_rules import max_flow, natural_frequency, piston_diameter_min, rod_diameter_min
from ..rules import Missing, Result, spans


def cylinder_chambers(s, d_p, d_r, h, v_dead_a, v_dead_b):
    """(A_p, φ, V1, V2): piston area, area ratio and chamber volumes [m^3] at stroke s (eq. 10-11).

    Each volume is clamped below at 20 % of its dead volume so that an end-stop overshoot never
    drives it to zero (a modelling choice of the reference page).
    """
    a_p = 0.25 * math.pi * d_p * d_p
    phi = 1.0 - (d_r / d_p) * (d_r / d_p)
    v1 = max(v_dead_a + a_p * s, 0.2 * v_dead_a)
    v2 = max(v_dead_b + phi * a_p * (h - s), 0.2 * v_dead_b)
    return a_p, phi, v1, v2


TRANSITIONS = ("ramp", "tanh")   # how friction turns through zero speed: eq. 8's ramp, or smoothly


def friction_direction(v, v0, smooth):
    """The friction's direction, ±1 once the rod moves faster than about v_0: eq. 8's ramp
    sat(v/v_0) (smooth = 0), or tanh(v/v_0) (smooth = 1). The paper's v_0 is a numerical device
    (eq. 8: "to avoid computation difficulties"); a real seal turns its friction through zero speed
    smoothly (its lips deform before they slide), and on the O-ring bench's records the smooth
    law predicts other pressures better (README). Every friction term takes this one value."""
    if smooth > 0.5:
        return math.tanh(v / v0)
    return sat(v, v0)


def cylinder_force(p_a, p_b, s, v, a_p, phi, h, f_s, c_p, d, k_end, c_end):
    """Rod force along extension [N]: F_h minus friction (eq. 8-9) in the direction d
    (friction_direction), plus the end stops. The friction effects are kernels of their own,
    subtracted after it in the emitted code (each switched by its th entry), so that an effect
    adds a call and never widens this signature."""
    f_h = (p_a - phi * p_b) * a_p
    f = f_h - (f_s + c_p * abs(f_h)) * d
    if s < 0.0:
        f += max(0.0, -k_end * s - c_end * v)
    elif s > h:
        f += min(0.0, -k_end * (s - h) - c_end * v)
    return f


def load_friction(on, p_a, p_b, a_p, phi, d, c):
    """The pressure_friction effect [N along the motion]: c·|F_h|·d, eq. 9's load-grown friction
    on top of the declared C_p. 0 when off."""
    if on < 0.5:
        return 0.0
    return c * abs((p_a - phi * p_b) * a_p) * d


def stribeck_friction(on, v, d, f_st, v_st):
    """The stribeck effect [N along the motion]: F_st·exp(-(v/v_s)²)·d, extra friction a seal
    shows near standstill (breakaway) and loses with speed. 0 when off."""
    if on < 0.5:
        return 0.0
    x = v / v_st
    return f_st * math.exp(-x * x) * d


def direction_friction(on, d, delta):
    """The direction_friction effect [N against extension]: Δ·|d|, friction larger by 2Δ
    extending than retracting (F + Δ one way, F − Δ the other); it vanishes at rest and does not
    flip with v. (Checked against tests/independent.py's crane, whose seal is written by its
    difference: 2 kN between the directions is Δ = 1 kN.) 0 when off."""
    if on < 0.5:
        return 0.0
    return delta * abs(d)


def pressure_law_friction(on, p_a, p_b, a_p, phi, d, c, n):
    """The pressure_law effect [N, along the motion]: C·F_ref·(|F_h|/F_ref)^n·d, eq. 9's
    C_p·|F_h| with the load growing the friction as a power n: n = 1 is eq. 9 itself, n < 1 a
    seal whose contact grows slower than the pressure on it (an O-ring's). 0 when off.
    F_ref = 1 kN (chosen; a kernel's constants are written in it: the generated code has no globals)."""
    if on < 0.5:
        return 0.0
    x = abs((p_a - phi * p_b) * a_p)
    return c * 1000.0 * (x / 1000.0) ** n * d


# friction_terms: each coefficient in N at the scales 0.1 m/s and 100 bar; the names are what the
# verdict and the calibrated YAML say
FRICTION_TERMS = (
    ("coulomb", "c·sat(v): more constant friction"),
    ("viscous", "c·v/0.1 m/s: friction growing with speed"),
    ("quadratic", "c·sat(v)·(v/0.1 m/s)²: drag growing with the square of speed"),
    ("root_speed", "c·sat(v)·√(|v|/0.1 m/s): friction growing with the root of speed (a lubricated seal)"),
    ("breakaway_1mm", "c·sat(v)·exp(−(v/1 mm/s)²): extra friction below about 1 mm/s"),
    ("breakaway_10mm", "c·sat(v)·exp(−(v/10 mm/s)²): extra friction below about 10 mm/s"),
    ("decay_3mm", "c·sat(v)·exp(−|v|/3 mm/s): extra friction decaying with speed"),
    ("pressure", "c·sat(v)·p̄/100 bar: friction growing with the mean chamber pressure p̄"),
    ("direction", "c·|sat(v)|: friction larger extending than retracting by c"),
    ("direction_pressure", "c·|sat(v)|·p̄/100 bar: a direction difference growing with pressure"),
)


def friction_terms(v, d, p_a, p_b, c, k):
    """The friction_terms effect: Σ c_k·shape_k(v, p̄) [N] along the motion (subtracted from the rod
    force like any friction), sat(v) in the shapes being the friction's direction d;
    c[k:k+10] are the coefficients in FRICTION_TERMS order."""
    x = v / 0.1                      # speed at the 0.1 m/s scale
    pm = 0.5 * (p_a + p_b) / 1e7     # mean chamber pressure at the 100 bar scale
    a1 = v / 0.001
    a10 = v / 0.01
    # a shape whose coefficient is 0 (all but the two or three a sum is fitted with) is not
    # evaluated: a seal sample with three shapes, 100 -> 62 ns. Each is finite, so the sum is the
    # same to the bit
    root = c[k + 3] * math.sqrt(abs(x)) if c[k + 3] != 0.0 else 0.0
    near_1mm = c[k + 4] * math.exp(-a1 * a1) if c[k + 4] != 0.0 else 0.0
    near_10mm = c[k + 5] * math.exp(-a10 * a10) if c[k + 5] != 0.0 else 0.0
    decay = c[k + 6] * math.exp(-abs(v) / 0.003) if c[k + 6] != 0.0 else 0.0
    return (d * (c[k] + c[k + 2] * x * x + root + near_1mm + near_10mm + decay + c[k + 7] * pm)
            + c[k + 1] * x + abs(d) * (c[k + 8] + c[k + 9] * pm))


# leakage_terms: each coefficient a flow [m³/s] at the scale Δp = 100 bar across the piston (p_A − p_B)
LEAKAGE_TERMS = (
    ("laminar", "c·Δp/100 bar: more laminar leakage, through a long narrow gap"),
    ("turbulent", "c·sign(Δp)·√(|Δp|/100 bar): leakage through a short gap or a worn edge (turbulent)"),
    ("widening", "c·Δp·|Δp|/(100 bar)²: leakage through a gap that widens with pressure"),
    ("moving", "c·|sat(v)|·Δp/100 bar: leakage while the piston moves (a seal lifted by the motion)"),
)


def leakage_terms(dp, v, v0, c, k):
    """The leakage_terms effect: Σ c_k·shape_k(Δp, v) [m³/s] from the piston to the rod side, each
    shape odd in Δp (a leak flows down the pressure difference); c[k:k+4] in LEAKAGE_TERMS order.
    The root has the orifice law's form, laminar below 1 bar (x = 0.01: chosen, a leak's gap is
    not the circuit's metering edge, whose Δp_t is the fluid's)."""
    x = dp / 1e7
    return (c[k] * x + c[k + 1] * signed_sqrt(x, 0.01) + c[k + 2] * x * abs(x)
            + c[k + 3] * abs(sat(v, v0)) * x)


@register
class Cylinder(Component):
    type = "cylinder"
    doc = ("Double-acting cylinder; piston side A, rod side B (eq. 8-11). s from fully retracted. "
           "transition: ramp (eq. 8, the default) or tanh (friction turning smoothly through zero speed).")
    choices = {"transition": TRANSITIONS}
    ports = (
        Port("piston", HYDRAULIC, "piston-side chamber (p2 in the paper)"),
        Port("rod", HYDRAULIC, "rod-side chamber (p3)"),
        Port("mech", MECHANICAL, "rod, force along extension", role="force"),
        Port("position", SIGNAL, "stroke s [m] (optional)", role="out", optional=True),
        Port("force", SIGNAL, "rod force [N] (optional)", role="out", optional=True),
    )
    params = (
        Param("piston_diameter", "length", None, "piston diameter D_p (eq. 1)", 1e-3, 2.0, "sizing"),
        Param("rod_diameter", "length", None, "rod diameter D_r (eq. 2)", 1e-3, 2.0, "sizing"),
        Param("stroke", "length", None, "stroke h (eq. 3)", 1e-3, 20.0, "sizing"),
        Param("piston_dead_volume", "volume", None, "piston-side volume at s = 0 (eq. 10)", 1e-9, 1.0),
        Param("rod_dead_volume", "volume", None, "rod-side volume at s = h (eq. 11)", 1e-9, 1.0),
        Param("static_friction", "force", 0.0, "static friction F_s (eq. 9)", 0, 1e7),
        Param("pressure_friction", "dimensionless", 0.0, "pressure-dependent friction C_p (eq. 9)", 0, 0.5),
        Param("friction_velocity", "velocity", 0.005, "transition speed v_0 (eq. 8)", 1e-6, 1.0),
        Param("end_stop_stiffness", "stiffness", 1e8, "end-stop spring (reference page)", 0, 1e12),
        Param("end_stop_damping", "damping", 3e6, "end-stop damper (reference page)", 0, 1e10),
    )
    effects = (
        Effect("viscous_friction", "viscous friction force b·v",
               (Param("coefficient", "damping", 1e4, "viscous friction b", 0.0, 1e8),),
               reveal="run at two speeds (viscous friction grows with speed)"),
        Effect("pressure_friction", "pressure-dependent friction C_p·|F_h| of eq. 9 (beyond the declared)",
               (Param("coefficient", "dimensionless", 0.02, "added C_p", 0.0, 0.5),),
               reveal="run at a second pressure (this friction grows with the load pressure)"),
        Effect("pressure_law", "pressure-dependent friction growing as a power of the load: "
               "C·F_ref·(|F_h|/F_ref)^n, F_ref = 1 kN (n = 1: eq. 9's C_p·|F_h|)",
               (Param("coefficient", "dimensionless", 0.02, "C, eq. 9's C_p at |F_h| = 1 kN", 0.0, 50.0),
                Param("exponent", "dimensionless", 1.0, "n: how the friction grows with the load (1: linear)",
                      0.2, 2.0)),
               reveal="run at three or more pressures (two fix a line, a third its bend)"),
        Effect("leakage", "internal leakage across the piston, Q = C_l (p_A - p_B)",
               (Param("coefficient", "flow_per_pressure", 1e-12, "leakage coefficient C_l", 0.0, 1e-8),)),
        Effect("stribeck", "breakaway: extra friction F_st·exp(-(v/v_s)²) near standstill, lost with speed",
               (Param("breakaway", "force", 10.0, "extra friction at standstill F_st", 0.0, 1e6),
                Param("speed", "velocity", 0.002, "Stribeck speed v_s, where it has fallen to 1/e", 1e-5, 1.0)),
               reveal="move slowly and reverse often (breakaway lives near standstill)"),
        Effect("direction_friction", "friction that differs by direction: larger by 2Δ extending than retracting",
               (Param("difference", "force", 1.0, "Δ, half the difference F_extending − F_retracting = 2Δ "
                      "(negative: the other way; the mean friction is unchanged)", -1e6, 1e6),)),
        Effect("friction_terms", "friction outside the catalogue: a sparse sum of shapes of v and p̄ "
               "(calibration fits it when the catalogue runs out)",
               tuple(Param(n, "force", 0.0, doc, -1e6, 1e6) for n, doc in FRICTION_TERMS),
               reveal="move at many speeds in both directions", candidate=False, sparse=True),
        Effect("leakage_terms", "leakage outside the catalogue: a sparse sum of shapes of Δp and v "
               "(calibration fits it when the catalogue runs out)",
               tuple(Param(n, "flow", 0.0, doc, -1.0, 1.0) for n, doc in LEAKAGE_TERMS),
               reveal="hold at several pressures and measure the drift", candidate=False, sparse=True),
    )
    kernels = (cylinder_chambers, friction_direction, cylinder_force, load_friction, stribeck_friction, direction_friction,
               pressure_law_friction, friction_terms, leakage_terms)
    classical_law = ("static_friction", "pressure_friction", "friction_velocity")
    classical_law_doc = "F = F_h − (F_s + C_p·|F_h|)·d(v/v_0), eq. 8-9 (F_s, C_p, v_0 fitted; d the file's transition)"
    assumptions = ("Cylinder friction as eq. 8-9: static plus pressure-dependent, smoothed over v_0; no Stribeck "
                   "effect. End stops are a stiff spring-damper (reference page).",)

    def symbol(self, pen):
        pen.box(1.6, 0.6)                                       # ISO 1219-1: cap end left, the rod out right
        pen.rect(-0.75, -0.2, 1.1, 0.4)
        pen.line([(-0.35, -0.2), (-0.35, 0.2)], width=2.5)      # the piston
        pen.line([(-0.35, 0.0), (0.8, 0.0)], width=2.5)         # the rod
        pen.line([(-0.6, -0.2), (-0.6, -0.3)])                  # each chamber's port at its own end
        pen.line([(0.2, -0.2), (0.2, -0.3)])
        pen.port("piston", "bottom", -0.6)
        pen.port("rod", "bottom", 0.2)
        pen.port("mech", "right", 0.0)

    def emit(self, e):
        s, v = e.motion("mech")
        a_p, phi, v1, v2 = e.call(cylinder_chambers, s, e.th("piston_diameter"), e.th("rod_diameter"),
                                  e.th("stroke"), e.th("piston_dead_volume"), e.th("rod_dead_volume"), n=4)
        p_a, p_b = e.p("piston"), e.p("rod")
        q_leak = e.local("q_leak", e.gated("leakage", e.th("leakage.coefficient")) * (p_a - p_b))
        if e.emits("leakage_terms"):   # only a circuit that uses the sum carries its code
            terms = e.call(leakage_terms, p_a - p_b, v, e.th("friction_velocity"), "th",
                           e.index("leakage_terms.laminar"))
            q_leak = e.local("q_terms", q_leak + e.gated("leakage_terms", terms))
        e.volume("piston", v1)
        e.volume("rod", v2)
        e.flow("piston", -a_p * v - q_leak)
        e.flow("rod", phi * a_p * v + q_leak)
        d = e.call(friction_direction, v, e.th("friction_velocity"), repr(self._smooth()))
        f = e.call(cylinder_force, p_a, p_b, s, v, a_p, phi, e.th("stroke"), e.th("static_friction"),
                   e.th("pressure_friction"), d, e.th("end_stop_stiffness"), e.th("end_stop_damping"))
        for effect, term in (   # each friction effect its own kernel, 0 while it is off
                ("viscous_friction", e.gated("viscous_friction", e.th("viscous_friction.coefficient")) * v),
                ("pressure_friction", e.call(load_friction, e.on("pressure_friction"), p_a, p_b, a_p, phi, d,
                                             e.th("pressure_friction.coefficient"))),
                ("stribeck", e.call(stribeck_friction, e.on("stribeck"), v, d, e.th("stribeck.breakaway"),
                                    e.th("stribeck.speed"))),
                ("direction_friction", e.call(direction_friction, e.on("direction_friction"), d,
                                              e.th("direction_friction.difference")))):
            f = e.local(f"f_{effect}", f - term)
        law = e.call(pressure_law_friction, e.on("pressure_law"), p_a, p_b, a_p, phi, d,
                     e.th("pressure_law.coefficient"), e.th("pressure_law.exponent"))
        f = e.local("f_law", f - law)
        if e.emits("friction_terms"):   # only a circuit that uses the sum carries its code
            terms = e.call(friction_terms, v, d, p_a, p_b, "th", e.index("friction_terms.coulomb"))
            f = e.local("f_terms", f - e.gated("friction_terms", terms))
        e.force("mech", f)
        e.sig_out("position", s)
        e.sig_out("force", f)
        e.record("force", f, "force")
        e.record("position", s, "length")
        e.record("velocity", v, "velocity")

    def _smooth(self) -> float:
        """friction_direction's switch: 1.0 where the file says transition: tanh (a word of the file,
        written into the generated code as a constant), 0.0 for eq. 8's ramp."""
        return 1.0 if self.choice.get("transition") == "tanh" else 0.0

    def _direction(self, v: float) -> float:
        """friction_direction at speed v, as this cylinder's file declares its transition."""
        return friction_direction(v, self.values["friction_velocity"], self._smooth())

    def term_scale(self, effect) -> float:
        """friction_terms: the declared static friction, or the force of 1 bar on the piston.
        leakage_terms: the flow that moves the piston 1 mm/s."""
        area = 0.25 * math.pi * self.values["piston_diameter"] ** 2
        if effect == "leakage_terms":
            return 1e-3 * area
        return max(self.values["static_friction"], 1e5 * area, 1.0)

    def _chamber_dp(self, run) -> np.ndarray:
        """p_A − p_B over a run [Pa]."""
        return np.atleast_1d(port_pressure(self, run, "piston") - port_pressure(self, run, "rod"))

    def term_curve(self, effect, value, run):
        """friction_terms over the speeds the run visits, at its median mean chamber pressure;
        leakage_terms over the pressure differences it visits, at rest."""
        if effect == "leakage_terms":
            c = [value(n) for n, _ in LEAKAGE_TERMS]
            dp = self._chamber_dp(run)
            x = np.linspace(np.min(dp), np.max(dp), 401)
            q = np.array([leakage_terms(d, 0.0, self.values["friction_velocity"], c, 0) for d in x])
            # in bar and l/min; no binned residual: no circuit measures the leak itself
            return (None, x / 1e5, q * 6e4, f"{self.name} Δp = p_A − p_B [bar]", "leakage beyond the catalogue [l/min]",
                    None)
        if effect != "friction_terms":
            return None
        vs = run[f"{self.name}.velocity"]
        pm = float(np.median(0.5 * (port_pressure(self, run, "piston") + port_pressure(self, run, "rod"))))
        c = [value(n) for n, _ in FRICTION_TERMS]
        v = np.linspace(np.min(vs), np.max(vs), 401)
        g = np.array([friction_terms(x, self._direction(x), pm, pm, c, 0) for x in v])
        return "velocity", v, g, f"{self.name} speed v [m/s]", "friction beyond the catalogue [N]", "force"

    def implausible(self, effect, value, run) -> str:
        """friction_terms: friction that, with the declared static friction, would push the rod along
        its motion at some speed the run visits. leakage_terms: a leak that would flow up the
        pressure difference (beyond 1 bar) at some Δp the run visits."""
        if effect == "leakage_terms":
            c = [value(n) for n, _ in LEAKAGE_TERMS]
            dp = self._chamber_dp(run)
            dp = dp[np.abs(dp) > 1e5]
            if dp.size == 0:
                return ""
            q = np.array([leakage_terms(d, 0.0, self.values["friction_velocity"], c, 0) for d in dp])
            wrong = q * np.sign(dp) < 0
            return (f"the leak would flow from low to high pressure at Δp = {dp[wrong][0] / 1e5:.3g} bar"
                    if wrong.any() else "")
        if effect != "friction_terms":
            return ""
        v = run[f"{self.name}.velocity"]
        v0 = self.values["friction_velocity"]
        c = [value(n) for n, _ in FRICTION_TERMS]
        # every speed the run passes through on its way to its extremes, the transition band
        # below v0 too (there the law's static part is |d(v)|·F_s): a shape the samples straddle
        # (a breakaway below 1 mm/s) is judged where it acts
        grid = [sign * np.geomspace(1e-3 * v0, top, 80) for sign in (1.0, -1.0)
                for top in [float(np.max(sign * v, initial=0.0))] if top > 1e-3 * v0]
        moving = np.concatenate([v[np.abs(v) > v0], *grid])
        if moving.size == 0:
            return ""
        p = 0.0   # the pressure shapes at zero pressure: the least friction they give
        d = np.array([self._direction(x) for x in moving])
        g = np.array([friction_terms(x, dx, p, p, c, 0) for x, dx in zip(moving, d)]) * np.sign(moving)
        along = self.values["static_friction"] * np.abs(d) + g      # the friction against the motion [N]
        worst = int(np.argmin(along))
        if along[worst] < -1e-9 * max(1.0, self.values["static_friction"]):
            return (f"the friction would push along the motion at {moving[worst]:.3g} m/s "
                    f"({along[worst]:.3g} N)")
        return ""

    def check(self, run) -> list[str]:
        """Past the stroke: the end stops hold the rod, but the result then depends on their
        stiffness (a reference-page choice), not on the hydraulics."""
        s, h = run[f"{self.name}.position"], self.values["stroke"]
        tol = 1e-5 + 1e-6 * h    # 10 µm: any real overtravel (the crane never goes beyond 1e-15 m)
        bad = (s < -tol) | (s > h + tol)
        if not bad.any():
            return []
        t0, t1 = spans(run.t, bad)
        under, beyond = -s.min(), s.max() - h
        over = max(under, beyond)
        end = "retracted end (s = 0)" if under >= beyond else f"extended end (s = {h * 1e3:.0f} mm)"
        stop = self.values["end_stop_stiffness"] * over
        return [f"{self.name} driven past its {end} from {t0:.1f} s to {t1:.1f} s, by up to {over * 1e3:.2f} mm: "
                f"the end stop holds it (up to {stop / 1e3:.3g} kN); the pressures then push against the stop"]

    def validate(self):
        d_p, d_r = self.values.get("piston_diameter"), self.values.get("rod_diameter")
        if d_p == d_p and d_r == d_r and d_p is not None and d_r is not None and d_r >= d_p:
            return [("rod_diameter", f"the rod ({d_r * 1e3:g} mm) must be thinner than the piston "
                                     f"({d_p * 1e3:g} mm)")]
        return []

    # --- sizing (section 4): area and force (eq. 1), buckling (eq. 2), flow (eq. 20), Fig. 9 --------
    def sizing_rules(self):
        return [self._geometry, self._piston_diameter, self._rod_diameter, self._required_flow,
                self._natural_frequency, self._load_pressure]

    def _areas(self):
        d_p, d_r = self.values["piston_diameter"], self.values["rod_diameter"]
        return math.pi / 4 * d_p ** 2, 1 - (d_r / d_p) ** 2

    def _geometry(self, ctx):
        a_p, phi = self._areas()
        for name, value in (("piston_area", a_p), ("area_ratio", phi), ("stroke", self.values["stroke"])):
            ctx.provide(self, name, value)

    def _load_pressure(self, ctx):
        """The pressure its declared piston needs for the maximum force (eq. 1 for this D_p): what a
        main relief and a load-sensing pump must reach."""
        p = ctx.input("max_force") / (ctx.input("efficiency") * self._areas()[0])
        ctx.provide(self, "load_pressure", p)

    def _piston_diameter(self, ctx):
        d = piston_diameter_min(ctx.input("max_force"), ctx.input("efficiency"), ctx.input("inlet_pressure"),
                                ctx.input("return_pressure"), self._areas()[1])
        ctx.add(self, "piston_diameter_min", Result(d, "length", "eq. 1", self.values["piston_diameter"], None,
                                                    "piston diameter D_p", "min"), 1)
        ctx.notes.append("eq. 1 is read as the square root of the whole right side (the reading that gives the "
                         "paper's own D_p ≈ 124 mm for its crane).")

    def _rod_diameter(self, ctx):
        f, f_s, e = ctx.input("max_force"), ctx.input("buckling_safety"), ctx.input("youngs_modulus")
        try:
            length = ctx.fact("buckling_length")
        except Missing:
            length = ctx.input("buckling_length")
        d = rod_diameter_min(f_s, length ** 2 * f, e)
        d_r = self.values["rod_diameter"]
        ctx.add(self, "rod_diameter_min", Result(d, "length", "eq. 2", d_r, None,
                                                 "rod diameter D_r (F_max at l_max)", "min"), 2)
        f_s_declared = d_r ** 4 * math.pi ** 3 * e / (64 * length ** 2 * f)
        if e < 1e10:   # the paper's Table 1 prints 2.1e9 Pa: a file copied from it would size a rod 3 times too thick
            ctx.notes.append(f"Young's modulus E = {e:.3g} Pa is a hundredth of steel's 2.1e11 Pa (the paper's "
                             "Table 1 prints 2.1e9 Pa, a misprint): eq. 2 then asks a rod far too thick.")
        ctx.notes.append(f"{self.name}: declared D_r = {d_r * 1e3:.0f} mm against eq. 2's {d * 1e3:.1f} mm: it "
                         f"gives a buckling safety f_s ≈ {f_s_declared:.1f} (required {f_s:g}).")

    def _required_flow(self, ctx):
        # the velocity reference's peak speed, or the sizing section's where no component gives one
        v = ctx.input("max_velocity") if ctx.has("max_velocity") else ctx.fact("max_velocity")
        q = max_flow(v, self._areas()[0])
        ctx.add(self, "q_max", Result(q, "flow", "eq. 20", None, None, "required flow"), 4)
        ctx.provide(self, "required_flow", q)

    def _natural_frequency(self, ctx):
        """Fig. 9: ω_sys over the stroke for each load case, the CBV closed and the DCV a flow source."""
        import numpy as np
        m_eq, loads = ctx.fact("equivalent_mass")
        a_p, phi = self._areas()
        v, h = self.values, self.values["stroke"]
        beta = ctx.spec.fluid.values["bulk_modulus"]
        strokes = np.linspace(0, h, 101)
        curves = {}
        for m in loads:
            v1 = [max(v["piston_dead_volume"] + a_p * s, 0.2 * v["piston_dead_volume"]) for s in strokes]
            v2 = [max(v["rod_dead_volume"] + phi * a_p * (h - s), 0.2 * v["rod_dead_volume"]) for s in strokes]
            curves[m] = np.array([natural_frequency(beta, a_p, phi, a, b, m_eq(s, m)) for s, a, b in zip(strokes, v1, v2)])
        big = max(loads)
        for name, fn, word, order in (("natural_frequency_min", np.min, "lowest", 13),
                                      ("natural_frequency_max", np.max, "highest", 14)):
            ctx.add(self, name, Result(float(fn(curves[big])), "angular_frequency", "Fig. 9", None, None,
                                       f"{word} ω_sys over the stroke at {big:g} kg"), order)
        ctx.provide(self, "natural_frequency_peak", max(c.max() for c in curves.values()))
        ctx.figures.setdefault("natural_frequency", {}).update({"stroke": strokes, "curves": curves})
