"""The rotary domain: a shaft's inertia, torque sources, a hydraulic motor and a pump.

A rotary net carries angle, speed and torque as a mechanical net carries s, v and force: one
component (an inertia) owns the rotation, the others add torques to it.
"""
from ..component import HYDRAULIC, ROTARY, SIGNAL, Component, Param, Port, register, state
from ..regularize import sat
from .mechanics import emit_effort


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

    def emit(self, e):
        e.set_motion("shaft", e.state("angle"), e.state("speed"))

    def emit_dynamics(self, e):
        e.deriv("angle", e.state("speed"))
        e.deriv("speed", e.call(inertia_acceleration, e.total_force("shaft"), e.state("speed"), e.th("inertia"),
                                e.th("viscous_friction"), e.th("coulomb_friction"), e.th("friction_speed")))

    def initial(self, value):
        return {"angle": 0.0, "speed": value("initial_speed")}


@register
class TorqueSource(Component):
    type = "torque_source"
    doc = "A torque on a shaft: constant, or the value of a signal (a load profile, measured data)."
    ports = (Port("shaft", ROTARY, "the shaft it acts on", role="force"),
             Port("value", SIGNAL, "torque [N·m] (optional)", role="in", optional=True))
    params = (Param("torque", "torque", 0.0, "torque when no signal drives it (positive: forward)", -1e9, 1e9),)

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

    def emit(self, e):
        _, omega = e.motion("shaft")
        q, torque = e.call(motor_flow_torque, e.p("A"), e.p("B"), omega, e.th("displacement"),
                           e.th("hydromechanical_efficiency"), e.th("leakage_coefficient"), e.th("friction_speed"), n=2)
        e.flow("A", f"-{q}")
        e.flow("B", q)
        e.force("shaft", torque)
        e.record("flow", q, "flow")
        e.record("torque", torque, "torque")


@register
class Pump(Component):
    """A fixed-displacement pump driven at a shaft speed (an electric motor or a diesel at its
    governed speed): Q = η_v D n into its outlet; the drive must supply T = D Δp / η_hm."""
    type = "pump"
    doc = "Fixed-displacement pump at a shaft speed (parameter or signal), with volumetric and hydro-mechanical efficiency."
    ports = (Port("inlet", HYDRAULIC, "suction (tank)"), Port("outlet", HYDRAULIC, "pressure port"),
             Port("speed", SIGNAL, "shaft speed [rad/s] (optional; else the parameter)", role="in", optional=True))
    params = (
        Param("displacement", "displacement", None, "displacement D per radian (datasheets: cm³/rev)", 1e-12, 1e-1,
              "sizing"),
        Param("speed", "shaft_speed", 0.0, "shaft speed n when no signal drives it", 0.0, 1e4),
        Param("volumetric_efficiency", "dimensionless", 0.95, "η_v: flow delivered per D·n", 0.01, 1.0),
        Param("hydromechanical_efficiency", "dimensionless", 0.9, "η_hm: D·Δp per torque drawn", 0.01, 1.0),
    )
    def emit(self, e):
        if e.sig_in("speed") is None and "speed" not in self.given:
            from ..errors import HydroError
            raise HydroError(f"pump '{self.name}' has no speed source: give 'speed' (e.g. 1500 rpm) or connect "
                             "its speed port to a signal", e.spec.source.where(("components", self.name)))
        n = e.sig_in("speed") or e.th("speed")
        q = e.local("q", f"{e.th('volumetric_efficiency')} * {e.th('displacement')} * {n}")
        e.flow("inlet", f"-{q}")
        e.flow("outlet", q)
        e.record("flow", q, "flow")
        e.record("torque", f"{e.th('displacement')} * ({e.p('outlet')} - {e.p('inlet')}) / "
                 f"{e.th('hydromechanical_efficiency')}", "torque")


def drum_acceleration(torque, omega, j, m, r, g, b):
    """dω/dt of a winch drum hoisting a load on its rope: (J + m r²) dω/dt = ΣT - m g r - b ω
    (θ > 0 winds the rope in and lifts the load)."""
    return (torque - m * g * r - b * omega) / (j + m * r * r)


@register
class WinchDrum(Component):
    """A winch drum with a load hanging on its rope: the drum owns the rotation, the load's mass
    reflected as m r² and its weight as the torque m g r (one layer of rope: r fixed)."""
    type = "winch_drum"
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

    def emit(self, e):
        e.set_motion("shaft", e.state("angle"), e.state("speed"))
        e.record("rope_position", f"{e.th('radius')} * {e.state('angle')}", "length")

    def emit_dynamics(self, e):
        e.deriv("angle", e.state("speed"))
        e.deriv("speed", e.call(drum_acceleration, e.total_force("shaft"), e.state("speed"), e.th("inertia"),
                                e.th("load_mass"), e.th("radius"), e.th("gravity"), e.th("viscous_friction")))
