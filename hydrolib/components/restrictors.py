"""Capacitance and resistance: the volume of eq. 7, a line between two nets, the orifice of eq. 4-6."""
from ..component import HYDRAULIC, Component, Effect, Param, Port, register, state
from ..regularize import signed_sqrt


def orifice_flow(p_a, p_b, cv, dp_t):
    """Q [m^3/s] from a to b through a fixed orifice (eq. 4 with ξ = 1)."""
    return cv * signed_sqrt(p_a - p_b, dp_t)


@register
class Volume(Component):
    type = "volume"
    doc = "Oil volume of a line or block; gives its net a pressure state (eq. 7)."
    ports = (Port("a", HYDRAULIC, "the net this volume belongs to"),)
    params = (Param("volume", "volume", None, "volume V (eq. 7)", 1e-9, 10.0),)

    def emit(self, e):
        e.volume("a", e.th("volume"))


@register
class Line(Component):
    """A hose or pipe between two nets: its volume, and (effect) the resistance along it.

    Declared (effect off) it is exactly one node: net b takes net a's pressure, every flow into b
    counts at a, and all of V sits at a (eq. 7). With `resistance` on it is a π-section: V/2 at
    each end and a laminar Q = (p_a − p_b)/R between them, so the two ends differ by R·Q.
    Net b must have no other volume (its pressure is this line's to set).
    """
    type = "line"
    doc = "Hose or pipe between nets a and b: volume V; effect `resistance` splits it into a π-section."
    ports = (Port("a", HYDRAULIC, "one end (the net that carries the line's pressure state)"),
             Port("b", HYDRAULIC, "the other end; its pressure is set by the line", role="pressure"))
    params = (Param("volume", "volume", None, "volume V of the line (eq. 7)", 1e-9, 10.0),)
    states = (state("end_pressure", "pressure", "pressure at end b (used when the resistance is on)"),)
    effects = (Effect("resistance", "a pressure drop along the line: laminar Q = (p_a − p_b)/R between "
                      "two half volumes", (Param("coefficient", "hydraulic_resistance", 1e8,
                                                 "line resistance R = Δp/Q (1e8: 1.4 bar at 87 l/min)",
                                                 0.0, 1e12),)),)

    def emit(self, e):
        on = e.on("resistance")
        e.volume("a", f"{e.th('volume')} * (1.0 - 0.5 * {on})")
        e.set_pressure("b", f"{on} * {e.state('end_pressure')} + (1.0 - {on}) * {e.p('a')}")

    def emit_dynamics(self, e):
        on, net_b = e.on("resistance"), e.net_of("b")
        if e.volumes.get(net_b):
            from ..errors import HydroError
            raise HydroError(f"net '{net_b}' is set by line '{self.name}': move its volume into the line")
        into_b = " + ".join(e.flows.get(net_b, ["0.0"]))
        q = e.local("q_line", f"{on} * ({e.p('a')} - {e.p('b')}) / max({e.th('resistance.coefficient')}, 1.0)")
        e.flow("a", f"(1.0 - {on}) * ({into_b}) - {q}")
        e.deriv("end_pressure", f"{on} * {e.beta(e.p('b'))} / (0.5 * {e.th('volume')}) * ({q} + {into_b})")
        e.record("flow", q, "flow")


@register
class Orifice(Component):
    type = "orifice"
    doc = "Fixed turbulent orifice, Q = Cv·sqrt(Δp) (eq. 4); Cv, or a datasheet point (eq. 6)."
    ports = (Port("a", HYDRAULIC, "inlet (positive flow a→b)"), Port("b", HYDRAULIC, "outlet"))
    params = (Param("flow_coefficient", "flow_coefficient", None, "flow coefficient Cv (eq. 5-6)", 0, 1e-2),)
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    kernels = (orifice_flow,)
    assumptions = ("Turbulent orifice law Q = ξ·Cv·√Δp (eq. 4), made laminar below the fluid's laminar_pressure_drop.",)

    def emit(self, e):
        q = e.call(orifice_flow, e.p("a"), e.p("b"), e.th("flow_coefficient"), e.dp_t())
        e.flow("a", f"-{q}")
        e.flow("b", q)
        e.record("flow", q, "flow")
