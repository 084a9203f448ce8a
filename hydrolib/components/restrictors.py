"""Capacitance and resistance: the volume of eq. 7 and the orifice of eq. 4-6."""
from ..component import HYDRAULIC, Component, Param, Port, register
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
class Orifice(Component):
    type = "orifice"
    doc = "Fixed turbulent orifice, Q = Cv·sqrt(Δp) (eq. 4); Cv, or a datasheet point (eq. 6)."
    ports = (Port("a", HYDRAULIC, "inlet (positive flow a→b)"), Port("b", HYDRAULIC, "outlet"))
    params = (Param("flow_coefficient", "flow_coefficient", None, "flow coefficient Cv (eq. 5-6)", 0, 1e-2),)
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    kernels = (orifice_flow,)

    def emit(self, e):
        q = e.call(orifice_flow, e.p("a"), e.p("b"), e.th("flow_coefficient"), e.dp_t())
        e.flow("a", f"-{q}")
        e.flow("b", q)
        e.record("flow", q, "flow")
