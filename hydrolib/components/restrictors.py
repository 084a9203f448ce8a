"""Capacitance and resistance: the volume of eq. 7, a line between two nets, the orifice of eq. 4-6,
and the pressure-compensated flow-control valve."""
import math

from ..component import HYDRAULIC, SIGNAL, Component, Effect, Param, Port, register, state
from ..expr import fn
from ..smooth_laws import clip01, signed_sqrt
from ..errors import HydroError


def orifice_flow(p_a, p_b, cv, dp_t):
    """Q [m^3/s] from a to b through a fixed orifice (eq. 4 with ξ = 1)."""
    return cv * signed_sqrt(p_a - p_b, dp_t)


@register
class Volume(Component):
    type = "volume"
    doc = "Oil volume of a line or block; gives its net a pressure state (eq. 7)."
    ports = (Port("a", HYDRAULIC, "the net this volume belongs to"),)
    params = (Param("volume", "volume", None, "volume V (eq. 7)", 1e-9, 10.0),)

    def symbol(self, pen):
        pen.box(0.6, 0.6)                                       # a volume on its line: a plugged line stub
        pen.line([(0, -0.3), (0, 0.12)], width=1.6)
        pen.line([(-0.1, 0.12), (0.1, 0.12)], width=2.2)
        pen.text(0.0, 0.22, "V", size=5)
        pen.port("a", "bottom", 0.0)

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

    def symbol(self, pen):
        pen.box(0.6, 0.8)                                       # a line with its volume: two ticks on it
        pen.line([(0, -0.4), (0, 0.4)], width=1.6)
        for y in (-0.1, 0.1):
            pen.line([(-0.1, y), (0.1, y)], width=0.8)
        pen.port("a", "bottom", 0.0)
        pen.port("b", "top", 0.0)

    def emit(self, e):
        on = e.on("resistance")
        e.volume("a", e.th("volume") * (1.0 - 0.5 * on))
        e.set_pressure("b", on * e.state("end_pressure") + (1.0 - on) * e.p("a"))

    def emit_dynamics(self, e):
        on, net_b = e.on("resistance"), e.net_of("b")
        if e.volumes.get(net_b):
            raise HydroError(f"net '{net_b}' is set by line '{self.name}': move its volume into the line")
        into_b = e.inflow("b")
        q = e.local("q_line", on * (e.p("a") - e.p("b")) / fn.max(e.th("resistance.coefficient"), 1.0))
        e.flow("a", (1.0 - on) * into_b - q)
        e.deriv("end_pressure", on * e.beta(e.p("b")) / (0.5 * e.th("volume")) * (q + into_b))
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

    def symbol(self, pen):
        pen.box(0.6, 0.8)                                       # a fixed restriction: two arcs on the line
        t = [i / 20 - 0.15 for i in range(7)]
        pen.line([(-0.04 - 2 * ti * ti, ti) for ti in t])
        pen.line([(0.04 + 2 * ti * ti, ti) for ti in t])
        pen.line([(0, -0.4), (0, -0.15)])
        pen.line([(0, 0.15), (0, 0.4)])
        pen.port("a", "bottom", 0.0)
        pen.port("b", "top", 0.0)

    def emit(self, e):
        q = e.call(orifice_flow, e.p("a"), e.p("b"), e.th("flow_coefficient"), e.dp_t())
        e.flow("a", -q)
        e.flow("b", q)
        e.record("flow", q, "flow")


def flow_control_flow(p_in, p_out, setting, q_set, dp_c, dp_t):
    """Q in→out [m³/s] of a 2-way pressure-compensated flow-control valve.

    The metering orifice is sized so that Q_set passes at the compensator's Δp_c; the compensator
    (a spring-loaded spool in series) throttles whatever pressure drop is above Δp_c, so from
    Δp_c on the flow is the setting whatever the load: Q = x Q_set sqrt(min(Δp, Δp_c)/Δp_c). Below
    Δp_c the compensator is wide open and the valve is the orifice alone; reverse flow meets the
    orifice uncompensated (no bypass check valve).
    """
    dp = p_in - p_out
    cv = q_set / math.sqrt(dp_c)
    return clip01(setting) * cv * signed_sqrt(min(dp, dp_c), dp_t)


@register
class FlowControlValve(Component):
    type = "flow_control_valve"
    doc = "2-way pressure-compensated flow-control valve: Q_set in→out whatever the load, from Δp_c on."
    ports = (Port("inlet", HYDRAULIC, "inlet"), Port("outlet", HYDRAULIC, "outlet"),
             Port("command", SIGNAL, "setting fraction in [0, 1] (optional; else 1)", role="in", optional=True,
                  quantity="dimensionless"))
    params = (
        Param("flow_setting", "flow", None, "the flow it holds, Q_set (at a full command)", 0, 10.0, "sizing"),
        Param("compensator_pressure", "pressure", 5e5, "Δp_c the compensator holds across the metering orifice "
              "(chosen: 5 bar, a typical spring)", 1e3, 1e8),
    )
    kernels = (flow_control_flow,)
    assumptions = ("A flow-control valve's compensator settles at once (no spool dynamics, no flow jump at start).",)

    def symbol(self, pen):
        t = [i / 10 - 0.25 for i in range(6)]                  # an adjustable restriction, compensated
        pen.line([(-0.08 + 2 * ti * ti, ti) for ti in t])
        pen.line([(0.08 - 2 * ti * ti, ti) for ti in t])
        pen.arrow((-0.3, -0.3), (0.3, 0.3))
        pen.rect(-0.42, -0.32, 0.84, 0.64)

    def emit(self, e):
        q = e.call(flow_control_flow, e.p("inlet"), e.p("outlet"), e.sig_in("command") or 1.0,
                   e.th("flow_setting"), e.th("compensator_pressure"), e.dp_t())
        e.flow("inlet", -q)
        e.flow("outlet", q)
        e.record("flow", q, "flow")
