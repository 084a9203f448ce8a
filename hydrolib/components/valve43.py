"""The 4/3 proportional directional valve with ISO port names and a selectable centre."""
from ..component import HYDRAULIC, SIGNAL, Component, Param, Port, register, state
from ..regularize import clip01, signed_sqrt
from .dcv import spool_acceleration

CENTRES = ("closed", "open", "tandem", "float")   # ISO 1219 centre positions
# which centre passages are open: (P→T, A→T, B→T)
CENTRE_PATHS = {"closed": (0.0, 0.0, 0.0), "open": (1.0, 1.0, 1.0), "tandem": (1.0, 0.0, 0.0), "float": (0.0, 1.0, 1.0)}


def valve43_flows(y, p_p, p_t, p_a, p_b, cv, overlap, cv_c, c_pt, c_at, c_bt, comp_on, p0, dp_t, p_ls):
    """(Q_PA, Q_PB, Q_AT, Q_BT, Q_PT) [m³/s] of a 4/3 valve at spool y ∈ [-1, 1]; u > 0 opens P→A
    and B→T (ISO). Metering edges open linearly past the overlap; the centre passages (c_* = 1 where
    the centre type has them) close as the spool leaves the centre. comp_on 1, the compensator
    before the edge: the inlet edge sees at most p0 (it holds p0 across it whatever the load, eq.
    18). comp_on 2, flow sharing (LUDV): the compensator after the edge holds the edge's outlet at
    the highest load pressure p_ls, so every section's inlet edge sees one Δp = p_P − p_ls, and
    when the pump cannot keep its margin that Δp falls for all alike: the flows share in the
    proportion of the openings. It is a check as well: no flow back from the load."""
    o = overlap
    xi_pos = clip01((y - o) / (1.0 - o))
    xi_neg = clip01((-y - o) / (1.0 - o))
    c = clip01(1.0 - abs(y) / max(o, 1e-6))
    dp_pa, dp_pb = p_p - p_a, p_p - p_b
    if comp_on > 1.5:
        dp_pa, dp_pb = max(p_p - max(p_a, p_ls), 0.0), max(p_p - max(p_b, p_ls), 0.0)
    elif comp_on > 0.5:
        dp_pa, dp_pb = min(dp_pa, p0), min(dp_pb, p0)
    q_pa = xi_pos * cv * signed_sqrt(dp_pa, dp_t)
    q_bt = (xi_pos * cv + c * c_bt * cv_c) * signed_sqrt(p_b - p_t, dp_t)
    q_pb = xi_neg * cv * signed_sqrt(dp_pb, dp_t)
    q_at = (xi_neg * cv + c * c_at * cv_c) * signed_sqrt(p_a - p_t, dp_t)
    q_pt = c * c_pt * cv_c * signed_sqrt(p_p - p_t, dp_t)
    return q_pa, q_pb, q_at, q_bt, q_pt


def load_sense_flow(y, overlap, p_a, p_b, p_ls, cv_s, dp_t):
    """Flow [m³/s] a flow-sharing section feeds its LS line: from between its inlet edge and its
    compensator, where the pressure is the fed work port's if that is above p_ls, through a check
    (so the LS line carries the highest load of the open sections, the way a shuttle chain does)."""
    xi_pos = clip01((y - overlap) / (1.0 - overlap))
    xi_neg = clip01((-y - overlap) / (1.0 - overlap))
    return cv_s * (xi_pos * signed_sqrt(max(p_a - p_ls, 0.0), dp_t) + xi_neg * signed_sqrt(max(p_b - p_ls, 0.0), dp_t))


@register
class Valve43(Component):
    type = "valve_4_3"
    doc = "4/3 proportional valve, ISO ports P T A B (u > 0: P→A, B→T), centre closed/open/tandem/float."
    ports = (
        Port("P", HYDRAULIC, "pressure port"), Port("T", HYDRAULIC, "tank port"),
        Port("A", HYDRAULIC, "work port A"), Port("B", HYDRAULIC, "work port B"),
        Port("command", SIGNAL, "normalised spool command u in [-1, 1]", role="in",
             quantity="dimensionless"),
        Port("LS", HYDRAULIC, "load-sense line of a flow-sharing block (compensator flow_sharing)", optional=True),
    )
    params = (
        Param("flow_coefficient", "flow_coefficient", None, "Cv of each metering edge fully open (eq. 4-6)", 0, 1e-2,
              "sizing"),
        Param("overlap", "dimensionless", 0.05, "overlap of the metering edges, in spool travel", 1e-4, 0.5),
        Param("centre_flow_coefficient", "flow_coefficient", 0.0, "Cv of the centre passages (open, tandem, float)",
              0, 1e-2),
        Param("compensator_pressure", "pressure", 7e5, "p0 held across the inlet edge when compensated", 0, 1e8),
        Param("sense_flow_coefficient", "flow_coefficient", 3e-8, "Cv of the passage from a flow-sharing "
              "section to its LS line (chosen: 0.5 l/min at 1 bar, against an LS bleed of about 0.5 l/min at "
              "200 bar the LS line sits about 1 bar under the highest load)", 0, 1e-4),
        Param("bandwidth", "angular_frequency", 50.0, "spool bandwidth ω_v (eq. 17)", 0.1, 1e4),
        Param("damping", "dimensionless", 0.8, "spool damping ζ (eq. 17)", 0.01, 10),
    )
    choices = {"centre": CENTRES, "compensator": ("none", "inlet", "flow_sharing")}
    COMPENSATORS = {"none": 0.0, "inlet": 1.0, "flow_sharing": 2.0}   # valve43_flows' comp_on
    datasheet = {"flow_coefficient": ("rated_flow", "rated_pressure_drop")}
    states = (state("spool", "dimensionless", "spool position y (eq. 17)"),
              state("spool_velocity", "rate", "spool velocity dy/dt"))
    kernels = (spool_acceleration, valve43_flows, load_sense_flow)
    figure_signals = (("spool", "spool y", "openings"),)

    def required_ports(self):
        if self.choice.get("compensator") == "flow_sharing":
            return {"LS": "compensator 'flow_sharing' holds its edges' outlets at the LS line's pressure"}
        return {}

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
        comp = self.COMPENSATORS[self.choice["compensator"]]
        p_ls = e.p("LS") if e.connected("LS") else "0.0"
        q_pa, q_pb, q_at, q_bt, q_pt = e.call(
            valve43_flows, y, e.p("P"), e.p("T"), e.p("A"), e.p("B"), e.th("flow_coefficient"), e.th("overlap"),
            e.th("centre_flow_coefficient"), *(f"{x:.1f}" for x in paths), f"{comp:.1f}", e.th("compensator_pressure"),
            e.dp_t(), p_ls, n=5)
        e.flow("P", f"-({q_pa} + {q_pb} + {q_pt})")
        e.flow("A", f"{q_pa} - {q_at}")
        e.flow("B", f"{q_pb} - {q_bt}")
        e.flow("T", f"{q_at} + {q_bt} + {q_pt}")
        if comp == 2.0 and e.connected("LS"):   # its share of the LS signal, drawn from P
            q_ls = e.call(load_sense_flow, y, e.th("overlap"), e.p("A"), e.p("B"), p_ls,
                          e.th("sense_flow_coefficient"), e.dp_t())
            e.flow("P", f"-{q_ls}")
            e.flow("LS", q_ls)
            e.record("flow_ls", q_ls, "flow")
        for name, q in (("flow_pa", q_pa), ("flow_pb", q_pb), ("flow_at", q_at), ("flow_bt", q_bt), ("flow_pt", q_pt)):
            e.record(name, q, "flow")
