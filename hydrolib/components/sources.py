"""Boundaries: supply and tank (fixed pressure), and pressure and flow sources a signal may drive."""
from ..component import HYDRAULIC, SIGNAL, Component, Param, Port, register


@register
class Supply(Component):
    type = "supply"
    energy_role = "source"
    doc = "Constant-pressure supply, the HPU ring line (p_S)."
    ports = (Port("p", HYDRAULIC, "supply port, pressure set", role="pressure"),)
    params = (Param("pressure", "pressure", 210e5, "supply pressure p_S (section 2)", 0, 1e9),)

    schematic_source = True

    def symbol(self, pen):
        pen.circle(0, -0.02, 0.25)                              # a pressure supply: a source, the triangle out
        pen.poly([(-0.11, 0.1), (0.11, 0.1), (0, 0.23)], fill=True)
        pen.line([(0, 0.23), (0, 0.35)])
        pen.port("p", "top", 0.0)

    def emit(self, e):
        e.set_pressure("p", e.th("pressure"))


@register
class Tank(Component):
    type = "tank"
    energy_role = "boundary"
    doc = "Reservoir, the return pressure p_R."
    ports = (Port("t", HYDRAULIC, "tank port, pressure set", role="pressure"),)
    params = (Param("pressure", "pressure", 0.0, "return pressure p_R (section 2)", -1e5, 1e8),)

    def symbol(self, pen):
        pen.line([(-0.35, 0.15), (-0.35, -0.25), (0.35, -0.25), (0.35, 0.15)])   # an open tank, the line into it
        pen.line([(0, 0.35), (0, -0.15)])
        pen.port("t", "top", 0.0)

    def emit(self, e):
        e.set_pressure("t", e.th("pressure"))


@register
class PressureSource(Component):
    type = "pressure_source"
    energy_role = "source"
    doc = "A net held at a pressure: constant, or the value of a signal (e.g. a measured column)."
    ports = (Port("out", HYDRAULIC, "port held at the pressure", role="pressure"),
             Port("value", SIGNAL, "pressure [Pa] (optional)", role="in", optional=True, quantity="pressure"))
    params = (Param("pressure", "pressure", 0.0, "pressure when no signal drives it", -1e5, 1e9),)

    schematic_source = True

    def symbol(self, pen):
        pen.circle(0, -0.02, 0.25)
        pen.text(0, -0.02, "p")
        pen.line([(0, 0.23), (0, 0.35)])
        pen.port("out", "top", 0.0)

    def emit(self, e):
        e.set_pressure("out", e.sig_in("value") or e.th("pressure"))


@register
class FlowSource(Component):
    type = "flow_source"
    energy_role = "source"
    doc = "An ideal flow source into a net: constant, or the value of a signal."
    ports = (Port("out", HYDRAULIC, "port the flow enters"),
             Port("value", SIGNAL, "flow [m^3/s] (optional)", role="in", optional=True, quantity="flow"))
    params = (Param("flow", "flow", 0.0, "flow when no signal drives it", -1.0, 1.0),)

    schematic_source = True

    def symbol(self, pen):
        pen.circle(0, -0.02, 0.25)
        pen.text(0, -0.04, "Q")
        pen.poly([(-0.08, 0.13), (0.08, 0.13), (0, 0.23)], fill=True)
        pen.line([(0, 0.23), (0, 0.35)])
        pen.port("out", "top", 0.0)

    def emit(self, e):
        q = e.local("q", e.sig_in("value") or e.th("flow"))
        e.flow("out", q)
        e.record("flow", q, "flow")
