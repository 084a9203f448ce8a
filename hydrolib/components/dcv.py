"""The pressure-compensated directional control valve (eq. 17-19, Fig. 6, Table 2)."""
from ..component import HYDRAULIC, SIGNAL, Component, Effect, Param, Port, Table, register, state
from ..regularize import pwl, signed_sqrt

EDGE_POINTS = 6  # points per opening table; shorter declarations are padded


def spool_acceleration(u, y, y_dot, omega, zeta):
    """y'' of the second-order spool (eq. 17), command u clipped to [-1, 1]."""
    u = min(1.0, max(-1.0, u))
    return omega * omega * (u - y) - 2.0 * zeta * omega * y_dot


def compensated_pressure(y, p_s, p_a, p_b, p0):
    """(p_comp, p_LS): load sensing by spool side (eq. 19) and the compensator (eq. 18).

    Case 2 of eq. 18 is read as p_comp = p_S (the printed p_S - p_LS is taken as a misprint).
    """
    p_ls = p_b if y > 0.0 else (p_a if y < 0.0 else 0.0)
    return p_ls + min(p0, max(p_s - p_ls, 0.0)), p_ls


def dcv_flows(y, p_s, p_t, p_a, p_b, p0, cv, cv_bt, dp_t, v, a_pa, a_pb, a_at, a_bt, n, db_on, db_extra):
    """Edge flows (Q_PA, Q_PB, Q_AT, Q_BT) [m^3/s] and p_comp; deadband widens both metering overlaps.

    The four opening tables of n points each start at offsets a_pa ... a_bt of v (regularize.pwl).
    """
    p_comp, p_ls = compensated_pressure(y, p_s, p_a, p_b, p0)
    shift = db_on * db_extra
    xi_pa = pwl(y + shift, v, a_pa, n)
    xi_pb = pwl(y - shift, v, a_pb, n)
    q_pa = xi_pa * cv * signed_sqrt(p_comp - p_a, dp_t)
    q_pb = xi_pb * cv * signed_sqrt(p_comp - p_b, dp_t)
    q_at = pwl(y, v, a_at, n) * cv * signed_sqrt(p_a - p_t, dp_t)
    q_bt = pwl(y, v, a_bt, n) * cv_bt * signed_sqrt(p_b - p_t, dp_t)
    return q_pa, q_pb, q_at, q_bt, p_comp


@register
class DirectionalValve(Component):
    type = "directional_valve"
    doc = "4/3 proportional valve with LS compensator and 2nd-order spool (eq. 17-19); u>0: P→B, A→T."
    ports = (
        Port("P", HYDRAULIC, "pressure port"), Port("T", HYDRAULIC, "tank port"),
        Port("A", HYDRAULIC, "work port A"), Port("B", HYDRAULIC, "work port B"),
        Port("command", SIGNAL, "normalised spool command u_ref in [-1, 1] (eq. 17)", role="in"),
    )
    params = (
        Param("bandwidth", "angular_frequency", 30.0, "spool bandwidth ω_v (eq. 17)", 0.1, 1e4),
        Param("damping", "dimensionless", 0.8, "spool damping ratio ζ (eq. 17)", 0.01, 10),
        Param("flow_coefficient", "flow_coefficient", None, "Cv of edges PA, PB, AT (eq. 4-6)", 0, 1e-2, "sizing"),
        Param("flow_coefficient_bt", "flow_coefficient", None, "Cv of the return edge B→T, Cv_BT (section 5)",
              0, 1e-2, "sizing"),
        Param("compensator_pressure", "pressure", 7e5, "compensator pressure drop p_0 (eq. 18)", 0, 1e8),
    )
    datasheet = {"flow_coefficient": ("rated_flow", "compensator_pressure")}
    tables = tuple(Table(edge, EDGE_POINTS, "dimensionless", "dimensionless",
                         f"opening ξ_{edge} over spool position (Fig. 6)") for edge in ("PA", "PB", "AT", "BT"))
    states = (state("spool", "dimensionless", "spool position y (eq. 17)"),
              state("spool_velocity", "rate", "spool velocity dy/dt"))
    effects = (Effect("deadband", "metering-edge overlap larger than declared", (
        Param("extra_overlap", "dimensionless", 0.05, "added overlap of PA and PB, in spool travel", 0.0, 0.5),)),)
    kernels = (spool_acceleration, compensated_pressure, dcv_flows)

    def emit(self, e):
        y, y_dot = e.state("spool"), e.state("spool_velocity")
        u = e.sig_in("command")
        e.deriv("spool", y_dot)
        e.deriv("spool_velocity", e.call(spool_acceleration, u, y, y_dot, e.th("bandwidth"), e.th("damping")))
        tabs = [e.table(edge) for edge in ("PA", "PB", "AT", "BT")]  # one vector, one size, four offsets
        vector, size = tabs[0][0], tabs[0][2]
        q_pa, q_pb, q_at, q_bt, p_comp = e.call(
            dcv_flows, y, e.p("P"), e.p("T"), e.p("A"), e.p("B"), e.th("compensator_pressure"),
            e.th("flow_coefficient"), e.th("flow_coefficient_bt"), e.dp_t(), vector, *(t[1] for t in tabs), size,
            e.on("deadband"), e.th("deadband.extra_overlap"), n=5)
        e.flow("P", f"-({q_pa} + {q_pb})")
        e.flow("A", f"{q_pa} - {q_at}")
        e.flow("B", f"{q_pb} - {q_bt}")
        e.flow("T", f"{q_at} + {q_bt}")
        for name, v, qty in (("flow_pa", q_pa, "flow"), ("flow_pb", q_pb, "flow"), ("flow_at", q_at, "flow"),
                             ("flow_bt", q_bt, "flow"), ("compensated_pressure", p_comp, "pressure"),
                             ("command", u, "dimensionless")):
            e.record(name, v, qty)


def overlap_table(edge: str, overlap: float) -> tuple[list[float], list[float]]:
    """Linear edge opening with an overlap (metering) or underlap (negative), by the edge's side."""
    opens_positive = edge in ("PB", "AT")
    if opens_positive:
        return [overlap, 1.0], [0.0, 1.0]
    return [-1.0, -overlap], [1.0, 0.0]
