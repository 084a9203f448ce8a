"""The 4/3 proportional directional valve with ISO port names and a selectable centre."""
from ..component import HYDRAULIC, SIGNAL, Component, Param, Port, register, state
from ..regularize import clip01, signed_sqrt
from .dcv import spool_acceleration

CENTRES = ("closed", "open", "tandem", "float")   # ISO 1219 centre positions
# which centre passages are open: (P→T, A→T, B→T)
CENTRE_PATHS = {"closed": (0.0, 0.0, 0.0), "open": (1.0, 1.0, 1.0), "tandem": (1.0, 0.0, 0.0), "float": (0.0, 1.0, 1.0)}


def valve43_flows(y, p_p, p_t, p_a, p_b, cv, overlap, cv_c, c_pt, c_at, c_bt, comp_on, p0, dp_t):
    """(Q_PA, Q_PB, Q_AT, Q_BT, Q_PT) [m³/s] of a 4/3 valve at spool y ∈ [-1, 1]; u > 0 opens P→A
    and B→T (ISO). Metering edges open linearly past the overlap; the centre passages (c_* = 1 where
    the centre type has them) close as the spool leaves the centre. With the compensator the inlet
    edge sees at most p0 (it holds p0 across the metering edge whatever the load, eq. 18)."""
    o = overlap
    xi_pos = clip01((y - o) / (1.0 - o))
    xi_neg = clip01((-y - o) / (1.0 - o))
    c = clip01(1.0 - abs(y) / max(o, 1e-6))
    dp_pa, dp_pb = p_p - p_a, p_p - p_b
    if comp_on > 0.5:
        dp_pa, dp_pb = min(dp_pa, p0), min(dp_pb, p0)
    q_pa = xi_pos * cv * signed_sqrt(dp_pa, dp_t)
    q_bt = (xi_pos * cv + c * c_bt * cv_c) * signed_sqrt(p_b - p_t, dp_t)
    q_pb = xi_neg * cv * signed_sqrt(dp_pb, dp_t)
    q_at = (xi_neg * cv + c * c_at * cv_c) * signed_sqrt(p_a - p_t, dp_t)
    q_pt = c * c_pt * cv_c * signed_sqrt(p_p - p_t, dp_t)
    return q_pa, q_pb, q_at, q_bt, q_pt


@register
class Valve43(Component):
    type = "valve_4_3"
    doc = "4/3 proportional valve, ISO ports P T A B (u > 0: P→A, B→T), centre closed/open/tandem/float."
    ports = (
        Port("P", HYDRAULIC, "pressure port"), Port("T", HYDRAULIC, "tank port"),
        Port("A", HYDRAULIC, "work port A"), Port("B", HYDRAULIC, "work port B"),
        Port("command", SIGNAL, "normalised spool command u in [-1, 1]", role="in",
             quantity="dimensionless"),
    )
    params = (
        Param("flow_coefficient", "flow_coefficient", None, "Cv of each metering edge fully open (eq. 4-6)", 0, 1e-2,
              "sizing"),
        Param("overlap", "dimensionless", 0.05, "overlap of the metering edges, in spool travel", 1e-4, 0.5),
        Param("centre_flow_coefficient", "flow_coefficient", 0.0, "Cv of the centre passages (open, tandem, float)",
              0, 1e-2),
        Param("compensator_pressure", "pressure", 7e5, "p0 held across the inlet edge when compensated", 0, 1e8),
        Param("bandwidth", "angular_frequency", 50.0, "spool bandwidth ω_v (eq. 17)", 0.1, 1e4),
        Param("damping", "dimensionless", 0.8, "spool damping ζ (eq. 17)", 0.01, 10),
    )
    choices = {"centre": CENTRES, "compensator": ("none", "inlet")}
    datasheet = {"flow_coefficient": ("rated_flow", "rated_pressure_drop")}
    states = (state("spool", "dimensionless", "spool position y (eq. 17)"),
              state("spool_velocity", "rate", "spool velocity dy/dt"))
    kernels = (spool_acceleration, valve43_flows)
    figure_signals = (("spool", "spool y", "openings"),)

    def validate(self):
        if self.choice.get("centre", "closed") != "closed" and not self.values.get("centre_flow_coefficient"):
            return [("centre_flow_coefficient", f"a {self.choice['centre']} centre needs its passages' Cv")]
        return []

    def symbol(self, pen):
        for i in (-1, 0, 1):                                    # 4/3: three envelopes, the centre as chosen
            pen.rect(-0.15 + 0.3 * i - 0.15, -0.25, 0.3, 0.5)
        pen.arrow((-0.38, -0.18), (-0.22, 0.18))
        pen.arrow((-0.22, -0.18), (-0.38, 0.18))
        pen.line([(0.22, -0.18), (0.38, 0.18)])
        pen.line([(0.38, -0.18), (0.22, 0.18)])
        pen.text(0, 0, {"closed": "⊥", "open": "×", "tandem": "=", "float": "∥"}.get(self.choice.get("centre"), ""), size=7)

    def emit(self, e):
        y, y_dot = e.state("spool"), e.state("spool_velocity")
        e.deriv("spool", y_dot)
        e.deriv("spool_velocity", e.call(spool_acceleration, e.sig_in("command"), y, y_dot, e.th("bandwidth"),
                                         e.th("damping")))
        paths = CENTRE_PATHS[self.choice["centre"]]
        comp = 1.0 if self.choice["compensator"] == "inlet" else 0.0
        q_pa, q_pb, q_at, q_bt, q_pt = e.call(
            valve43_flows, y, e.p("P"), e.p("T"), e.p("A"), e.p("B"), e.th("flow_coefficient"), e.th("overlap"),
            e.th("centre_flow_coefficient"), *(f"{x:.1f}" for x in paths), f"{comp:.1f}", e.th("compensator_pressure"),
            e.dp_t(), n=5)
        e.flow("P", f"-({q_pa} + {q_pb} + {q_pt})")
        e.flow("A", f"{q_pa} - {q_at}")
        e.flow("B", f"{q_pb} - {q_bt}")
        e.flow("T", f"{q_at} + {q_bt} + {q_pt}")
        for name, q in (("flow_pa", q_pa), ("flow_pb", q_pb), ("flow_at", q_at), ("flow_bt", q_bt), ("flow_pt", q_pt)):
            e.record(name, q, "flow")
