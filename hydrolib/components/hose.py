"""A hose or pipe with its wave dynamics: the line cut into segments, each with its share of the
oil's capacitance, its inertia and its laminar friction (the lumped transmission-line model,
e.g. Watton ch. 4; Hopsan's and Modelica's segmented lines are of this form).

Segment k of N carries a flow q_k [m³/s] between the pressures either side of it:
    I dq_k/dt = p_left − p_right − R q_k,    I = ρ (L/N) / A,    R = 128 ρ ν (L/N) / (π d⁴)
and each node between two segments holds V/N of oil, dp/dt = β_eff/(V/N) (q_in − q_out) (eq. 7);
the ends put V/(2N) into the nets at a and b. A wave runs at c = √(β/ρ); a line closed at b and
held at a rings first at c/(4L) (the quarter-wave organ pipe), which N segments approach as 1/N².
"""
from ..component import HYDRAULIC, Component, Param, Port, State, register
from ..expr import fn
from ..design_rules import laminar_line_drop
from ..rules import Result

SEGMENTS_MAX = 1000   # (chosen) a hose of 1000 segments is 2000 states: beyond, a different model


class _SegmentStates:
    """A line's states depend on its segments: N flows and the N − 1 pressures between them (read
    by the compiler from the instance; the class shows those of one segment)."""

    def __get__(self, comp, cls):
        n = 1 if comp is None else int(comp.values.get("segments", 1))
        flows = tuple(State(f"flow_{k}", "flow", f"flow through segment {k} (a→b)", 1e-9, 1e-3) for k in range(n))
        where = (lambda k: "") if comp is None or "length" not in comp.values else \
            (lambda k: f", {k * comp.values['length'] / n:.3g} m from a")
        nodes = tuple(State(f"p_{k}", "pressure", f"pressure between segments {k - 1} and {k}{where(k)}", 10.0, 1e6)
                      for k in range(1, n))
        return flows + nodes


@register
class TransmissionLine(Component):
    type = "transmission_line"
    doc = "Hose or pipe a→b with its wave dynamics: N segments of capacitance, fluid inertia and laminar friction."
    ports = (Port("a", HYDRAULIC, "one end"), Port("b", HYDRAULIC, "the other end"))
    params = (
        Param("length", "length", None, "length L", 1e-3, 1e4, "sizing"),
        Param("inner_diameter", "length", None, "inner diameter d", 1e-4, 1.0, "sizing"),
        Param("segments", "dimensionless", 1, f"segments N (1 ... {SEGMENTS_MAX}: about 10 per shortest wave to "
              "resolve; read when the circuit compiles)", 1, SEGMENTS_MAX, fit=False, structural=True),
        Param("kinematic_viscosity", "kinematic_viscosity", 46e-6, "ν of the oil in the line (chosen: ISO VG 46 "
              "at 40 °C) for the laminar friction", 0.0, 1e-2, fit=False),
        Param("initial_pressure", "pressure", 0.0, "pressure along the line at t = 0", -1e5, 1e9, "initial"),
    )
    states = _SegmentStates()

    def sizing_rules(self):
        return [self._line_drop]

    def _line_drop(self, ctx):
        """Its laminar drop at the pump's flow: what it takes of a load-sensing pump's margin."""
        v, rho = self.values, ctx.spec.fluid.values["density"]
        dp = laminar_line_drop(ctx.fact("pump_flow"), v["length"], v["inner_diameter"], rho, v["kinematic_viscosity"])
        ctx.add(self, "line_drop", Result(dp, "pressure", "128 ρ ν L Q / (π d⁴)", None, None,
                                          "laminar drop at the pump's flow"), 17)
        ctx.provide(self, "line_drop", dp)

    def validate(self):
        n = self.values.get("segments")
        if n is not None and n == n and n != int(n):
            return [("segments", f"segments is a whole number of segments, got {n:g}")]
        return []

    def initial(self, value):
        return {s.name: (value("initial_pressure") if s.quantity == "pressure" else 0.0) for s in self.states}

    def symbol(self, pen):
        pen.box(0.6, 1.0)                                       # a line with its segments marked
        pen.line([(-0.05, -0.5), (-0.05, 0.5)])
        pen.line([(0.05, -0.5), (0.05, 0.5)])
        for y in (-0.25, 0.0, 0.25):
            pen.line([(-0.12, y), (0.12, y)], width=0.8)
        pen.port("a", "bottom", 0.0)
        pen.port("b", "top", 0.0)

    def emit(self, e):
        n = int(self.values["segments"])
        area = e.local("area", 0.7853981633974483 * e.th("inner_diameter") * e.th("inner_diameter"))
        dl = e.local("dl", e.th("length") / float(n))
        rho = e.fluid("density")
        inertance = e.local("inertance", rho * dl / area)
        # Hagen-Poiseuille, R = 128 μ dl / (π d⁴) = 8π ρ ν dl / A²
        friction = e.local("friction", 25.132741228718345 * rho * e.th("kinematic_viscosity") * dl / (area * area))
        node = e.local("node_volume", area * dl)
        e.volume("a", 0.5 * node)
        e.volume("b", 0.5 * node)
        pressures = [e.p("a"), *(e.state(f"p_{k}") for k in range(1, n)), e.p("b")]
        for k in range(n):
            q = e.state(f"flow_{k}")
            e.deriv(f"flow_{k}", (pressures[k] - pressures[k + 1] - friction * q) / inertance)
        for k in range(1, n):
            p = pressures[k]
            e.deriv(f"p_{k}", e.beta(p) / node * (e.state(f"flow_{k - 1}") - e.state(f"flow_{k}")))
        e.flow("a", -e.state("flow_0"))
        e.flow("b", e.state(f"flow_{n - 1}"))
        e.record("flow_a", e.state("flow_0"), "flow")
        e.record("flow_b", e.state(f"flow_{n - 1}"), "flow")
