"""The pressure-compensated directional control valve (eq. 17-19, Fig. 6, Table 2)."""
import numpy as np

from ..component import HYDRAULIC, SIGNAL, Component, Effect, Param, Port, Table, register, state
from ..regularize import pwl, signed_sqrt
from ..design_rules import flow_coefficient, next_rated
from ..rules import Result
from ..units import to_si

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


def edge_start(v, a, n, positive):
    """Spool position y0 where an edge table starts to open: the last zero before its rise (an edge
    opening for y > 0) or the first zero after its fall (y < 0); ±1 if it is never shut."""
    y0 = -1.0 if positive > 0.5 else 1.0
    for i in range(n):
        if v[a + n + i] <= 0.0:
            if positive > 0.5:
                y0 = max(y0, v[a + i])
            else:
                y0 = min(y0, v[a + i])
    return y0


def delayed_edge(y, v, a, n, positive, extra):
    """Opening of an edge whose overlap is `extra` larger than its table's (a deadband).

    The spool travels `extra` further before the edge opens, and still opens it fully at full
    stroke: y is mapped affinely so that y0 + extra -> y0 and ±1 -> ±1 (extra = 0: unchanged).
    """
    s = 1.0 if positive > 0.5 else -1.0
    z, z0 = s * y, s * edge_start(v, a, n, positive)
    z_eff = z0 + (z - z0 - extra) * (1.0 - z0) / max(1.0 - z0 - extra, 1e-6)
    return pwl(s * z_eff, v, a, n)


def edge_openings(y, v, a_pa, a_pb, a_at, a_bt, n, db_on, db_extra):
    """(ξ_PA, ξ_PB, ξ_AT, ξ_BT) at spool position y; a deadband delays all four edges.

    The four opening tables of n points each start at offsets a_pa ... a_bt of v (regularize.pwl).
    PB and AT open for y > 0, PA and BT for y < 0. A larger overlap is a property of the spool, so
    it delays the return edges as well as the metering edges.
    """
    if db_on > 0.5:
        return (delayed_edge(y, v, a_pa, n, 0.0, db_extra), delayed_edge(y, v, a_pb, n, 1.0, db_extra),
                delayed_edge(y, v, a_at, n, 1.0, db_extra), delayed_edge(y, v, a_bt, n, 0.0, db_extra))
    return pwl(y, v, a_pa, n), pwl(y, v, a_pb, n), pwl(y, v, a_at, n), pwl(y, v, a_bt, n)


def dcv_flows(y, p_s, p_t, p_a, p_b, p0, cv, cv_bt, dp_t, v, a_pa, a_pb, a_at, a_bt, n, db_on, db_extra):
    """Edge flows (Q_PA, Q_PB, Q_AT, Q_BT) [m^3/s] and p_comp (edge_openings for the tables)."""
    p_comp, p_ls = compensated_pressure(y, p_s, p_a, p_b, p0)
    xi_pa, xi_pb, xi_at, xi_bt = edge_openings(y, v, a_pa, a_pb, a_at, a_bt, n, db_on, db_extra)
    q_pa = xi_pa * cv * signed_sqrt(p_comp - p_a, dp_t)
    q_pb = xi_pb * cv * signed_sqrt(p_comp - p_b, dp_t)
    q_at = xi_at * cv * signed_sqrt(p_a - p_t, dp_t)
    q_bt = xi_bt * cv_bt * signed_sqrt(p_b - p_t, dp_t)
    return q_pa, q_pb, q_at, q_bt, p_comp


EDGES = ("PA", "PB", "AT", "BT")
# edge_terms: each coefficient a flow [m³/s] at the scale Δp = 100 bar across its edge; three shapes
# of the edge's own opening ξ and pressure drop, for each of the four edges (shape by shape)
EDGE_TERMS = tuple((f"{shape}_{edge.lower()}", doc.format(e=edge)) for shape, doc in (
    ("gain", "c·ξ·√(Δp/100 bar): more flow through edge {e} than its Cv gives (less if negative)"),
    ("notch", "c·4ξ(1 − ξ)·√(Δp/100 bar): edge {e} passes more part-open (a metering notch), or less"),
    ("leak", "c·(1 − ξ)·Δp/100 bar: a laminar leak past the closed land of edge {e}"),
) for edge in EDGES)


def edge_term(xi, dp, dp_t, c, k):
    """One edge's three shapes, each odd in Δp (down the drop): gain c[k], notch c[k + 4], leak
    c[k + 8]. The two roots are the edge's own orifice law (its laminar region below Δp_t), at the
    100 bar scale, since they change how much that orifice passes."""
    r = signed_sqrt(dp, dp_t) / 3162.2776601683795    # √(100 bar)
    return c[k] * xi * r + c[k + 4] * 4.0 * xi * (1.0 - xi) * r + c[k + 8] * (1.0 - xi) * (dp / 1e7)


def dcv_edge_terms(y, p_s, p_t, p_a, p_b, p0, dp_t, v, a_pa, a_pb, a_at, a_bt, n, db_on, db_extra, c, k):
    """The edge_terms effect: extra flows (PA, PB, AT, BT) [m³/s] along each edge's flow, from
    c[k:k+12] in EDGE_TERMS order."""
    p_comp, p_ls = compensated_pressure(y, p_s, p_a, p_b, p0)
    xi_pa, xi_pb, xi_at, xi_bt = edge_openings(y, v, a_pa, a_pb, a_at, a_bt, n, db_on, db_extra)
    return (edge_term(xi_pa, p_comp - p_a, dp_t, c, k), edge_term(xi_pb, p_comp - p_b, dp_t, c, k + 1),
            edge_term(xi_at, p_a - p_t, dp_t, c, k + 2), edge_term(xi_bt, p_b - p_t, dp_t, c, k + 3))


@register
class DirectionalValve(Component):
    type = "directional_valve"
    doc = "4/3 proportional valve with LS compensator and 2nd-order spool (eq. 17-19); u>0: P→B, A→T."
    ports = (
        Port("P", HYDRAULIC, "pressure port"), Port("T", HYDRAULIC, "tank port"),
        Port("A", HYDRAULIC, "work port A"), Port("B", HYDRAULIC, "work port B"),
        Port("command", SIGNAL, "normalised spool command u_ref in [-1, 1] (eq. 17)", role="in",
             quantity="dimensionless"),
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
        Param("extra_overlap", "dimensionless", 0.05, "added overlap of every edge (PA, PB, AT, BT), "
              "in spool travel; full stroke still opens fully", 0.0, 0.5),)),
        Effect("edge_terms", "flow outside the catalogue: a sparse sum of shapes of each edge's opening "
               "and pressure drop (calibration fits it when the catalogue runs out)",
               tuple(Param(n, "flow", 0.0, doc, -1.0, 1.0) for n, doc in EDGE_TERMS),
               reveal="step the spool to a few fixed openings and measure each edge's flow and pressure drop",
               candidate=False, sparse=True))
    kernels = (spool_acceleration, compensated_pressure, edge_start, delayed_edge, edge_openings, dcv_flows,
               edge_term, dcv_edge_terms)
    figure_signals = (("spool", "spool y", "openings"),)
    assumptions = ("Turbulent orifice law Q = ξ·Cv·√Δp (eq. 4), made laminar below the fluid's laminar_pressure_drop.",
                   "DCV spool as a 2nd-order system (eq. 17); the compensator holds p_0 across the metering "
                   "edge (eq. 18-19).")

    table_key = "edges"
    EDGES = ("PA", "PB", "AT", "BT")

    def read_tables(self, reader, body, path) -> None:
        """`edges:` PA, PB, AT, BT, each {overlap: x} (a linear opening past an overlap) or
        {points: [[spool, opening], ...]} (Fig. 6)."""
        if not isinstance(body, dict):
            reader.err(path, "expected edges PA, PB, AT, BT, each {overlap: x} or {points: [[y, xi], ...]}")
            return
        for edge in self.EDGES:
            if edge not in body:
                reader.err(path, f"missing edge '{edge}'")
                continue
            table = self._edge(reader, edge, body[edge], path + (edge,))
            if table:
                self.table_values[edge] = table
        for extra in set(body) - set(self.EDGES):
            reader.err(path + (extra,), f"unknown edge '{extra}' (edges are PA, PB, AT, BT)")

    @staticmethod
    def _edge(reader, edge, body, path):
        if isinstance(body, dict) and set(body) == {"overlap"}:
            try:
                o = to_si(body["overlap"], "dimensionless")
            except ValueError as exc:
                reader.err(path + ("overlap",), str(exc))
                return None
            return overlap_table(edge, o)
        if isinstance(body, dict) and set(body) == {"points"}:
            return reader.points(body["points"], path + ("points",), "dimensionless", "dimensionless", EDGE_POINTS)
        reader.err(path, "expected {overlap: x} or {points: [[spool, opening], ...]}")
        return None

    def symbol(self, pen):
        for i in (-1, 0, 1):                                    # 4/3: three envelopes, arrows in the outer two
            pen.rect(-0.15 + 0.3 * i - 0.15, -0.25, 0.3, 0.5)
        for dx, sgn in ((-0.3, 1), (0.3, -1)):
            pen.arrow((dx - 0.08 * sgn, -0.18), (dx + 0.08 * sgn, 0.18))
        pen.line([(-0.05, 0.1), (0.05, 0.1)], width=1)
        pen.line([(-0.05, -0.1), (0.05, -0.1)], width=1)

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
        if e.emits("edge_terms"):   # only a circuit that uses the sum carries its code
            extra = e.call(dcv_edge_terms, y, e.p("P"), e.p("T"), e.p("A"), e.p("B"), e.th("compensator_pressure"),
                           e.dp_t(), vector, *(t[1] for t in tabs), size, e.on("deadband"), e.th("deadband.extra_overlap"),
                           "th", e.index("edge_terms.gain_pa"), n=4)
            q_pa, q_pb, q_at, q_bt = (e.local(f"q_{edge.lower()}_terms", f"{q} + {e.on('edge_terms')} * {d}")
                                      for edge, q, d in zip(EDGES, (q_pa, q_pb, q_at, q_bt), extra))
            for edge, d in zip(EDGES, extra):
                e.record(f"terms_{edge.lower()}", f"{e.on('edge_terms')} * {d}", "flow")
        e.flow("P", f"-({q_pa} + {q_pb})")
        e.flow("A", f"{q_pa} - {q_at}")
        e.flow("B", f"{q_pb} - {q_bt}")
        e.flow("T", f"{q_at} + {q_bt}")
        for name, v, qty in (("flow_pa", q_pa, "flow"), ("flow_pb", q_pb, "flow"), ("flow_at", q_at, "flow"),
                             ("flow_bt", q_bt, "flow"), ("compensated_pressure", p_comp, "pressure"),
                             ("command", u, "dimensionless")):
            e.record(name, v, qty)

    # --- edge_terms: its scale, its curve and its limit, for the calibration's sparse stage --------
    def term_scale(self, effect) -> float:
        """edge_terms: a hundredth of a fully open edge's flow at 100 bar."""
        return 1e-2 * self.values["flow_coefficient"] * 1e7 ** 0.5

    def _edge_drops(self, sol) -> dict:
        """Each edge's pressure drop along its flow over a run (PA, PB from the compensated pressure)."""
        pc = sol[f"{self.name}.compensated_pressure"]
        pa, pb, pt = (self.port_pressure(sol, port) for port in ("A", "B", "T"))
        return {"PA": pc - pa, "PB": pc - pb, "AT": pa - pt, "BT": pb - pt}

    def term_curve(self, effect, value, sol):
        """edge_terms: each edge's extra flow at the spool positions the run visits, in l/min."""
        if effect != "edge_terms":
            return None
        y = sol[f"{self.name}.spool"]
        order = np.argsort(y)
        curves = {f"edge {edge}": sol[f"{self.name}.terms_{edge.lower()}"][order] * 6e4 for edge in EDGES
                  if np.any(sol[f"{self.name}.terms_{edge.lower()}"] != 0)}
        return None, y[order], curves, f"{self.name} spool position y [-]", "flow beyond the catalogue [l/min]", None

    def implausible(self, effect, value, sol) -> str:
        """edge_terms: an edge whose flow, with its terms, would run up its pressure drop (beyond
        1 bar) somewhere in the run."""
        if effect != "edge_terms":
            return ""
        for edge, dp in self._edge_drops(sol).items():
            q = sol[f"{self.name}.flow_{edge.lower()}"]
            wrong = (np.abs(dp) > 1e5) & (q * dp < -1e-9)
            if wrong.any():
                return f"edge {edge} would flow from low to high pressure at Δp = {dp[wrong][0] / 1e5:.3g} bar"
        return ""

    # --- sizing (section 4): rated flow (eq. 20), Cv (eq. 6), bandwidth (eq. 21) -------------------
    def sizing_rules(self):
        return [self._rated_flow, self._flow_coefficient, self._bandwidth]

    def _rated_flow(self, ctx):
        q = ctx.fact("required_flow")
        rated = next_rated(q, ctx.input("valve_sizes"))
        ctx.add(self, "valve_rated_flow", Result(rated or float("nan"), "flow", "eq. 20, next rated size", None,
                                                 rated is not None, "DCV rated flow from the catalogue"), 5)
        ctx.provide(self, "rated_flow", rated or q)

    def _flow_coefficient(self, ctx):
        cv = flow_coefficient(ctx.fact("rated_flow"), self.values["compensator_pressure"])
        ctx.add(self, "dcv_cv", Result(cv, "flow_coefficient", "eq. 6", self.values["flow_coefficient"], None,
                                       "DCV Cv at the rated flow and p_0"), 6)

    def _bandwidth(self, ctx):
        w = 3 * ctx.fact("natural_frequency_peak")
        ctx.add(self, "valve_bandwidth", Result(w, "angular_frequency", "eq. 21: ω_v ≥ 3 ω_sys", self.values["bandwidth"],
                                                None, "DCV bandwidth required by the servo rule", "min"), 15)
        ctx.figures.setdefault("natural_frequency", {})["bandwidth"] = self.values["bandwidth"]
        ctx.notes.append("eq. 21 (ω_v ≥ 3 ω_sys) is the servo-valve rule; as the paper says (section 4.1), for "
                         "cranes with compensated DCVs the valve is slower than the mechanics, so it fails by design.")


def overlap_table(edge: str, overlap: float) -> tuple[list[float], list[float]]:
    """Linear edge opening with an overlap (metering) or underlap (negative), by the edge's side."""
    opens_positive = edge in ("PB", "AT")
    if opens_positive:
        return [overlap, 1.0], [0.0, 1.0]
    return [-1.0, -overlap], [1.0, 0.0]
