"""Pressure-controlled valves: the check valve (eq. 12) and the counterbalance valve (eq. 13)."""
import numpy as np

from ..component import HYDRAULIC, Component, Effect, Param, Port, register, state, port_pressure
from ..smooth_laws import clip01, follow_band, metered_flow, signed_sqrt
from ..design_rules import crack_pressure_min, flow_coefficient, pilot_ratio_max
from ..rules import Result


def check_valve_flow(p_in, p_out, p_cr, k_s, cv, dp_t):
    """Q [m^3/s] in→out; opening ξ = (p_in - p_out - p_cr)/k_s clipped to [0, 1] (eq. 12)."""
    dp = p_in - p_out
    return clip01((dp - p_cr) / k_s) * cv * signed_sqrt(dp, dp_t)


def cbv_stiffness(k_s, dp, ff_on, ff_gain):
    """The spring's normalised stiffness, with the flow_force effect: the balance p_load + ψ·p_pilot
    − p_cr = ξ·(k_s + K_f·Δp) (eq. 13), so a steady flow force proportional to ξ·Δp closes the
    valve (ff_on 0: k_s)."""
    return k_s + ff_on * ff_gain * max(dp, 0.0)


def cbv_balance(p_load, p_pilot, psi, p_cr, stiffness):
    """The pressure balance of eq. 13 over the stiffness: the opening before the seat and the stop."""
    return (p_load + psi * p_pilot - p_cr) / stiffness


def cbv_played(balance, xi_mem, hy_on, hy_band, hy_tau, stiffness):
    """(ξ, d(ξ_mem)/dt): the opening, clipped to [0, 1], and with the hysteresis effect its memory.

    Spool friction as a play (backlash) operator on the *unclipped* balance: the spool moves only
    when the balance leaves ±band/2 around it, and the seat and the stop bound it to [0, 1].
    Played on the clipped opening instead, a closed valve would stay open by band/2 (the leak of
    issue 12); on the unclipped balance a valve whose balance is below -band/2 is shut and one
    above 1 + band/2 is fully open, whatever the band. hy_tau: a short lag of the freed spool.
    """
    if hy_on > 0.5:
        return clip01(xi_mem), (clip01(follow_band(balance, xi_mem, hy_band / stiffness)) - xi_mem) / hy_tau
    return clip01(balance), 0.0


def cbv_flow(p_load, p_valve, p_pilot, psi, p_cr, k_s, cv, dp_t, ff_on, ff_gain, hy_on, hy_band, hy_tau, xi_mem):
    """(Q load→valve [m³/s], ξ, d(ξ_mem)/dt): the kernels above composed as `emit` composes them,
    for a caller outside the right-hand side (a static characteristic, a test)."""
    dp = p_load - p_valve
    stiffness = cbv_stiffness(k_s, dp, ff_on, ff_gain)
    xi, d_mem = cbv_played(cbv_balance(p_load, p_pilot, psi, p_cr, stiffness), xi_mem, hy_on, hy_band, hy_tau, stiffness)
    return metered_flow(xi, cv, dp, dp_t), xi, d_mem


@register
class CheckValve(Component):
    type = "check_valve"
    doc = "Spring-loaded check valve, opening linear in the pressure above cracking (eq. 12)."
    ports = (Port("inlet", HYDRAULIC, "free-flow inlet"), Port("outlet", HYDRAULIC, "outlet"))
    params = (
        Param("crack_pressure", "pressure", None, "cracking pressure p_cr,cv (eq. 12)", 0, 1e8, "sizing"),
        Param("spring_stiffness", "pressure", 1e5, "normalised spring stiffness k_s,cv (eq. 12)", 1.0, 1e9),
        Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
    )
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    kernels = (check_valve_flow,)
    assumptions = ("Check valves open linearly above cracking (eq. 12), with no spool dynamics.",)

    def symbol(self, pen):
        pen.box(0.6, 0.8)                                       # a ball on its seat: free flow upwards
        pen.line([(0, -0.4), (0, -0.12)])
        pen.line([(-0.15, 0.1), (0, -0.12), (0.15, 0.1)])
        pen.circle(0, 0.01, 0.09)
        pen.line([(0, 0.1), (0, 0.4)])
        pen.port("inlet", "bottom", 0.0)
        pen.port("outlet", "top", 0.0)

    def emit(self, e):
        emit_spring_valve(e, "inlet", "outlet")


def emit_spring_valve(e, inlet, outlet) -> None:
    """A spring-loaded valve inlet→outlet by eq. 12 (a check valve, a direct-acting relief): its
    component declares crack_pressure, spring_stiffness and flow_coefficient."""
    q = e.call(check_valve_flow, e.p(inlet), e.p(outlet), e.th("crack_pressure"), e.th("spring_stiffness"),
               e.th("flow_coefficient"), e.dp_t())
    e.flow(inlet, -q)
    e.flow(outlet, q)
    e.record("flow", q, "flow")


# flow_terms: each coefficient a flow [m³/s] at the scale Δp = 100 bar across the valve (load − valve)
FLOW_TERMS = (
    ("seat_leak", "c·(1 − ξ)·Δp/100 bar: a laminar leak past the closed seat"),
    ("seat_orifice", "c·(1 − ξ)·√(Δp/100 bar): a leak past the closed seat through a short gap"),
    ("gain", "c·ξ·√(Δp/100 bar): more flow through the open valve than its Cv gives (less if negative)"),
    ("bypass", "c·Δp/100 bar: a laminar bypass of the whole valve"),
)


def cbv_flow_terms(dp, xi, c, k):
    """The flow_terms effect: Σ c_k·shape_k(Δp, ξ) [m³/s] load → valve, each shape odd in Δp (a
    leak flows down the pressure difference); c[k:k+4] in FLOW_TERMS order. The root is laminar
    below 1 bar (x = 0.01: chosen, the orifice law's form with a region of the dictionary's own; the
    DCV's edge_terms use each edge's Δp_t instead)."""
    x = dp / 1e7
    r = signed_sqrt(x, 0.01)
    return (1.0 - xi) * (c[k] * x + c[k + 1] * r) + c[k + 2] * xi * r + c[k + 3] * x


@register
class CounterbalanceValve(Component):
    type = "counterbalance_valve"
    doc = "Pilot-assisted relief valve load→valve with its check valve valve→load (eq. 12-13)."
    ports = (
        Port("load", HYDRAULIC, "cylinder port (p2 in the paper)"),
        Port("valve", HYDRAULIC, "directional-valve port (p1)"),
        Port("pilot", HYDRAULIC, "pilot port (p3), no flow"),
    )
    params = (
        Param("pilot_ratio", "dimensionless", None, "pilot area ratio ψ (eq. 13, 25)", 0, 50, "sizing"),
        Param("crack_pressure", "pressure", None, "cracking pressure p_cr,cbv (eq. 13, 22)", 0, 1e9, "sizing"),
        Param("spring_stiffness", "pressure", None, "normalised spring stiffness k_s,cbv (eq. 13)", 1.0, 1e10),
        Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
        Param("check_crack_pressure", "pressure", 2e5, "check valve cracking p_cr,cv (eq. 12)", 0, 1e8),
        Param("check_spring_stiffness", "pressure", 1e5, "check valve k_s,cv (eq. 12)", 1.0, 1e9),
        Param("check_flow_coefficient", "flow_coefficient", None, "check valve Cv (eq. 12)", 0, 1e-2),
    )
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    states = (state("opening_memory", "dimensionless", "spool opening held by friction (hysteresis)"),)
    effects = (
        Effect("flow_force", "steady flow force closing the valve as flow and pressure drop grow",
               (Param("gain", "dimensionless", 0.1, "flow-force gain K_f: closing force per ξ·Δp, "
                      "relative to the spring's", 0.0, 5.0),),
               reveal="ramp the flow down as well as up (a flow force grows with flow, a spring does not)"),
        Effect("hysteresis", "spool friction: the opening follows the pressure balance only "
               "after it changes by more than a band",
               (Param("band", "pressure", 10e5, "friction band in pilot-balance pressure", 0.0, 1e8),
                Param("time_constant", "time", 0.005, "lag of the freed spool (chosen: 5 ms)", 1e-4, 1.0,
                      fit=False)), reveal="ramp up, hold and ramp down: friction shows as a gap between the two"),
        Effect("flow_terms", "flow outside the catalogue: a sparse sum of shapes of Δp and the opening "
               "(calibration fits it when the catalogue runs out)",
               tuple(Param(n, "flow", 0.0, doc, -1.0, 1.0) for n, doc in FLOW_TERMS),
               reveal="hold below the crack pressure and measure the leak, then the flow against Δp at a few "
                      "openings (a seat leak stops as the valve opens, a bypass does not)", candidate=False, sparse=True),
    )
    kernels = (check_valve_flow, cbv_stiffness, cbv_balance, cbv_played, cbv_flow_terms)
    figure_signals = (("opening", "ξ_cbv", "openings"),)
    assumptions = ("Turbulent orifice law Q = ξ·Cv·√Δp (eq. 4), made laminar below the fluid's laminar_pressure_drop.",
                   "CBV opening follows the static pressure balance of eq. 13 (no spool dynamics), as in the paper.")

    def symbol(self, pen):
        pen.box(1.2, 1.2)                                       # ISO 1219-1: a pilot-operated pressure valve,
        pen.rect(-0.5, -0.5, 1.05, 1.0, dashed=True)            # load (top) to valve (bottom), and its check
        pen.line([(0, 0.6), (0, 0.4)])                          # in parallel, free flow valve to load
        pen.line([(-0.3, 0.4), (0.1, 0.4)])
        pen.line([(-0.3, -0.4), (0.1, -0.4)])
        pen.line([(0, -0.4), (0, -0.6)])
        pen.line([(-0.3, 0.4), (-0.3, 0.1)])                    # the check
        pen.line([(-0.42, 0.12), (-0.3, -0.08), (-0.18, 0.12)])
        pen.circle(-0.3, 0.0, 0.08)
        pen.line([(-0.3, -0.08), (-0.3, -0.4)])
        pen.rect(0.0, -0.2, 0.4, 0.4)                           # the main stage, normally closed
        pen.line([(0.1, 0.4), (0.1, 0.2)])
        pen.line([(0.1, -0.2), (0.1, -0.4)])
        pen.arrow((0.27, 0.15), (0.27, -0.15))
        pen.spring((0.0, 0.1), (-0.13, 0.1), turns=2)
        pen.line([(0.1, 0.3), (0.5, 0.3), (0.5, 0.05), (0.4, 0.05)], width=0.8, dashed=True)   # load pressure
        pen.line([(0.6, -0.1), (0.4, -0.1)], width=0.8, dashed=True)                            # the pilot, ψ
        pen.port("load", "top", 0.0)
        pen.port("valve", "bottom", 0.0)
        pen.port("pilot", "right", -0.1, pilot=True)

    def emit(self, e):
        # the memory is passed times its switch (1.0 * y when on), which the kernel ignores when
        # off anyway: so the Jacobian's pattern (sparsity.py) knows that it matters only when on
        dp = e.p("load") - e.p("valve")
        stiffness = e.call(cbv_stiffness, e.th("spring_stiffness"), dp, e.on("flow_force"), e.th("flow_force.gain"))
        balance = e.call(cbv_balance, e.p("load"), e.p("pilot"), e.th("pilot_ratio"), e.th("crack_pressure"), stiffness)
        xi, d_mem = e.call(cbv_played, balance, e.gated("hysteresis", e.state("opening_memory")),
                           e.on("hysteresis"), e.th("hysteresis.band"), e.th("hysteresis.time_constant"), stiffness, n=2)
        q = e.call(metered_flow, xi, e.th("flow_coefficient"), dp, e.dp_t())
        q_cv = e.call(check_valve_flow, e.p("valve"), e.p("load"), e.th("check_crack_pressure"),
                      e.th("check_spring_stiffness"), e.th("check_flow_coefficient"), e.dp_t())
        if e.emits("flow_terms"):   # only a circuit that uses the sum carries its code
            terms = e.call(cbv_flow_terms, dp, xi, "th",
                           e.index("flow_terms.seat_leak"))
            q = e.local("q_terms", q + e.gated("flow_terms", terms))
        e.flow("load", q_cv - q)
        e.flow("valve", q - q_cv)
        e.deriv("opening_memory", d_mem)
        e.record("opening", xi, "dimensionless")
        e.record("flow", q, "flow")
        e.record("check_flow", q_cv, "flow")

    # --- flow_terms: its scale, its curve and its limit, for the calibration's sparse stage -------
    def term_scale(self, effect) -> float:
        """flow_terms: a hundredth of the open valve's flow at 100 bar."""
        return 1e-2 * self.values["flow_coefficient"] * 1e7 ** 0.5

    def _terms_over_run(self, value, run):
        """(Δp, the sum) at every sample of a run, sorted by Δp."""
        dp = np.atleast_1d(port_pressure(self, run, "load") - port_pressure(self, run, "valve"))
        xi = np.broadcast_to(run[f"{self.name}.opening"], dp.shape)
        c = [value(n) for n, _ in FLOW_TERMS]
        q = np.array([cbv_flow_terms(d, x, c, 0) for d, x in zip(dp, xi)])
        order = np.argsort(dp)
        return dp[order], q[order]

    def term_curve(self, effect, value, run):
        """flow_terms at the pressure drops and openings the run visits, by Δp."""
        if effect != "flow_terms":
            return None
        dp, q = self._terms_over_run(value, run)   # drawn in bar and l/min
        return None, dp / 1e5, q * 6e4, f"{self.name} Δp load − valve [bar]", "flow beyond the catalogue [l/min]", None

    def implausible(self, effect, value, run) -> str:
        """flow_terms: a flow up the pressure difference (beyond 1 bar) somewhere in the run."""
        if effect != "flow_terms":
            return ""
        dp, q = self._terms_over_run(value, run)
        wrong = (abs(dp) > 1e5) & (q * dp < 0)
        return f"the flow would run from low to high pressure at Δp = {dp[wrong][0] / 1e5:.3g} bar" if wrong.any() else ""

    # --- sizing (section 4): Cv (eq. 6), crack pressure (eq. 22), pilot ratio (eq. 23-25) ----------
    def bench_estimates(self, model, experiments) -> dict[str, dict]:
        """The paper's own identification of k_s from a bench test (eq. 14-16): ξ_est1 = Q/(Cv √(p2 −
        p1)) from the flow (eq. 14), ξ_est2 = (p2 + ψ p3 − p_cr)/k_s from the pressures (eq. 15); in
        least squares over the samples where the valve is partly open, 1/k_s = Σ a·ξ_est1 / Σ a²
        with a = p2 + ψ p3 − p_cr. Only on the bench's columns (Q, p1, p3 in, p2 out) and with one CBV."""
        if sum(type(c) is type(self) for c in model.spec.components.values()) != 1:
            return {}
        th = model.theta()
        psi, p_cr, cv = (model.value(th, f"{self.name}.{k}") for k in ("pilot_ratio", "crack_pressure", "flow_coefficient"))
        num = den = 0.0
        n = 0
        for exp in experiments:
            if not ({"Q", "p1", "p3"} <= set(exp.inputs) and "p2" in exp.outputs):
                return {}
            q, p1, p3 = (np.interp(exp.t, *exp.inputs[k]) for k in ("Q", "p1", "p3"))
            p2 = exp.outputs["p2"]
            dp = p2 - p1
            with np.errstate(invalid="ignore", divide="ignore"):
                xi1 = q / (cv * np.sqrt(np.where(dp > 1e5, dp, np.nan)))       # eq. 14
            a = p2 + psi * p3 - p_cr                                              # eq. 15 times k_s
            ok = np.isfinite(xi1) & (xi1 > 0.05) & (xi1 < 0.95) & (a > 0)        # partly open
            num, den, n = num + float(a[ok] @ a[ok]), den + float(a[ok] @ xi1[ok]), n + int(ok.sum())
        if n < 10 or den <= 0:
            return {}
        return {"spring_stiffness_eq14_16": {"value": num / den / 1e5, "unit": "bar", "samples": n,
                                             "doc": "the paper's own eq. 14-16 estimate of k_s"}}

    def sizing_rules(self):
        return [self._flow_coefficient, self._crack_pressure, self._pilot_ratio]

    def _flow_coefficient(self, ctx):
        q, dp = ctx.input("cbv_datasheet")
        ctx.add(self, "cbv_cv", Result(flow_coefficient(q, dp), "flow_coefficient", "eq. 6",
                                       self.values["flow_coefficient"], None, "CBV Cv from its datasheet point"), 7)

    def _crack_pressure(self, ctx):
        p_load = ctx.input("max_force") / ctx.fact("piston_area")
        ctx.add(self, "crack_pressure_min", Result(crack_pressure_min(p_load, ctx.input("crack_factor")), "pressure",
                                                   "eq. 22", self.values["crack_pressure"], None,
                                                   "CBV cracking pressure, 1.3·F_max/A_p", "min"), 8)

    def _pilot_ratio(self, ctx):
        f, eta, a_p, phi = ctx.input("max_force"), ctx.input("efficiency"), ctx.fact("piston_area"), ctx.fact("area_ratio")
        p3, p_cr, psi = ctx.input("rod_side_margin"), self.values["crack_pressure"], self.values["pilot_ratio"]
        psi_max = pilot_ratio_max(p_cr, f, eta, a_p, p3, phi)
        ctx.add(self, "pilot_ratio_max", Result(psi_max, "dimensionless", "eq. 25", psi, None, "CBV pilot ratio bound",
                                                "max"), 9)
        available = ctx.input("pilot_ratios")
        allowed = [p for p in available if p <= psi_max]
        if allowed:   # the largest available ψ within the bound: the declared one passes at or below it
            ctx.add(self, "pilot_ratio_choice", Result(max(allowed), "dimensionless", "eq. 25, largest available",
                                                       psi, psi <= max(allowed) * (1 + 1e-9),
                                                       "largest available ψ within the bound", "max"), 10)
        else:         # none: a failed rule that says why, never a number that is not one
            ctx.add(self, "pilot_ratio_choice", Result(psi_max, "dimensionless", "eq. 25, largest available", psi,
                                                       False, f"no available ψ ({', '.join(f'{p:g}' for p in available)}) "
                                                       f"is at or below eq. 25's bound {psi_max:.3g}: raise the crack "
                                                       "pressure or lower the rod-side margin", "max"), 10)
        p_load = f / (eta * a_p)
        psi_alt = (p_cr - p_load) / 15e5 - phi   # eq. 25 with the load pressure in place of F·η/A_p
        ctx.notes.append(
            f"{self.name}: eq. 25 with F = F_max and p3 = {p3 / 1e5:g} bar gives ψ ≤ {psi_max:.2f}; with the load "
            f"pressure F_max/(η A_p) = {p_load / 1e5:.1f} bar and p3 = 15 bar it gives ψ ≤ {psi_alt:.2f}.")


def reducing_valve_flow(p_in, p_out, p_set, k_s, cv, dp_t):
    """Q in→out of a direct-acting pressure-reducing valve: open below the setting, closing as the
    reduced pressure p_out rises to it, ξ = (p_set - p_out)/k_s clipped to [0, 1] (no back flow)."""
    return clip01((p_set - p_out) / k_s) * cv * signed_sqrt(max(p_in - p_out, 0.0), dp_t)


def shuttle_flows(p_a, p_b, p_c, cv, dp_s, dp_t):
    """(Q a→c, Q b→c): the ball sits against the lower inlet; it is fully over once the inlets
    differ by dp_s, so c connects to the higher of a and b (a load-sensing shuttle)."""
    x = clip01(0.5 + 0.5 * (p_a - p_b) / dp_s)
    return x * cv * signed_sqrt(p_a - p_c, dp_t), (1.0 - x) * cv * signed_sqrt(p_b - p_c, dp_t)


def pilot_check_flow(p_in, p_out, p_x, p_cr, k_s, psi, cv, dp_t):
    """Q in→out of a pilot-operated check valve: free flow in→out above cracking (eq. 12); back
    flow out→in once the pilot lifts the poppet, ψ p_x > p_out - p_in + p_cr."""
    dp = p_in - p_out
    forward = clip01((dp - p_cr) / k_s)
    reverse = clip01((psi * p_x + dp - p_cr) / k_s)
    return max(forward, reverse) * cv * signed_sqrt(dp, dp_t)


@register
class PressureReducingValve(Component):
    type = "pressure_reducing_valve"
    doc = "Direct-acting pressure-reducing valve P→A: holds A at its setting, closing as A rises to it."
    ports = (Port("P", HYDRAULIC, "supply (inlet)"), Port("A", HYDRAULIC, "reduced pressure (outlet)"))
    params = (
        Param("setting", "pressure", None, "reduced pressure at which it closes, p_set", 0, 1e9, "sizing"),
        Param("spring_stiffness", "pressure", 5e5, "pressure below the setting at which it is fully open", 1.0, 1e9),
        Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
    )
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    kernels = (reducing_valve_flow,)

    def symbol(self, pen):
        pen.rect(-0.3, -0.3, 0.6, 0.6)                          # normally open, the outlet piloted
        pen.arrow((0.0, -0.25), (0.0, 0.25))
        pen.spring((0.3, 0.0), (0.48, 0.0), turns=3)
        pen.line([(-0.3, -0.15), (-0.45, -0.15)], width=0.8, dashed=True)

    def emit(self, e):
        q = e.call(reducing_valve_flow, e.p("P"), e.p("A"), e.th("setting"), e.th("spring_stiffness"),
                   e.th("flow_coefficient"), e.dp_t())
        e.flow("P", -q)
        e.flow("A", q)
        e.record("flow", q, "flow")


@register
class ShuttleValve(Component):
    type = "shuttle_valve"
    doc = "Shuttle (OR) valve: port C connects to the higher-pressure inlet of A and B."
    ports = (Port("A", HYDRAULIC, "inlet A"), Port("B", HYDRAULIC, "inlet B"), Port("C", HYDRAULIC, "outlet"))
    params = (
        Param("flow_coefficient", "flow_coefficient", None, "Cv of the open path (eq. 4-6)", 0, 1e-2),
        Param("switching_pressure", "pressure", 0.5e5, "inlet difference over which the ball crosses (chosen)",
              1.0, 1e7, fit=False),
    )
    kernels = (shuttle_flows,)

    def symbol(self, pen):
        pen.rect(-0.4, -0.15, 0.8, 0.3)                         # a ball between two seats, the higher inlet out
        pen.circle(0, 0, 0.1)
        pen.line([(-0.5, 0), (-0.4, 0)])
        pen.line([(0.4, 0), (0.5, 0)])
        pen.line([(0, 0.15), (0, 0.35)], width=0.8, dashed=True)
        pen.port("A", "left", 0.0)
        pen.port("B", "right", 0.0)
        pen.port("C", "top", 0.0, pilot=True)

    def emit(self, e):
        q_a, q_b = e.call(shuttle_flows, e.p("A"), e.p("B"), e.p("C"), e.th("flow_coefficient"),
                          e.th("switching_pressure"), e.dp_t(), n=2)
        e.flow("A", -q_a)
        e.flow("B", -q_b)
        e.flow("C", q_a + q_b)


@register
class PilotCheckValve(Component):
    type = "pilot_check_valve"
    doc = "Pilot-operated check valve: free flow inlet→outlet; back flow once the pilot opens it."
    ports = (Port("inlet", HYDRAULIC, "free-flow inlet"), Port("outlet", HYDRAULIC, "outlet (the held side)"),
             Port("pilot", HYDRAULIC, "pilot port X (no flow)"))
    params = (
        Param("crack_pressure", "pressure", 2e5, "cracking pressure p_cr", 0, 1e8),
        Param("spring_stiffness", "pressure", 2e5, "pressure from cracking to fully open", 1.0, 1e9),
        Param("pilot_ratio", "dimensionless", 4.0, "pilot area ratio ψ (pilot piston / seat)", 0.1, 100, "sizing"),
        Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
    )
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    kernels = (pilot_check_flow,)

    def symbol(self, pen):
        pen.box(0.8, 0.8)                                       # a check the pilot opens
        pen.line([(0, -0.4), (0, -0.12)])
        pen.line([(-0.15, 0.1), (0, -0.12), (0.15, 0.1)])
        pen.circle(0, 0.01, 0.09)
        pen.line([(0, 0.1), (0, 0.4)])
        pen.line([(0.4, 0.0), (0.1, 0.0)], width=0.8, dashed=True)
        pen.port("inlet", "bottom", 0.0)
        pen.port("outlet", "top", 0.0)
        pen.port("pilot", "right", 0.0, pilot=True)

    def emit(self, e):
        q = e.call(pilot_check_flow, e.p("inlet"), e.p("outlet"), e.p("pilot"), e.th("crack_pressure"),
                   e.th("spring_stiffness"), e.th("pilot_ratio"), e.th("flow_coefficient"), e.dp_t())
        e.flow("inlet", -q)
        e.flow("outlet", q)
        e.record("flow", q, "flow")
