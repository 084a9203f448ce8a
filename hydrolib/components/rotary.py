"""The rotary domain: a shaft's inertia, torque sources, a hydraulic motor, fixed and variable pumps.

A rotary net carries angle, speed and torque as a mechanical net carries s, v and force: one
component (an inertia) owns the rotation, the others add torques to it.
"""
import math

from ..component import HYDRAULIC, ROTARY, SIGNAL, Component, Param, Port, register, state
from ..smooth_laws import clip01, sat
from .mechanics import emit_effort
from ..design_rules import acceleration_torque, motor_displacement_min, pump_displacement_min
from ..errors import HydroError
from ..rules import Missing, Result


def inertia_acceleration(torque, omega, j, b, t_c, w0):
    """dω/dt [rad/s²] of a shaft: J dω/dt = ΣT - b ω - T_c·sat(ω/ω0) (viscous and Coulomb friction)."""
    return (torque - b * omega - t_c * sat(omega, w0)) / j


def motor_flow_torque(p_a, p_b, omega, d, eta_hm, c_l, w0):
    """(Q into A [m³/s], shaft torque [N·m]) of a hydraulic motor, A→B turning it forward.

    Q = D ω + C_l Δp (displacement and internal leakage, Merritt ch. 4); T = D Δp minus the
    hydro-mechanical loss (1 - η_hm) D |Δp|, which always opposes the motion.
    """
    dp = p_a - p_b
    return d * omega + c_l * dp, d * dp - (1.0 - eta_hm) * d * abs(dp) * sat(omega, w0)


@register
class RotaryInertia(Component):
    type = "rotary_inertia"
    energy_role = "load"
    doc = "A shaft with inertia J, viscous friction b and Coulomb friction (or a brake) T_c."
    ports = (Port("shaft", ROTARY, "gives angle and speed, takes the torques", role="motion"),)
    params = (
        Param("inertia", "inertia", None, "moment of inertia J", 1e-8, 1e8),
        Param("viscous_friction", "rotary_damping", 0.0, "viscous friction b", 0.0, 1e8),
        Param("coulomb_friction", "torque", 0.0, "Coulomb friction or brake torque T_c", 0.0, 1e9),
        Param("friction_speed", "angular_velocity", 0.01, "speed below which T_c is smoothed (as v_0 of eq. 8)",
              1e-6, 10.0),
        Param("initial_speed", "shaft_speed", 0.0, "ω at t = 0", -1e5, 1e5, "initial"),
    )
    states = (state("angle", "angle", "shaft angle"), state("speed", "shaft_speed", "shaft speed ω"))
    kernels = (inertia_acceleration,)

    def symbol(self, pen):
        pen.circle(0, 0, 0.25)
        pen.text(0, 0, "J")
        pen.line([(-0.45, 0), (-0.25, 0)], width=2.0)

    def emit(self, e):
        e.set_motion("shaft", e.state("angle"), e.state("speed"))

    def emit_dynamics(self, e):
        e.deriv("angle", e.state("speed"))
        e.deriv("speed", e.call(inertia_acceleration, e.total_force("shaft"), e.state("speed"), e.th("inertia"),
                                e.th("viscous_friction"), e.th("coulomb_friction"), e.th("friction_speed")))

    def initial(self, value):
        return {"angle": 0.0, "speed": value("initial_speed")}

    def sizing_rules(self):
        return [self._load_torque]

    def _load_torque(self, ctx):
        """The torque that turns it up to its speed in the acceleration time, against its friction."""
        v, w, t_acc = self.values, ctx.input("max_shaft_speed"), ctx.input("acceleration_time")
        torque = acceleration_torque(v["inertia"], w, t_acc, v["viscous_friction"], v["coulomb_friction"])
        ctx.add(self, "load_torque", Result(torque, "torque", "J ω / t_acc + b ω + T_c", None, None,
                                            f"torque to reach {w * 60 / (2 * math.pi):.0f} rpm in {t_acc:g} s"), 12)
        ctx.provide(self, "load_torque", torque)
        ctx.provide(self, "max_shaft_speed", w)


@register
class TorqueSource(Component):
    type = "torque_source"
    energy_role = "source"
    doc = "A torque on a shaft: constant, or the value of a signal (a load profile, measured data)."
    ports = (Port("shaft", ROTARY, "the shaft it acts on", role="force"),
             Port("value", SIGNAL, "torque [N·m] (optional)", role="in", optional=True, quantity="torque"))
    params = (Param("torque", "torque", 0.0, "torque when no signal drives it (positive: forward)", -1e9, 1e9),)

    def symbol(self, pen):
        pen.circle(0, 0, 0.3)
        pen.text(0, 0, "T")

    def emit(self, e):
        emit_effort(e, "shaft", "torque", "torque")


@register
class HydraulicMotor(Component):
    type = "hydraulic_motor"
    doc = "Fixed-displacement hydraulic motor: flow A→B turns the shaft forward (Merritt ch. 4)."
    ports = (Port("A", HYDRAULIC, "inlet when turning forward"), Port("B", HYDRAULIC, "outlet when turning forward"),
             Port("shaft", ROTARY, "output shaft", role="force"))
    params = (
        Param("displacement", "displacement", None, "displacement D per radian (datasheets: cm³/rev)", 1e-12, 1e-1,
              "sizing"),
        Param("hydromechanical_efficiency", "dimensionless", 0.95, "η_hm: torque delivered per D·Δp", 0.01, 1.0),
        Param("leakage_coefficient", "flow_per_pressure", 0.0, "internal leakage C_l, Q_leak = C_l Δp "
              "(η_v = Dω / (Dω + C_l Δp))", 0.0, 1e-6),
        Param("friction_speed", "angular_velocity", 0.01, "speed below which the torque loss is smoothed", 1e-6, 10.0),
    )
    kernels = (motor_flow_torque,)
    assumptions = ("Hydraulic motors and pumps with constant efficiencies (or a laminar leakage); no "
                   "displacement ripple.",)

    def symbol(self, pen):
        pen.box(1.0, 0.8)                                       # a motor: the triangles point in (both ways)
        pen.circle(0, 0, 0.28)
        pen.poly([(-0.1, -0.28), (0.1, -0.28), (0, -0.12)], fill=True)
        pen.poly([(-0.1, 0.28), (0.1, 0.28), (0, 0.12)], fill=True)
        pen.line([(-0.2, -0.2), (-0.2, -0.4)])
        pen.line([(0.2, -0.2), (0.2, -0.4)])
        pen.line([(0.28, 0), (0.5, 0)], width=2.0)             # the shaft
        pen.port("A", "bottom", -0.2)
        pen.port("B", "bottom", 0.2)
        pen.port("shaft", "right", 0.0)

    def emit(self, e):
        _, omega = e.motion("shaft")
        q, torque = e.call(motor_flow_torque, e.p("A"), e.p("B"), omega, e.th("displacement"),
                           e.th("hydromechanical_efficiency"), e.th("leakage_coefficient"), e.th("friction_speed"), n=2)
        e.flow("A", -q)
        e.flow("B", q)
        e.force("shaft", torque)
        e.record("flow", q, "flow")
        e.record("torque", torque, "torque")

    def sizing_rules(self):
        return [self._displacement, self._required_flow]

    def _required_flow(self, ctx):
        """The flow it swallows at its load's speed: D ω and its leakage at the working Δp."""
        dp = ctx.input("inlet_pressure") - ctx.input("return_pressure")
        q = self.values["displacement"] * ctx.fact("max_shaft_speed") + self.values["leakage_coefficient"] * dp
        ctx.add(self, "q_max", Result(q, "flow", "D ω + C_l Δp", None, None, "required flow"), 4)
        ctx.provide(self, "required_flow", q)

    def _displacement(self, ctx):
        dp = ctx.input("inlet_pressure") - ctx.input("return_pressure")
        ctx.add(self, "motor_displacement_min", Result(
            motor_displacement_min(ctx.fact("load_torque"), dp, self.values["hydromechanical_efficiency"]),
            "displacement", "T / (η_hm Δp)", self.values["displacement"], None,
            "motor displacement that holds the load torque at p_S - p_R", "min"), 13)


def pump_basics(what: str) -> tuple:
    """The ports and parameters every pump has: suction, outlet, a speed; D, n, η_v, η_hm."""
    ports = (Port("inlet", HYDRAULIC, "suction (tank)"), Port("outlet", HYDRAULIC, "pressure port"),
             Port("speed", SIGNAL, "shaft speed [rad/s] (optional; else the parameter)", role="in", optional=True,
                  quantity="shaft_speed"))
    params = (
        Param("displacement", "displacement", None, f"{what} per radian (datasheets: cm³/rev)", 1e-12, 1e-1,
              "sizing"),
        Param("speed", "shaft_speed", 0.0, "shaft speed n when no signal drives it", 0.0, 1e4),
        Param("volumetric_efficiency", "dimensionless", 0.95, "η_v: flow delivered per displaced volume", 0.01, 1.0),
        Param("hydromechanical_efficiency", "dimensionless", 0.9, "η_hm: displacement·Δp per torque drawn", 0.01, 1.0),
    )
    return ports, params


@register
class Pump(Component):
    """A fixed-displacement pump driven at a shaft speed (an electric motor or a diesel at its
    governed speed): Q = η_v D n into its outlet; the drive must supply T = D Δp / η_hm."""
    type = "pump"
    energy_role = "source"
    energy_input = "shaft_power"
    doc = "Fixed-displacement pump at a shaft speed (parameter or signal), with volumetric and hydro-mechanical efficiency."
    ports, params = pump_basics("displacement D")

    schematic_source = True

    def symbol(self, pen):
        pen.box(1.0, 0.8)                                       # ISO 1219: a circle, a filled triangle out
        pen.circle(0, 0, 0.28)
        pen.poly([(-0.12, 0.12), (0.12, 0.12), (0, 0.28)], fill=True)
        pen.line([(0, 0.28), (0, 0.4)])
        pen.line([(0, -0.28), (0, -0.4)])
        pen.line([(-0.5, 0), (-0.28, 0)], width=2.0)            # the drive shaft
        pen.port("outlet", "top", 0.0)
        pen.port("inlet", "bottom", 0.0)

    def emit(self, e):
        n = pump_speed(e, self)
        q = e.local("q", e.th("volumetric_efficiency") * e.th("displacement") * n)
        e.flow("inlet", -q)
        e.flow("outlet", q)
        e.record("flow", q, "flow")
        torque = e.local("torque", e.th("displacement") * (e.p("outlet") - e.p("inlet")) /
                         e.th("hydromechanical_efficiency"))
        e.record("torque", torque, "torque")
        e.record("shaft_power", torque * n, "power")

    def sizing_rules(self):
        return [self._pump_displacement, self._pump_flow]

    def _pump_displacement(self, ctx):
        pump_displacement_rule(self, ctx, self.values["displacement"])

    def _pump_flow(self, ctx):
        pump_flow_rule(self, ctx)


def pump_displacement_rule(comp, ctx, displacement) -> None:
    """The pump (its largest displacement) delivers the actuators' required flow at its speed.

    A pump that feeds several functions delivers the sum of the flows of those that run at once:
    the sizing input `simultaneous` names them (under the pump's name or at the top); without it,
    all of them, the case a duty cycle that commands every function fully reaches (a flow-sharing
    block shares out what is missing, but the machine then runs slower than commanded)."""
    if "speed" not in comp.given:
        raise Missing(f"'{comp.name}.speed' (the shaft speed is a signal here)")
    ctx.settle()
    flows = ctx.all_facts("required_flow")
    if len(flows) > 1 and ctx.has("duty"):
        _duty_rule(comp, ctx, displacement, flows)
        return
    if len(flows) > 1:
        names = ctx.input("simultaneous") if ctx.has("simultaneous") else sorted(flows)
        lacking = [n for n in names if n not in flows]
        if lacking:
            raise Missing(f"a required flow of {', '.join(lacking)} (named in 'simultaneous'), which "
                          f"only {', '.join(sorted(flows))} provide")
        q = sum(flows[n] for n in names)
        ctx.notes.append(f"{comp.name}: sized for {' + '.join(names)} at once ("
                         f"{' + '.join(f'{flows[n] * 6e4:.1f}' for n in names)} = {q * 6e4:.1f} l/min); "
                         "`sizing: {simultaneous: [...]}` names the functions the duty cycle runs together.")
        what = f"pump displacement for {len(names)} functions at once"
    else:
        q, what = ctx.fact("required_flow"), "pump displacement for the required flow"
    ctx.add(comp, "pump_displacement_min", Result(
        pump_displacement_min(q, comp.values["speed"], comp.values["volumetric_efficiency"]),
        "displacement", "Q / (η_v n)", displacement, None, what, "min"), 14)


def _duty_rule(comp, ctx, displacement, flows) -> None:
    """The pump for the duty table's worst row: Σ share·Q_required of the functions that run
    together, over η_v n; each row's flow in the notes."""
    duty = ctx.input("duty")
    lacking = sorted({n for row in duty.values() for n in row if n not in flows})
    if lacking:
        raise Missing(f"a required flow of {', '.join(lacking)} (named in 'duty'), which only "
                      f"{', '.join(sorted(flows))} provide")
    totals = {row: sum(share * flows[n] for n, share in shares.items()) for row, shares in duty.items()}
    worst = max(totals, key=totals.get)
    for row, q in totals.items():
        ctx.notes.append(f"{comp.name}: duty '{row}': " + " + ".join(f"{s:g}·{flows[n] * 6e4:.1f}" for n, s in
                                                                    duty[row].items()) + f" = {q * 6e4:.1f} l/min")
    ctx.add(comp, "pump_displacement_min", Result(
        pump_displacement_min(totals[worst], comp.values["speed"], comp.values["volumetric_efficiency"]),
        "displacement", "Σ share·Q / (η_v n)", displacement, None,
        f"pump displacement for the duty's worst row, '{worst}' ({totals[worst] * 6e4:.1f} l/min)", "min"), 14)


def pump_flow_rule(comp, ctx) -> None:
    """What the declared pump delivers at full displacement, η_v D n (a line's drop is taken at it),
    and a load-sensing pump's declared margin (what a main relief must stand above the loads)."""
    if "speed" not in comp.given:
        raise Missing(f"'{comp.name}.speed' (the shaft speed is a signal here)")
    v = comp.values
    ctx.provide(comp, "pump_flow", v["volumetric_efficiency"] * v["displacement"] * v["speed"])
    if comp.choice.get("control") == "load_sensing":
        ctx.provide(comp, "ls_margin", v["margin_pressure"])


def ls_margin_rule(comp, ctx) -> None:
    """The LS margin a load-sensing pump must hold: the largest drop a section's metering edge
    needs, fully open, to pass its function's required flow, (Q/Cv)² (eq. 4), plus the lines'
    drops between pump and block at the pump's flow."""
    ctx.settle()
    drops = ctx.all_facts("section_drop")
    if not drops:
        raise Missing("a load-sensing section's drop at its function's flow, which no section provides")
    lines = ctx.all_facts("line_drop")
    worst = max(drops, key=drops.get)
    need = drops[worst] + sum(lines.values())
    what = f"LS margin: {worst}'s edge at its flow{' and the lines ' + ', '.join(lines) if lines else ''}"
    ctx.add(comp, "ls_margin_min", Result(need, "pressure", "(Q/Cv)² + Σ 128 ρ ν L Q/(π d⁴)",
                                          comp.values["margin_pressure"], None, what, "min"), 15)


def pump_speed(e, comp) -> str:
    """The shaft speed of a pump: its speed signal, else its parameter; neither is an error."""
    if e.sig_in("speed") is None and "speed" not in comp.given:
        raise HydroError(f"pump '{comp.name}' has no speed source: give 'speed' (e.g. 1500 rpm) or connect "
                         "its speed port to a signal", e.spec.source.where(("components", comp.name)))
    return e.sig_in("speed") or e.th("speed")


def swash_rate(control, eps, cmd, p_out, p_ls, margin, p_max, band, tau):
    """dε/dt [1/s] of a variable pump's displacement fraction ε ∈ [0, 1].

    control 0 (signal): ε follows the command with the time constant τ.
    control 1 (load sensing) and 2 (pressure compensator): the controller spool compares the outlet
    with p_LS + margin (or with the setting) and strokes the swash plate at a rate proportional to
    its error, full rate 1/τ beyond `band`; a pressure cut-off at p_max overrides both. The rate is
    the integral action that holds p_out - p_LS at the margin whatever the flow (Manring ch. 8).
    """
    if control < 0.5:
        rate = (clip01(cmd) - eps) / tau
    else:
        target = p_ls + margin if control < 1.5 else p_max
        err = min(target, p_max) - p_out
        rate = max(-1.0, min(1.0, err / band)) / tau
    if (eps >= 1.0 and rate > 0.0) or (eps <= 0.0 and rate < 0.0):   # the swash plate's stops
        return 0.0
    return rate


CONTROLS = ("signal", "load_sensing", "pressure")


@register
class VariablePump(Component):
    """A variable-displacement (swash-plate) pump at a shaft speed: Q = η_v ε D_max n, with ε set by
    a command, by a load-sensing controller (outlet held a margin above the LS signal) or by a
    pressure compensator (outlet held at a setting); every control has a pressure cut-off."""
    type = "variable_pump"
    energy_role = "source"
    energy_input = "shaft_power"
    doc = "Variable pump: displacement by a signal, a load-sensing controller (margin) or a pressure compensator."
    ports = pump_basics("")[0] + (
        Port("load_sense", HYDRAULIC, "LS signal line (no flow; control load_sensing)", optional=True),
        Port("command", SIGNAL, "displacement fraction ε in [0, 1] (control signal)", role="in", optional=True,
             quantity="dimensionless"))
    params = pump_basics("largest displacement D_max")[1] + (
        Param("margin_pressure", "pressure", 20e5, "LS margin Δp_LS held between outlet and LS line", 0, 1e8),
        Param("pressure_setting", "pressure", 350e5, "compensator setting / cut-off p_max (chosen: 350 bar)",
              1e5, 1e9),
        Param("control_band", "pressure", 20e5, "pressure error that strokes the plate at full rate (chosen: "
              "20 bar; a tighter band is a higher loop gain, and 5 bar sets examples/ls_lift's load oscillating)",
              1.0, 1e8),
        Param("stroke_time", "time", 0.05, "time constant τ, zero to full displacement (chosen: 50 ms)",
              1e-4, 10.0),
        Param("leakage_coefficient", "flow_per_pressure", 0.0, "internal leakage outlet→inlet, C_l Δp: at zero "
              "stroke the controller holds the ε that makes it up", 0.0, 1e-6),
        Param("initial_fraction", "dimensionless", 1.0, "ε at t = 0", 0.0, 1.0, "initial"),
    )
    choices = {"control": CONTROLS}
    states = (state("fraction", "dimensionless", "displacement fraction ε"),)
    kernels = (swash_rate,)
    dynamics_inputs = ("command",)
    figure_signals = (("fraction", "pump ε", "openings"),)
    assumptions = ("A variable pump's controller is a rate-limited integrator on its pressure error (no "
                   "controller spool dynamics, no swash-plate torque).",)

    def validate(self):
        control = self.choice.get("control", "signal")
        if control == "load_sensing" and not self.values.get("margin_pressure"):
            return [("margin_pressure", "a load-sensing pump needs its margin pressure")]
        return []

    def port_rules(self):
        control = self.choice.get("control", "signal")
        need = {"signal": "command", "load_sensing": "load_sense"}.get(control)
        return {need: (True, f"control '{control}' reads it")} if need else {}

    schematic_source = True

    def symbol(self, pen):
        pen.box(1.4, 0.8)                                       # a variable pump and its control
        pen.circle(0, 0, 0.28)
        pen.poly([(-0.12, 0.12), (0.12, 0.12), (0, 0.28)], fill=True)
        pen.arrow((-0.3, -0.3), (0.3, 0.3))
        pen.line([(0, 0.28), (0, 0.4)])
        pen.line([(0, -0.28), (0, -0.4)])
        pen.line([(-0.7, 0), (-0.28, 0)], width=2.0)            # the drive shaft
        pen.rect(0.38, -0.12, 0.18, 0.24)                       # the displacement control, its spring and
        pen.spring((0.47, -0.12), (0.47, -0.3), turns=2)        # the load-sense pilot onto it
        pen.line([(0.56, 0.0), (0.7, 0.0)], width=0.8, dashed=True)
        pen.line([(0.38, 0.0), (0.28, 0.0)], width=0.8)
        pen.port("outlet", "top", 0.0)
        pen.port("inlet", "bottom", 0.0)
        pen.port("load_sense", "right", 0.0, pilot=True)

    def emit(self, e):
        n = pump_speed(e, self)
        eps = e.state("fraction")
        q = e.local("q", e.th("volumetric_efficiency") * eps * e.th("displacement") * n -
                    e.th("leakage_coefficient") * (e.p("outlet") - e.p("inlet")))
        e.flow("inlet", -q)
        e.flow("outlet", q)
        e.record("flow", q, "flow")
        torque = e.local("torque", eps * e.th("displacement") * (e.p("outlet") - e.p("inlet")) /
                         e.th("hydromechanical_efficiency"))
        e.record("torque", torque, "torque")
        e.record("shaft_power", torque * n, "power")

    def emit_dynamics(self, e):
        control = float(CONTROLS.index(self.choice.get("control", "signal")))
        cmd = e.sig_in("command") or 0.0
        p_ls = e.p("load_sense") if e.connected("load_sense") else 0.0
        e.deriv("fraction", e.call(swash_rate, control, e.state("fraction"), cmd, e.p("outlet"), p_ls,
                                   e.th("margin_pressure"), e.th("pressure_setting"), e.th("control_band"),
                                   e.th("stroke_time")))

    def initial(self, value):
        return {"fraction": value("initial_fraction")}

    def sizing_rules(self):
        rules = [self._pump_displacement, self._pump_flow]
        return rules + ([self._ls_margin] if self.choice.get("control") == "load_sensing" else [])

    def _pump_displacement(self, ctx):
        pump_displacement_rule(self, ctx, self.values["displacement"])

    def _pump_flow(self, ctx):
        pump_flow_rule(self, ctx)

    def _ls_margin(self, ctx):
        ls_margin_rule(self, ctx)



def drum_acceleration(torque, omega, j, m, r, g, b):
    """dω/dt of a winch drum hoisting a load on its rope: (J + m r²) dω/dt = ΣT - m g r - b ω
    (θ > 0 winds the rope in and lifts the load)."""
    return (torque - m * g * r - b * omega) / (j + m * r * r)


@register
class WinchDrum(Component):
    """A winch drum with a load hanging on its rope: the drum owns the rotation, the load's mass
    reflected as m r² and its weight as the torque m g r (one layer of rope: r fixed)."""
    type = "winch_drum"
    energy_role = "load"
    doc = "Winch drum with a hanging load: rope force m g becomes the torque m g r on the shaft."
    ports = (Port("shaft", ROTARY, "drum shaft: gives angle and speed, takes the torques", role="motion"),)
    params = (
        Param("radius", "length", None, "rope radius r on the drum", 1e-3, 10.0, "sizing"),
        Param("inertia", "inertia", 1.0, "drum inertia J", 1e-6, 1e8),
        Param("load_mass", "mass", None, "mass on the rope m", 0.0, 1e7),
        Param("gravity", "acceleration", 9.81, "g", 0, 100),
        Param("viscous_friction", "rotary_damping", 0.0, "bearing friction b", 0.0, 1e8),
    )
    states = (state("angle", "angle", "drum angle (positive: hoisting)"), state("speed", "shaft_speed", "drum speed ω"))
    kernels = (drum_acceleration,)
    velocity_state = "speed"     # `hold` finds the pressure that holds the load at rest

    def symbol(self, pen):
        pen.rect(-0.3, -0.25, 0.45, 0.5)                        # a drum and its rope
        pen.line([(0.15, 0.2), (0.35, 0.2), (0.35, -0.3)])
        pen.rect(0.27, -0.38, 0.16, 0.1)

    def emit(self, e):
        e.set_motion("shaft", e.state("angle"), e.state("speed"))
        e.record("rope_position", e.th("radius") * e.state("angle"), "length")

    def sizing_rules(self):
        return [self._load_torque]

    def _load_torque(self, ctx):
        v = self.values
        ctx.provide(self, "load_torque", v["load_mass"] * v["gravity"] * v["radius"])

    def emit_dynamics(self, e):
        e.deriv("angle", e.state("speed"))
        e.deriv("speed", e.call(drum_acceleration, e.total_force("shaft"), e.state("speed"), e.th("inertia"),
                                e.th("load_mass"), e.th("radius"), e.th("gravity"), e.th("viscous_friction")))
