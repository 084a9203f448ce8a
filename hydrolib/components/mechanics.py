"""Mechanisms that own a coordinate: the crane boom (1-DOF, Fig. 1) and a lifted mass."""
import math

from ..component import MECHANICAL, SIGNAL, Component, Param, Port, register, state
from ..expr import fn
from ..rules import Result

G = 9.81


def boom_kinematics(theta, bx, by, a, l_min):
    """(s, r): stroke s = l(θ) - l_min and moment arm r = dl/dθ [m] of the cylinder on the boom.

    Pivot at (0, 0); base joint B = (bx, by); rod eye on the boom axis at distance a.
    """
    cx, cy = a * math.cos(theta), a * math.sin(theta)
    l = math.sqrt((cx - bx) * (cx - bx) + (cy - by) * (cy - by))
    return l - l_min, a * (bx * math.sin(theta) - by * math.cos(theta)) / l


def boom_acceleration(theta, f, r, m, r_g, k_g, g):
    """θ'' from J_A θ'' = F·r(θ) - m g r_G cos θ, with J_A = m (r_G² + k_G²)."""
    return (f * r - m * g * r_g * math.cos(theta)) / (m * (r_g * r_g + k_g * k_g))


@register
class Boom(Component):
    type = "boom"
    energy_role = "load"
    doc = "Planar boom about pivot A = (0, 0), driven by a cylinder from B to a rod eye on its axis."
    ports = (Port("mech", MECHANICAL, "cylinder attachment: gives s and v, takes the rod force", role="motion"),)
    params = (
        Param("base_x", "length", None, "cylinder base joint B, x (Fig. 1)", -100, 100, "geometry"),
        Param("base_y", "length", None, "cylinder base joint B, y (Fig. 1)", -100, 100, "geometry"),
        Param("rod_eye_distance", "length", None, "pivot to rod eye C along the boom axis", 1e-3, 100, "geometry"),
        Param("min_length", "length", None, "cylinder pin-to-pin length at s = 0, l_min (Table 1)", 1e-3, 100, "geometry"),
        Param("cog_distance", "length", None, "pivot to centre of gravity r_G (section 2)", 0, 100, "geometry"),
        Param("gyration_radius", "length", 0.0, "radius of gyration about the COG, k_G", 0, 100, "geometry"),
        Param("mass", "mass", None, "mass of boom and load m (section 2)", 1e-3, 1e7),
        Param("gravity", "acceleration", G, "gravitational acceleration g", 0, 100),
        Param("initial_stroke", "length", 0.0, "stroke s at t = 0, at rest", -1, 100, "initial"),
    )
    states = (state("angle", "angle", "boom angle θ above horizontal"),
              state("angular_velocity", "angular_velocity", "dθ/dt"))
    kernels = (boom_kinematics, boom_acceleration)
    velocity_state = "angular_velocity"

    def symbol(self, pen):
        pen.poly([(-0.4, -0.3), (-0.25, -0.3), (-0.325, -0.15)])   # the pivot and the boom
        pen.line([(-0.325, -0.15), (0.45, 0.3)], width=2.5)

    def emit(self, e):
        theta, omega = e.state("angle"), e.state("angular_velocity")
        s, r = e.call(boom_kinematics, theta, e.th("base_x"), e.th("base_y"), e.th("rod_eye_distance"),
                      e.th("min_length"), n=2)
        v = e.local("v", r * omega)
        e.set_motion("mech", s, v)
        self._r = r
        e.record("moment_arm", r, "length")

    def emit_dynamics(self, e):
        theta = e.state("angle")
        e.deriv("angle", e.state("angular_velocity"))
        e.deriv("angular_velocity", e.call(
            boom_acceleration, theta, e.total_force("mech"), self._r, e.th("mass"), e.th("cog_distance"),
            e.th("gyration_radius"), e.th("gravity")))

    def initial(self, value):
        return {"angle": boom_angle(value("initial_stroke"), value), "angular_velocity": 0.0}

    def initial_kernels(self):
        return {"angle": (boom_angle_at, ("initial_stroke", "base_x", "base_y", "rod_eye_distance", "min_length")),
                "angular_velocity": 0.0}


    # --- sizing: the buckling length (eq. 2), the equivalent mass (Fig. 9), statics ------------------
    def sizing_rules(self):
        return [self._buckling_length, self._equivalent_mass, self._static_force]

    def _buckling_length(self, ctx):
        ctx.provide(self, "buckling_length", self.values["min_length"] + ctx.fact("stroke"))

    def _equivalent_mass(self, ctx):
        v = self.values

        def m_eq(s, m):
            arm = boom_kinematics(boom_angle(s, v.get), v["base_x"], v["base_y"], v["rod_eye_distance"],
                                  v["min_length"])[1]
            return m * (v["cog_distance"] ** 2 + v["gyration_radius"] ** 2) / arm ** 2
        ctx.provide(self, "equivalent_mass", (m_eq, ctx.input("load_cases")))

    def _static_force(self, ctx):
        import numpy as np
        strokes = np.linspace(0, ctx.fact("stroke"), 101)
        forces = [static_force(s, self.values.get) for s in strokes]
        i = int(np.argmax(forces))
        ctx.add(self, "static_force_max", Result(max(forces), "force", "statics", None, None,
                                                 "largest static cylinder force"), 16)
        ctx.notes.append(f"The largest static cylinder force is {forces[i] / 1e3:.1f} kN at s = {strokes[i]:.2f} m "
                         f"(at s = 0 it is {forces[0] / 1e3:.1f} kN).")


def boom_angle(s, value) -> float:
    """θ where the stroke is s, in closed form: l² = a² + |B|² - 2a|B| cos(θ - φ), φ = angle of B.

    The branch θ ∈ (φ, φ + π) is the one on which l grows with θ (the working range).
    """
    try:
        return boom_angle_at(s, *(value(k) for k in ("base_x", "base_y", "rod_eye_distance", "min_length")))
    except ValueError:
        raise ValueError(f"stroke {s:g} m is out of the boom's reach") from None


def boom_angle_at(s, bx, by, a, l_min):
    """boom_angle as a kernel, for the FMU's start state (C's acos gives NaN out of reach, where
    Python's raises)."""
    rb = math.hypot(bx, by)
    c = (a * a + rb * rb - (l_min + s) * (l_min + s)) / (2.0 * a * rb)
    return math.atan2(by, bx) + math.acos(c)


def static_force(s, value) -> float:
    """Cylinder force [N] that holds the boom at rest at stroke s (the sizing checkpoint)."""
    th = boom_angle(s, value)
    _, r = boom_kinematics(th, value("base_x"), value("base_y"), value("rod_eye_distance"), value("min_length"))
    return value("mass") * value("gravity") * value("cog_distance") * math.cos(th) / r


def mass_acceleration(f, m, g):
    """s'' of a mass along its line of motion: the forces, less gravity's component along it."""
    return f / m - g


@register
class Mass(Component):
    type = "mass"
    energy_role = "load"
    doc = "A mass lifted vertically by the rod, against gravity (teaching circuits)."
    ports = (Port("mech", MECHANICAL, "gives s and v, takes the rod force", role="motion"),)
    params = (
        Param("mass", "mass", None, "lifted mass m", 1e-6, 1e8),
        Param("gravity", "acceleration", G, "gravitational acceleration g", 0, 100),
        Param("initial_position", "length", 0.0, "stroke at t = 0", -100, 100, "initial"),
        Param("incline", "angle", math.pi / 2, "slope of its line of motion: 90° vertical (lifted), 0° horizontal",
              -math.pi / 2, math.pi / 2),
    )
    states = (state("position", "length", "stroke s"), state("velocity", "velocity", "ds/dt"))
    kernels = (mass_acceleration,)
    velocity_state = "velocity"

    def symbol(self, pen):
        pen.rect(-0.25, -0.25, 0.5, 0.5)
        pen.text(0, 0, "m", size=9)

    def emit(self, e):
        e.set_motion("mech", e.state("position"), e.state("velocity"))

    def emit_dynamics(self, e):
        e.deriv("position", e.state("velocity"))
        g = e.th("gravity") * fn.math("sin", e.th("incline"))
        e.deriv("velocity", e.call(mass_acceleration, e.total_force("mech"), e.th("mass"), g))

    def initial(self, value):
        return {"position": value("initial_position"), "velocity": 0.0}

    def sizing_rules(self):
        return [self._equivalent_mass]

    def _equivalent_mass(self, ctx):
        """A lifted mass is its own equivalent mass; the load cases, if declared, replace it."""
        loads = ctx.input("load_cases") if ctx.has("load_cases") else [self.values["mass"]]
        ctx.provide(self, "equivalent_mass", (lambda s, m: m, loads))


@register
class MotionSource(Component):
    """Prescribed motion (test benches): the rod moves as told, whatever force that takes."""
    type = "motion_source"
    energy_role = "source"
    doc = "Prescribed rod motion s, v: constants, or signals (a profile, or a measured column)."
    ports = (Port("mech", MECHANICAL, "gives s and v; the force is recorded, not resisted", role="motion"),
             Port("position", SIGNAL, "s [m] (optional)", role="in", optional=True, quantity="length"),
             Port("velocity", SIGNAL, "v [m/s] (optional)", role="in", optional=True,
                  quantity="velocity"))
    params = (Param("position", "length", 0.0, "s when no signal drives it", -100, 100),
              Param("velocity", "velocity", 0.0, "v when no signal drives it", -100, 100),
              Param("orientation", "dimensionless", 1.0, "+1 if the signal's s grows as the rod extends, "
                    "-1 if it grows as the rod retracts", -1.0, 1.0, fit=False),
              Param("offset", "length", 0.0, "rod stroke where the signal's s is zero", -100, 100))

    def symbol(self, pen):
        pen.circle(0, 0, 0.3)
        pen.text(0, 0, "s(t)")

    def emit(self, e):
        k = e.th("orientation")
        s = e.sig_in("position") or e.th("position")
        v = e.sig_in("velocity") or e.th("velocity")
        e.set_motion("mech", e.th("offset") + k * s, k * v)


@register
class ForceSource(Component):
    type = "force_source"
    energy_role = "source"
    doc = "A force on a mechanical net: constant, or the value of a signal (a load profile, measured data)."
    ports = (Port("mech", MECHANICAL, "where it acts (positive: along the net's s)", role="force"),
             Port("value", SIGNAL, "force [N] (optional)", role="in", optional=True, quantity="force"))
    params = (Param("force", "force", 0.0, "force when no signal drives it", -1e9, 1e9),)

    def symbol(self, pen):
        pen.circle(0, 0, 0.3)
        pen.text(0, 0, "F")

    def emit(self, e):
        emit_effort(e, "mech", "force", "force")


def emit_effort(e, port, param, quantity) -> None:
    """A force (or torque) on a motion net: the `value` signal if connected, else the parameter."""
    f = e.local(param, e.sig_in("value") or e.th(param))
    e.force(port, f)
    e.record(param, f, quantity)


@register
class Spring(Component):
    type = "spring"
    energy_role = "storage"
    doc = "A linear spring to ground: F = -k (s - s0)."
    ports = (Port("mech", MECHANICAL, "the moving end", role="force"),)
    params = (Param("stiffness", "stiffness", None, "spring rate k", 0, 1e12),
              Param("free_position", "length", 0.0, "s where it is relaxed, s0", -100, 100))

    def symbol(self, pen):
        pen.spring((-0.4, 0.0), (0.4, 0.0))

    def emit(self, e):
        s, _ = e.motion("mech")
        f = e.local("force", -e.th("stiffness") * (s - e.th("free_position")))
        e.force("mech", f)
        e.record("force", f, "force")


@register
class Damper(Component):
    type = "damper"
    doc = "A linear damper to ground: F = -c v."
    ports = (Port("mech", MECHANICAL, "the moving end", role="force"),)
    params = (Param("damping", "damping", None, "damping coefficient c", 0, 1e12),)

    def symbol(self, pen):
        pen.line([(-0.4, 0), (-0.05, 0)])                        # a dashpot
        pen.line([(-0.05, -0.15), (-0.05, 0.15)], width=2)
        pen.line([(-0.15, 0.2), (0.15, 0.2), (0.15, -0.2), (-0.15, -0.2)])
        pen.line([(0.15, 0), (0.4, 0)])

    def emit(self, e):
        _, v = e.motion("mech")
        f = e.local("force", -e.th("damping") * v)
        e.force("mech", f)
        e.record("force", f, "force")


def stop_force(s, v, lo, hi, k, c):
    """Force [N] of a pair of end stops on a moving body: a stiff spring-damper past `lo` or `hi`
    that only pushes (a contact cannot pull the body back, so a damper that would is cut to 0)."""
    if s > hi:
        return min(0.0, -k * (s - hi) - c * v)
    if s < lo:
        return max(0.0, k * (lo - s) - c * v)
    return 0.0


@register
class EndStop(Component):
    type = "end_stop"
    doc = "End stops at s_min and s_max on a mechanical net: a stiff spring-damper that only pushes."
    ports = (Port("mech", MECHANICAL, "the moving body", role="force"),)
    params = (Param("lower", "length", None, "lower stop s_min", -100, 100),
              Param("upper", "length", None, "upper stop s_max", -100, 100),
              Param("stiffness", "stiffness", 1e8, "contact stiffness (as the cylinder's, reference page)", 0, 1e12),
              Param("damping", "damping", 3e6, "contact damping (as the cylinder's, reference page)", 0, 1e10))
    kernels = (stop_force,)

    def validate(self):
        if self.values.get("lower", 0) >= self.values.get("upper", 1):
            return [("upper", "the upper stop must lie above the lower one")]
        return []

    def symbol(self, pen):
        pen.line([(0.1, -0.3), (0.1, 0.3)], width=2.5)           # a wall, hatched
        for k in range(5):
            pen.line([(0.1, -0.25 + 0.12 * k), (0.22, -0.15 + 0.12 * k)], width=0.8)

    def emit(self, e):
        s, v = e.motion("mech")
        f = e.call(stop_force, s, v, e.th("lower"), e.th("upper"), e.th("stiffness"), e.th("damping"))
        e.force("mech", f)
        e.record("force", f, "force")
