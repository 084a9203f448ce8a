"""Pressure relief, storage and switching: the direct-acting and pilot-operated relief valves, the
gas-charged accumulator, the on-off valve."""
from ..component import HYDRAULIC, SIGNAL, Component, Param, Port, register, state, hook
from ..expr import fn
from ..smooth_laws import clip01, signed_sqrt
from .valves import check_valve_flow, emit_spring_valve
from ..design_rules import accumulator_volume_min, relief_setting_min
from ..rules import Result


def pilot_relief_demand(p_p, p_t, p_cr, k_s):
    """Main-stage opening the pilot stage asks for, in [0, 1]: the pilot poppet cracks at p_cr and the
    main spool, balanced by the pilot flow's pressure drop, opens fully within the small override k_s."""
    return clip01((p_p - p_t - p_cr) / k_s)


def accumulator_compliance(p, v0, p0, n, width):
    """dV_oil/dp [m³/Pa] of a gas-charged accumulator, and its oil volume [m³].

    Above the precharge p0 (gauge) the gas, V0 at p0, is compressed polytropically:
    V_gas = V0 (p0_abs/p_abs)^(1/n), so V_oil = V0 - V_gas and dV_oil/dp = V_gas/(n p_abs).
    Below p0 the accumulator is empty and adds nothing; the edge is blended over `width`.
    """
    p_abs = max(p + 1e5, 1e3)
    p0_abs = p0 + 1e5
    ratio = p0_abs / p_abs if p_abs > p0_abs else 1.0
    v_gas = v0 * ratio ** (1.0 / n)
    return clip01((p - p0) / width) * v_gas / (n * p_abs), v0 - v_gas


@register
class ReliefValve(Component):
    """Direct-acting relief valve: shut below its cracking pressure, then opening linearly with
    the pressure above it (the spring's pressure override), Q = ξ Cv sqrt(Δp) (eq. 4, 12)."""
    type = "relief_valve"
    doc = "Direct-acting pressure relief valve P→T: cracks at p_cr, fully open p_cr + k_s above the outlet."
    ports = (Port("P", HYDRAULIC, "protected line (inlet)"), Port("T", HYDRAULIC, "tank (outlet)"))
    params = (
        Param("crack_pressure", "pressure", None, "setting: cracking pressure p_cr", 0, 1e9, "sizing"),
        Param("spring_stiffness", "pressure", 10e5, "pressure override from cracking to fully open, k_s", 1.0, 1e9),
        Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
    )
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    kernels = (check_valve_flow,)
    assumptions = ("A relief valve opens linearly with the pressure above cracking (no spool dynamics or "
                   "damping orifice).",)

    def symbol(self, pen):
        pen.box(0.8, 1.0)                                       # normally closed, P above T, the arrow off the
        pen.rect(-0.2, -0.25, 0.4, 0.5)                         # line; the spring that sets it, its own pilot
        pen.line([(0, 0.5), (0, 0.25)])
        pen.line([(0, -0.25), (0, -0.5)])
        pen.arrow((0.1, 0.2), (0.1, -0.2))
        pen.spring((0.2, -0.1), (0.38, -0.1), turns=3)
        pen.line([(0, 0.38), (-0.32, 0.38), (-0.32, 0.1), (-0.2, 0.1)], width=0.8, dashed=True)
        pen.port("P", "top", 0.0)
        pen.port("T", "bottom", 0.0)

    def emit(self, e):
        emit_spring_valve(e, "P", "T")

    def sizing_rules(self):
        return [self._relief_setting]

    def _relief_setting(self, ctx):
        relief_setting_rule(self, ctx)


def relief_setting_rule(comp, ctx) -> None:
    """A relief valve's setting above the working pressure (any relief valve: direct or pilot-operated).
    The main relief of a load-sensing machine (on a net its pump feeds, whose functions say what
    pressure their loads ask) stands above the higher of that and the highest load plus the pump's
    margin, which the pump must be able to reach."""
    main = _on_a_source(comp, ctx) and not ctx.has("inlet_pressure", own=True)
    if main:
        ctx.settle()
    loads, margins = ctx.all_facts("load_pressure"), ctx.all_facts("ls_margin")
    p_s, margin = ctx.input("inlet_pressure"), ctx.input("relief_margin")
    if main and loads and margins:
        worst = max(loads, key=loads.get)
        p_ls = loads[worst] + max(margins.values())
        ctx.add(comp, "relief_setting_min", Result(
            relief_setting_min(max(p_s, p_ls), margin), "pressure", "max(p_S, p_load,max + Δp_LS) + margin",
            comp.values["crack_pressure"], None, f"main relief above the working pressure and {worst}'s load "
            f"pressure plus the LS margin ({p_ls / 1e5:.1f} bar)", "min"), 11)
        return
    ctx.add(comp, "relief_setting_min", Result(
        relief_setting_min(p_s, margin), "pressure", "p_S + margin", comp.values["crack_pressure"], None,
        "relief setting above the working pressure", "min"), 11)


def _on_a_source(comp, ctx) -> bool:
    """Whether the relief's inlet shares a net with a component that supplies power (a pump)."""
    for ports in ctx.spec.nets.values():
        if (comp.name, "P") in ports and any(hook(ctx.spec.components[c], "energy_role", "loss") == "source" for c, _ in ports):
            return True
    return False


@register
class PilotReliefValve(Component):
    """Pilot-operated (two-stage) relief valve: a small pilot poppet sets the pressure, and the main
    spool, held shut by a light spring and the pilot chamber, follows the pilot's demand with the time
    constant of its control orifice. Its pressure override is a few bar where a direct-acting valve of
    the same size needs tens (Merritt ch. 9; Jelali & Kroll ch. 3): a flat pressure-flow curve."""
    type = "pilot_relief_valve"
    doc = "Pilot-operated relief valve P→T: a flat characteristic (override k_s), main stage lag τ."
    ports = ReliefValve.ports
    params = (
        Param("crack_pressure", "pressure", None, "setting: the pilot stage's cracking pressure p_cr", 0, 1e9,
              "sizing"),
        Param("spring_stiffness", "pressure", 3e5, "pressure override from cracking to fully open, k_s (chosen: "
              "3 bar, a typical two-stage valve)", 1.0, 1e9),
        Param("flow_coefficient", "flow_coefficient", None, "Cv of the main stage fully open (eq. 4-6)", 0, 1e-2,
              "sizing"),
        Param("main_stage_time", "time", 5e-3, "time constant of the main spool following the pilot (chosen: 5 ms)",
              1e-5, 1.0),
    )
    datasheet = ReliefValve.datasheet
    states = (state("opening", "dimensionless", "main-stage opening x in [0, 1]"),)
    kernels = (pilot_relief_demand,)
    assumptions = ("A pilot-operated relief valve's main stage follows its pilot with a first-order lag (no "
                   "pilot flow to tank, no overshoot of the main spool).",)

    def symbol(self, pen):
        pen.box(0.8, 1.0)                                       # as the relief, with its pilot stage
        pen.rect(-0.2, -0.25, 0.4, 0.5)
        pen.line([(0, 0.5), (0, 0.25)])
        pen.line([(0, -0.25), (0, -0.5)])
        pen.arrow((0.1, 0.2), (0.1, -0.2))
        pen.spring((0.2, -0.1), (0.38, -0.1), turns=3)
        pen.rect(0.22, 0.05, 0.14, 0.14)
        pen.line([(0, 0.38), (-0.32, 0.38), (-0.32, 0.1), (-0.2, 0.1)], width=0.8, dashed=True)
        pen.port("P", "top", 0.0)
        pen.port("T", "bottom", 0.0)

    def emit(self, e):
        x = e.state("opening")
        q = e.local("q", x * e.th("flow_coefficient") * fn.kernel("signed_sqrt", e.p("P") - e.p("T"), e.dp_t()))
        e.flow("P", -q)
        e.flow("T", q)
        e.record("flow", q, "flow")
        demand = e.call(pilot_relief_demand, e.p("P"), e.p("T"), e.th("crack_pressure"), e.th("spring_stiffness"))
        e.deriv("opening", (demand - x) / e.th("main_stage_time"))

    def sizing_rules(self):
        return [self._relief_setting]

    def _relief_setting(self, ctx):
        relief_setting_rule(self, ctx)


@register
class Accumulator(Component):
    """A gas-charged (bladder or piston) accumulator on one net: its compliance adds to the net's
    as an equivalent oil volume β·dV_oil/dp, so dp/dt = ΣQ / (ΣV/β + dV_oil/dp) (eq. 7)."""
    type = "accumulator"
    energy_role = "storage"
    doc = "Gas-charged accumulator: gas volume V0 at precharge p0, polytropic exponent n."
    ports = (Port("a", HYDRAULIC, "oil port"),)
    params = (
        Param("gas_volume", "volume", None, "gas volume V0 at the precharge (the nominal size)", 1e-6, 10.0, "sizing"),
        Param("precharge_pressure", "pressure", None, "gas precharge p0, gauge", 0, 1e9, "sizing"),
        Param("polytropic_exponent", "dimensionless", 1.4, "n: 1 isothermal (slow), 1.4 adiabatic (fast)",
              1.0, 1.7, fit=False),
        Param("edge_width", "pressure", 0.5e5, "blend at the precharge (chosen: 0.5 bar)", 1e2, 1e6, fit=False),
        Param("port_volume", "volume", 0.05e-3, "oil in the port and fluid end, always there (chosen: 0.05 l)",
              1e-9, 1.0),
    )
    kernels = (accumulator_compliance,)
    assumptions = ("Accumulator gas ideal and polytropic with a fixed exponent; no bladder or piston mass.",)

    def symbol(self, pen):
        pen.box(0.6, 0.9)                                       # a capsule with its gas side on top
        pen.ellipse(0, 0.05, 0.34, 0.6)
        pen.line([(-0.17, 0.08), (0.17, 0.08)])
        pen.line([(0, -0.25), (0, -0.45)])
        pen.port("a", "bottom", 0.0)

    def emit(self, e):
        compliance, v_oil = e.call(accumulator_compliance, e.p("a"), e.th("gas_volume"),
                                   e.th("precharge_pressure"), e.th("polytropic_exponent"), e.th("edge_width"), n=2)
        e.volume("a", e.th("port_volume") + e.fluid("bulk_modulus") * compliance)
        e.record("oil_volume", v_oil, "volume")

    def sizing_rules(self):
        return [self._gas_volume]

    def _gas_volume(self, ctx):
        pressures, dv = ctx.input("accumulator_pressures"), ctx.input("accumulator_oil_volume")
        if len(pressures) != 2:
            raise ctx.spec.source.error(("sizing", "accumulator_pressures"), "'accumulator_pressures' is two "
                                        "pressures: [lowest, highest] working pressure")
        p0, (p1, p2), n = self.values["precharge_pressure"], sorted(pressures), self.values["polytropic_exponent"]
        if not p0 < p1:
            ctx.notes.append(f"{self.name}: the precharge ({p0 / 1e5:g} bar) must lie below the lowest working "
                             f"pressure ({p1 / 1e5:g} bar), else the accumulator is empty there")
            return
        v0 = accumulator_volume_min(dv, p0 + 1e5, p1 + 1e5, p2 + 1e5, n)
        ctx.add(self, "accumulator_volume_min", Result(v0, "volume", "ΔV / ((p0/p1)^(1/n) - (p0/p2)^(1/n))",
                                                       self.values["gas_volume"], None,
                                                       "gas volume that delivers ΔV between p1 and p2", "min"), 12)


def on_off_flow(p_a, p_b, x, cv, dp_t):
    """Q a→b [m³/s] of a 2/2 on-off valve at opening x (eq. 4)."""
    return clip01(x) * cv * signed_sqrt(p_a - p_b, dp_t)


@register
class OnOffValve(Component):
    """A 2/2 solenoid on-off valve: open while its command exceeds 0.5, moving with a first-order
    switching time (the datasheet's response time is about 3 τ to 95 %)."""
    type = "on_off_valve"
    doc = "2/2 solenoid on-off valve a↔b: command > 0.5 opens it, with a switching time constant τ."
    ports = (Port("a", HYDRAULIC, "port a"), Port("b", HYDRAULIC, "port b"),
             Port("command", SIGNAL, "open when > 0.5", role="in", quantity="dimensionless"))
    params = (Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
              Param("switching_time", "time", 0.02, "time constant τ of the opening and closing", 1e-5, 10.0),
              Param("normally_open", "dimensionless", 0.0, "1: open without a command (inverted logic)", 0.0, 1.0,
                    fit=False))
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    states = (state("opening", "dimensionless", "spool opening x in [0, 1]"),)
    kernels = (on_off_flow,)
    dynamics_inputs = ("command",)

    def symbol(self, pen):
        pen.rect(-0.35, -0.25, 0.35, 0.5)                       # two envelopes: open, closed
        pen.rect(0.0, -0.25, 0.35, 0.5)
        pen.arrow((-0.3, 0.0), (-0.05, 0.0))
        pen.line([(0.12, -0.08), (0.18, 0.08)])
        pen.line([(0.35, -0.1), (0.45, -0.1), (0.45, 0.1), (0.35, 0.1)])   # the solenoid

    def emit(self, e):
        q = e.call(on_off_flow, e.p("a"), e.p("b"), e.state("opening"), e.th("flow_coefficient"), e.dp_t())
        e.flow("a", -q)
        e.flow("b", q)
        e.record("flow", q, "flow")

    def emit_dynamics(self, e):
        energised = fn.where(fn.greater(e.sig_in("command"), 0.5), 1.0, 0.0)
        on = e.local("target", fn.abs(energised - e.th("normally_open")))
        e.deriv("opening", (on - e.state("opening")) / e.th("switching_time"))
