"""Pressure relief and storage: the direct-acting relief valve and the gas-charged accumulator."""
from ..component import HYDRAULIC, Component, Param, Port, register
from ..regularize import clip01
from .valves import check_valve_flow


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

    def emit(self, e):
        q = e.call(check_valve_flow, e.p("P"), e.p("T"), e.th("crack_pressure"), e.th("spring_stiffness"),
                   e.th("flow_coefficient"), e.dp_t())
        e.flow("P", f"-{q}")
        e.flow("T", q)
        e.record("flow", q, "flow")


@register
class Accumulator(Component):
    """A gas-charged (bladder or piston) accumulator on one net: its compliance adds to the net's
    as an equivalent oil volume β·dV_oil/dp, so dp/dt = ΣQ / (ΣV/β + dV_oil/dp) (eq. 7)."""
    type = "accumulator"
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

    def emit(self, e):
        compliance, v_oil = e.call(accumulator_compliance, e.p("a"), e.th("gas_volume"),
                                   e.th("precharge_pressure"), e.th("polytropic_exponent"), e.th("edge_width"), n=2)
        e.volume("a", f"{e.th('port_volume')} + {e.fluid('bulk_modulus')} * {compliance}")
        e.record("oil_volume", v_oil, "volume")
