"""The 4/3 proportional directional valve, ISO 1219 ports: u > 0 connects P→A and B→T.

One valve and one flow law for every 4/3 valve in the library: a 2nd-order spool (eq. 17), edges
that open linearly past an overlap or as declared tables (Fig. 6), a compensator (none; inlet, the
paper's eq. 18-19; or flow sharing after the edge) and a centre (closed, open, tandem, float).
The paper's DCV is this valve with its inlet compensator; the paper draws it with A and B the
other way round (its u > 0 is "P→B"), so circuits/crane.yaml says which of its ports is which.
"""
import numpy as np

from ..component import HYDRAULIC, SIGNAL, Component, Effect, Param, Port, Table, register, retire, state, port_pressure
from ..expr import fn
from ..design_rules import flow_coefficient, metering_drop, next_rated
from ..smooth_laws import clip01, metered_flow, pwl, signed_sqrt
from ..rules import Missing, Result
from ..units import to_si

EDGES = ("PA", "PB", "AT", "BT")
EDGE_POINTS = 6   # points per opening table; shorter declarations are padded
OPENS_POSITIVE = {"PA": True, "BT": True, "PB": False, "AT": False}   # ISO: u > 0 is P→A, B→T
CENTRES = ("closed", "open", "tandem", "float")                      # ISO 1219 centre positions
# the centre's passages: (P→T, A→T, B→T), open (1) where the centre type has them
CENTRE_PATHS = {"closed": (0, 0, 0), "open": (1, 1, 1), "tandem": (1, 0, 0), "float": (0, 1, 1)}
COMPENSATORS = {"none": 0.0, "inlet": 1.0, "flow_sharing": 2.0}      # edge_drops' comp
# how the LS sense passage opens: fixed (its Cv whatever the spool's opening, the default: the LS
# line sits (Q_bleed/Cv_s)² under the highest load at every opening) or with the spool (Cv_s·ξ)
SENSE_PASSAGES = ("fixed", "with_spool")


def spool_acceleration(u, y, y_dot, omega, zeta):
    """y'' of the second-order spool (eq. 17), command u clipped to [-1, 1]."""
    u = min(1.0, max(-1.0, u))
    return omega * omega * (u - y) - 2.0 * zeta * omega * y_dot


def compensated_pressure(y, p_s, p_a, p_b, p0):
    """(p_comp, p_LS): load sensing by spool side (eq. 19) and the inlet compensator (eq. 18).

    The fed port is A for y > 0 (ISO). Case 2 of eq. 18 is read as p_comp = p_S (the printed
    p_S - p_LS is taken as a misprint); below p_LS the compensator shuts (no flow back).
    """
    p_ls = p_a if y > 0.0 else (p_b if y < 0.0 else 0.0)
    return p_ls + min(p0, max(p_s - p_ls, 0.0)), p_ls


def edge_drops(y, p_p, p_a, p_b, comp, p0, p_ls):
    """(Δp_PA, Δp_PB, p_comp): the pressure drops across the two inlet edges [Pa] by compensator.
    comp 0: none, the supply's. comp 1, inlet (eq. 18-19): at most p0 across the fed edge.
    comp 2, flow sharing (LUDV): the compensator after the edge holds its outlet at the highest
    load p_ls, so every section's inlet edge sees one Δp = p_P − p_ls, which falls for all alike
    when the pump cannot keep its margin; it is a check as well (no flow back from the load)."""
    if comp > 1.5:
        return max(p_p - max(p_a, p_ls), 0.0), max(p_p - max(p_b, p_ls), 0.0), p_p
    if comp > 0.5:
        p_comp, p_sense = compensated_pressure(y, p_p, p_a, p_b, p0)
        return p_comp - p_a, p_comp - p_b, p_comp
    return p_p - p_a, p_p - p_b, p_p


def overlap_openings(y, o):
    """(ξ_PA, ξ_PB, ξ_AT, ξ_BT): edges opening linearly past the overlap o (PA, BT for y > 0)."""
    xi_pos = clip01((y - o) / (1.0 - o))
    xi_neg = clip01((-y - o) / (1.0 - o))
    return xi_pos, xi_neg, xi_neg, xi_pos


def centre_opening(y, o):
    """How open the centre's passages are: 1 at y = 0, shut once the spool leaves the overlap."""
    return clip01(1.0 - abs(y) / max(o, 1e-6))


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


def table_openings(y, v, a_pa, a_pb, a_at, a_bt, n, db_on, db_extra):
    """(ξ_PA, ξ_PB, ξ_AT, ξ_BT) from the four opening tables of n points each at offsets a_pa ...
    a_bt of v (smooth_laws.pwl). PA and BT open for y > 0, PB and AT for y < 0. A deadband delays
    all four: a larger overlap is a property of the spool, so it delays the return edges too."""
    if db_on > 0.5:
        return (delayed_edge(y, v, a_pa, n, 1.0, db_extra), delayed_edge(y, v, a_pb, n, 0.0, db_extra),
                delayed_edge(y, v, a_at, n, 0.0, db_extra), delayed_edge(y, v, a_bt, n, 1.0, db_extra))
    return pwl(y, v, a_pa, n), pwl(y, v, a_pb, n), pwl(y, v, a_at, n), pwl(y, v, a_bt, n)


def load_sense_side(comp, q_e, xi, p_p, p_w, p_ls, cv_s, dp_t, with_spool):
    """(q_s, q_x) [m³/s] of one side of a load-sensing section (A with ξ_PA, or B with ξ_PB): the
    flow q_s it feeds its LS line, and what its edge passes beyond its own law q_e for it.

    The sense passage (Cv_s) leaves the fed side after the metering edge, through a check, so the
    LS line carries the highest load of the open sections, as a shuttle chain does. Flow sharing
    (comp 2): it leaves between the edge and the compensator, where the pressure is the work
    port's p_w while the pump is above it, else the pump's (the compensator is shut, a check: that
    is how the LS line picks a load up from standby). Its flow passes the edge, so the work port
    gets q_e − q_s, and at least q_s passes the edge (q_x). Uncompensated (comp 0): it leaves the
    work port itself. The passage opens fully within the first 2 % of the edge's opening (chosen:
    an LS drilling opens as the spool leaves centre), so the LS line sits (Q_bleed/Cv_s)² under
    the highest load at every opening; with_spool 1: its Cv is Cv_s·ξ (a family whose LS drilling
    is metered by the spool, so that drop grows as 1/ξ²).
    """
    k = xi if with_spool > 0.5 else min(1.0, max(0.0, 50.0 * xi))
    p_i = min(p_p, p_w) if comp > 1.5 else p_w
    q_s = k * cv_s * signed_sqrt(max(p_i - p_ls, 0.0), dp_t)
    q_x = max(q_e, q_s) - q_e if comp > 1.5 else 0.0
    return q_s, q_x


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


@register
class Valve43(Component):
    type = "valve_4_3"
    doc = ("4/3 proportional valve, ISO ports P T A B (u > 0: P→A, B→T), 2nd-order spool (eq. 17), "
           "compensator none/inlet (eq. 18-19)/flow_sharing, centre closed/open/tandem/float.")
    ports = (
        Port("P", HYDRAULIC, "pressure port"), Port("T", HYDRAULIC, "tank port"),
        Port("A", HYDRAULIC, "work port A (fed for u > 0)"), Port("B", HYDRAULIC, "work port B (fed for u < 0)"),
        Port("command", SIGNAL, "normalised spool command u in [-1, 1] (eq. 17)", role="in",
             quantity="dimensionless"),
        Port("LS", HYDRAULIC, "load-sense line: fed from the side the spool opens, after its metering edge "
             "(compensator flow_sharing: needed; none: optional; inlet: refused, it senses its own port)",
             optional=True),
    )
    params = (
        Param("flow_coefficient", "flow_coefficient", None, "Cv of each edge fully open (eq. 4-6)", 0, 1e-2, "sizing"),
        Param("flow_coefficient_at", "flow_coefficient", "flow_coefficient", "Cv of the return edge A→T, "
              "where the spool's differs (the paper's Cv_BT, section 5)", 0, 1e-2),
        Param("flow_coefficient_bt", "flow_coefficient", "flow_coefficient", "Cv of the return edge B→T, "
              "where the spool's differs", 0, 1e-2),
        Param("overlap", "dimensionless", 0.05, "overlap of the edges in spool travel (without `edges:`); "
              "the centre's passages shut within it", 1e-4, 0.5),
        Param("centre_flow_coefficient", "flow_coefficient", 0.0, "Cv of the centre passages (open, tandem, float)",
              0, 1e-2),
        Param("compensator_pressure", "pressure", 7e5, "p_0 held across the inlet edge by the inlet compensator "
              "(eq. 18)", 0, 1e8),
        Param("sense_flow_coefficient", "flow_coefficient", 3e-8, "Cv_s of the passage from the fed side "
              "(after the metering edge) to the LS line (chosen: 0.5 l/min at 1 bar; against an LS bleed of "
              "about 0.5 l/min at 200 bar the LS line sits about 1 bar under the highest load, at every "
              "opening with sense_passage: fixed)", 0, 1e-4),
        Param("bandwidth", "angular_frequency", 50.0, "spool bandwidth ω_v (eq. 17)", 0.1, 1e4),
        Param("damping", "dimensionless", 0.8, "spool damping ratio ζ (eq. 17)", 0.01, 10),
    )
    choices = {"centre": CENTRES, "compensator": tuple(COMPENSATORS), "sense_passage": SENSE_PASSAGES}
    datasheet = {"flow_coefficient": ("rated_flow", "rated_pressure_drop")}
    table_key = "edges"
    tables = tuple(Table(edge, EDGE_POINTS, "dimensionless", "dimensionless",
                         f"opening ξ_{edge} over spool position (Fig. 6)") for edge in EDGES)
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
    kernels = (spool_acceleration, compensated_pressure, edge_drops, overlap_openings, centre_opening,
               edge_start, delayed_edge, table_openings, load_sense_side, edge_term)
    figure_signals = (("spool", "spool y", "openings"),)
    assumptions = ("Turbulent orifice law Q = ξ·Cv·√Δp (eq. 4), made laminar below the fluid's laminar_pressure_drop.",
                   "Spool as a 2nd-order system (eq. 17); an inlet compensator holds p_0 across the metering "
                   "edge (eq. 18-19).")

    def port_rules(self):
        compensator = self.choice.get("compensator")
        if compensator == "flow_sharing":
            return {"LS": (True, "compensator 'flow_sharing' holds its edges' outlets at the LS line's pressure")}
        if compensator == "inlet":
            return {"LS": (False, "compensator 'inlet' senses its own work port (eq. 19) and feeds no LS line; "
                                  "use compensator: flow_sharing or none on a load-sensing block")}
        return {}

    def validate(self):
        if self.choice.get("centre", "closed") != "closed" and not self.values.get("centre_flow_coefficient"):
            return [("centre_flow_coefficient", f"a {self.choice['centre']} centre needs its passages' Cv")]
        return []

    # --- tables: `edges:` PA, PB, AT, BT, or none (linear past `overlap`) --------------------------
    def read_tables(self, reader, body, path) -> None:
        """`edges:` PA, PB, AT, BT, each {overlap: x} (a linear opening past an overlap) or
        {points: [[spool, opening], ...]} (Fig. 6); without it, every edge opens past `overlap`."""
        if body is None:
            return
        if not isinstance(body, dict):
            reader.err(path, "expected edges PA, PB, AT, BT, each {overlap: x} or {points: [[y, xi], ...]}")
            return
        for edge in EDGES:
            if edge not in body:
                reader.err(path, f"missing edge '{edge}'")
                continue
            table = self._edge(reader, edge, body[edge], path + (edge,))
            if table:
                self.table_values[edge] = table
        for extra in set(body) - set(EDGES):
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
        pen.box(2.0, 1.0)                                       # ISO 1219-1 4/3: three envelopes, the centre as
        for i in (-1, 0, 1):                                    # chosen; A B above, P T below the centre one
            pen.rect(-0.225 + 0.45 * i, -0.05, 0.45, 0.45)
        pen.arrow((-0.65, 0.0), (-0.65, 0.35))                  # left envelope (u > 0): P→A, B→T
        pen.arrow((-0.25, 0.35), (-0.25, 0.0))
        pen.arrow((0.25, 0.0), (0.65, 0.35))                    # right envelope (u < 0): P→B, A→T
        pen.arrow((0.25, 0.35), (0.65, 0.0))
        centre = self.choice.get("centre", "closed")
        for x, y, d in ((-0.2, 0.4, -1), (0.2, 0.4, -1), (-0.2, -0.05, 1), (0.2, -0.05, 1)):
            if centre == "closed" or (centre == "tandem" and y > 0) or (centre == "float" and x < 0 and y < 0):
                pen.line([(x, y), (x, y + 0.1 * d)])            # a blocked port: ⊥
                pen.line([(x - 0.05, y + 0.1 * d), (x + 0.05, y + 0.1 * d)])
        if centre == "open":
            pen.line([(-0.2, 0.4), (0.2, -0.05)])
            pen.line([(0.2, 0.4), (-0.2, -0.05)])
        elif centre == "tandem":
            pen.line([(-0.2, -0.05), (-0.2, 0.17), (0.2, 0.17), (0.2, -0.05)])
        elif centre == "float":
            pen.line([(-0.2, 0.4), (-0.2, 0.17), (0.2, 0.17), (0.2, 0.4)])
            pen.line([(0.2, 0.17), (0.2, -0.05)])
        pen.rect(-0.95, 0.03, 0.15, 0.3)                        # the proportional solenoid and both centring
        pen.line([(-0.93, 0.05), (-0.82, 0.31)], width=0.8)     # springs
        pen.line([(-0.8, 0.175), (-0.675, 0.175)])
        pen.spring((-0.8, 0.33), (-0.675, 0.33), turns=2)
        pen.spring((0.675, 0.175), (0.9, 0.175), turns=3)
        pen.line([(-0.2, 0.4), (-0.2, 0.5)])
        pen.line([(0.2, 0.4), (0.2, 0.5)])
        pen.line([(0.2, -0.05), (0.2, -0.5)])
        if self.choice.get("compensator", "none") == "none":
            pen.line([(-0.2, -0.05), (-0.2, -0.5)])
        else:                                                   # the compensator on the feed, its spring and the
            pen.rect(-0.35, -0.4, 0.3, 0.25)                    # pressure it holds (its own port, or the LS line)
            pen.arrow((-0.2, -0.38), (-0.2, -0.17))
            pen.spring((-0.35, -0.27), (-0.47, -0.27), turns=2)
            pen.line([(-0.2, -0.5), (-0.2, -0.4)])
            pen.line([(-0.2, -0.15), (-0.2, -0.05)])
            pen.line([(-0.05, -0.27), (0.7, -0.27)] if self.choice.get("compensator") == "flow_sharing" else [(-0.05, -0.27), (0.1, -0.27)],
                     width=0.8, dashed=True)
        if self.choice.get("compensator", "none") != "inlet":     # the load-sense passage (an inlet one has none)
            pen.line([(-0.7, -0.5), (-0.7, -0.15), (-0.45, -0.15), (-0.45, -0.05)], width=0.8, dashed=True)
        pen.port("P", "bottom", -0.2)
        pen.port("T", "bottom", 0.2)
        pen.port("A", "top", -0.2)
        pen.port("B", "top", 0.2)
        pen.port("LS", "bottom", -0.7, pilot=True)        # left: the galleries then cross least
        pen.port("command", "left", 0.2)

    # --- the model -----------------------------------------------------------------------------
    def _openings(self, e, y):
        """The four edges' openings: from the declared tables, or linear past the overlap."""
        if self.table_values:
            tabs = [e.table(edge) for edge in EDGES]   # one vector, one size, four offsets
            return e.call(table_openings, y, tabs[0][0], *(t[1] for t in tabs), tabs[0][2], e.on("deadband"),
                          e.th("deadband.extra_overlap"), n=4)
        o = e.th("overlap")
        if e.emits("deadband"):
            o = e.local("overlap", o + e.gated("deadband", e.th("deadband.extra_overlap")))
        return e.call(overlap_openings, y, o, n=4)

    def emit(self, e):
        y, y_dot = e.state("spool"), e.state("spool_velocity")
        u = e.sig_in("command")
        e.deriv("spool", y_dot)
        e.deriv("spool_velocity", e.call(spool_acceleration, u, y, y_dot, e.th("bandwidth"), e.th("damping")))
        xi = dict(zip(EDGES, self._openings(e, y)))
        p = {port: e.p(port) for port in ("P", "T", "A", "B")}
        p_ls = e.p("LS") if e.connected("LS") else 0.0
        comp = COMPENSATORS[self.choice["compensator"]]
        dp_pa, dp_pb, p_comp = e.call(edge_drops, y, p["P"], p["A"], p["B"], float(comp),
                                      e.th("compensator_pressure"), p_ls, n=3)
        dp = {"PA": dp_pa, "PB": dp_pb, "AT": p["A"] - p["T"], "BT": p["B"] - p["T"]}
        cv = {"PA": e.th("flow_coefficient"), "PB": e.th("flow_coefficient"),
              "AT": e.th("flow_coefficient_at"), "BT": e.th("flow_coefficient_bt")}
        q = {edge: e.call(metered_flow, xi[edge], cv[edge], dp[edge], e.dp_t()) for edge in EDGES}
        q_pt = self._centre(e, y, p, q)
        if e.emits("edge_terms"):   # only a circuit that uses the sum carries its code
            on = e.on("edge_terms")
            for k, edge in enumerate(EDGES):
                extra = e.call(edge_term, xi[edge], dp[edge], e.dp_t(), "th", e.index("edge_terms.gain_pa") + k)
                q[edge] = e.local(f"q_{edge.lower()}_terms", q[edge] + on * extra)
                e.record(f"terms_{edge.lower()}", on * extra, "flow")
        centre = [q_pt] if q_pt else []
        e.flow("P", -fn.total([q["PA"], q["PB"], *centre]))
        e.flow("A", q["PA"] - q["AT"])
        e.flow("B", q["PB"] - q["BT"])
        e.flow("T", fn.total([q["AT"], q["BT"], *centre]))
        if e.connected("LS"):   # its share of the LS signal, passed by the fed edge
            self._sense(e, comp, q, xi, p, p_ls)
        for edge in EDGES:
            e.record(f"flow_{edge.lower()}", q[edge], "flow")
        e.record("flow_pt", q_pt or 0.0, "flow")
        e.record("compensated_pressure", p_comp, "pressure")
        e.record("command", u, "dimensionless")

    def _sense(self, e, comp, q, xi, p, p_ls) -> None:
        """The LS line's feed from the side the spool opens (load_sense_side), taken from that side's
        work port and, beyond the edge's law, from P."""
        with_spool = float(self.choice["sense_passage"] == "with_spool")
        q_s = []
        for edge, port in (("PA", "A"), ("PB", "B")):
            s, x = e.call(load_sense_side, float(comp), q[edge], xi[edge], p["P"], p[port], p_ls,
                          e.th("sense_flow_coefficient"), e.dp_t(), with_spool, n=2)
            if comp == 2.0:
                e.flow("P", -x)
                e.flow(port, x - s)
            else:
                e.flow(port, -s)
            q_s.append(s)
        e.flow("LS", fn.total(q_s))
        e.record("flow_ls", fn.total(q_s), "flow")

    def _centre(self, e, y, p, q):
        """The open centre's passages (A→T, B→T added to the return edges in place); P→T's flow,
        or None where the centre is closed (no code)."""
        pt, at, bt = CENTRE_PATHS[self.choice["centre"]]
        if not (pt or at or bt):
            return None
        c = e.call(centre_opening, y, e.th("overlap"))
        cv_c = e.th("centre_flow_coefficient")
        for edge, port, open_ in (("AT", "A", at), ("BT", "B", bt)):
            if open_:
                passage = e.call(metered_flow, c, cv_c, p[port] - p["T"], e.dp_t())
                q[edge] = e.local(f"q_{edge.lower()}_centre", q[edge] + passage)
        return e.call(metered_flow, c, cv_c, p["P"] - p["T"], e.dp_t()) if pt else None

    # --- edge_terms: its scale, its curve and its limit, for the calibration's sparse stage --------
    def term_scale(self, effect) -> float:
        """edge_terms: a hundredth of a fully open edge's flow at 100 bar."""
        return 1e-2 * self.values["flow_coefficient"] * 1e7 ** 0.5

    def _edge_drops(self, run) -> dict:
        """Each edge's pressure drop along its flow over a run (PA, PB from the compensated pressure)."""
        pc = run[f"{self.name}.compensated_pressure"]
        pa, pb, pt = (port_pressure(self, run, port) for port in ("A", "B", "T"))
        return {"PA": pc - pa, "PB": pc - pb, "AT": pa - pt, "BT": pb - pt}

    def term_curve(self, effect, value, run):
        """edge_terms: each edge's extra flow at the spool positions the run visits, in l/min."""
        if effect != "edge_terms":
            return None
        y = run[f"{self.name}.spool"]
        order = np.argsort(y)
        curves = {f"edge {edge}": run[f"{self.name}.terms_{edge.lower()}"][order] * 6e4 for edge in EDGES
                  if np.any(run[f"{self.name}.terms_{edge.lower()}"] != 0)}
        return None, y[order], curves, f"{self.name} spool position y [-]", "flow beyond the catalogue [l/min]", None

    def implausible(self, effect, value, run) -> str:
        """edge_terms: an edge whose flow, with its terms, would run up its pressure drop (beyond
        1 bar) somewhere in the run."""
        if effect != "edge_terms":
            return ""
        for edge, dp in self._edge_drops(run).items():
            q = run[f"{self.name}.flow_{edge.lower()}"]
            wrong = (np.abs(dp) > 1e5) & (q * dp < -1e-9)
            if wrong.any():
                return f"edge {edge} would flow from low to high pressure at Δp = {dp[wrong][0] / 1e5:.3g} bar"
        return ""

    # --- sizing (section 4) of a compensated valve: rated flow (eq. 20), Cv (eq. 6), bandwidth (eq. 21)
    def sizing_rules(self):
        if self.choice.get("compensator") != "inlet":
            return [self._section_drop]   # a load-sensing section: what its edge asks of the LS margin
        return [self._rated_flow, self._flow_coefficient, self._bandwidth]

    def _section_drop(self, ctx):
        """The drop its edge needs, fully open, to pass its function's flow (eq. 4): what the LS margin
        of a load-sensing pump must hold for this section."""
        dp = metering_drop(ctx.fact("required_flow"), self.values["flow_coefficient"])
        ctx.add(self, "section_drop", Result(dp, "pressure", "(Q/Cv)²", None, None,
                                             "edge drop at its function's required flow, fully open"), 16)
        ctx.provide(self, "section_drop", dp)

    def _rated_flow(self, ctx):
        q = ctx.fact("required_flow")
        rated = next_rated(q, ctx.input("valve_sizes"))
        ctx.add(self, "valve_rated_flow", Result(rated or float("nan"), "flow", "eq. 20, next rated size", None,
                                                 rated is not None, "DCV rated flow from the catalogue"), 5)
        ctx.provide(self, "rated_flow", rated or q)

    def _flow_coefficient(self, ctx):
        if not ctx.all_facts("rated_flow"):   # said as what it waits for, not as a fact no one has
            raise Missing("the rated flow eq. 20 picks from the catalogue: the sizing input 'valve_sizes'")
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
    if OPENS_POSITIVE[edge]:
        return [overlap, 1.0], [0.0, 1.0]
    return [-1.0, -overlap], [1.0, 0.0]


retire("directional_valve", "'directional_valve' is now 'valve_4_3' (`hydro migrate FILE` rewrites the file): "
       "compensator: inlet and ISO ports "
       "(u > 0: P→A, B→T): exchange A and B in its connections and in its edges (PA↔PB, AT↔BT), write "
       "flow_coefficient_bt as flow_coefficient_at, and rated_flow with rated_pressure_drop: its "
       "compensator_pressure (circuits/crane.yaml shows it)")
