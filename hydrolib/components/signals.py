"""Signals: the trapezoidal velocity reference (eq. 3, Fig. 10), the controller (section 3.7), profiles."""
import numpy as np

from ..component import SIGNAL, Component, Param, Port, Table, register, state
from ..smooth_laws import pwl, pwl_long
from ..design_rules import feedforward_gain, max_velocity
from ..rules import Result

PROFILE_POINTS = 16          # a profile's table holds at least this many points (theta slots) ...
PROFILE_POINTS_MAX = 200_000  # ... and at most this many, written out or read from a CSV file (chosen:
                              # a shift of 8 h at 10 Hz is 288 000; beyond, drive an input with data)


class _ProfileTables:
    """A profile's one table, as long as its points (at least PROFILE_POINTS): read by the compiler
    from the instance; the class shows the short one."""

    def __get__(self, comp, cls):
        n = PROFILE_POINTS if comp is None else max(PROFILE_POINTS, len(comp.table_values.get("points", ((),))[0]))
        return (Table("points", n, "time", "any", "(time, value) points, values with units; or "
                      "{file: CSV, column: NAME}"),)


def trapezoid(tau, dt, t_r, v_max):
    """(v, s) of one trapezoid of length dt and ramps t_r, at time tau from its start."""
    if tau <= 0.0:
        return 0.0, 0.0
    if tau >= dt:
        return 0.0, v_max * (dt - t_r)
    if tau < t_r:
        return v_max * tau / t_r, 0.5 * v_max * tau * tau / t_r
    if tau <= dt - t_r:
        return v_max, v_max * (tau - 0.5 * t_r)
    left = dt - tau
    return v_max * left / t_r, v_max * (dt - t_r) - 0.5 * v_max * left * left / t_r


def lift_pause_lower(t, t_start, dt, t_r, pause, stroke, s0):
    """(v_ref, s_ref): lift by `stroke` from t_start, pause, lower back; v_max = h/(Δt - t_ramp) (eq. 3)."""
    v_max = stroke / (dt - t_r)
    v1, s1 = trapezoid(t - t_start, dt, t_r, v_max)
    v2, s2 = trapezoid(t - t_start - dt - pause, dt, t_r, v_max)
    return v1 - v2, s0 + s1 - s2


@register
class VelocityReference(Component):
    type = "velocity_reference"
    figure_signals = (("position", "s_ref", "length"), ("velocity", "v_ref", "velocity"))
    doc = "Trapezoidal lift-pause-lower velocity reference and its integral (eq. 3, Fig. 10-11)."

    def validate(self):
        """A trapezoid ramps up and down within Δt: eq. 3's v_max = h/(Δt - t_ramp) needs 2 t_ramp ≤ Δt."""
        dt, tr = self.values.get("duration"), self.values.get("ramp_time")
        if dt == dt and tr == tr and dt is not None and tr is not None and not 2 * tr <= dt:
            return [("ramp_time", f"ramp time {tr:g} s: both ramps must fit in the duration {dt:g} s "
                                  "(2 t_ramp ≤ Δt, eq. 3)")]
        return []
    ports = (Port("velocity", SIGNAL, "v_ref [m/s]", role="out", optional=True),
             Port("position", SIGNAL, "s_ref [m]", role="out", optional=True))
    params = (
        Param("start_time", "time", 1.0, "rest before lifting", 0, 1e4),
        Param("duration", "time", 10.0, "time of lifting (and of lowering) Δt (eq. 3)", 1e-3, 1e4, "sizing"),
        Param("ramp_time", "time", 1.5, "ramp time t_ramp (eq. 3)", 0, 1e4, "sizing"),
        Param("pause", "time", 2.0, "pause between lifting and lowering", 0, 1e4),
        Param("stroke", "length", None, "travel Δs = h (eq. 3)", 0, 100, "sizing"),
        Param("initial_position", "length", 0.0, "s_ref at t = 0", -100, 100, "initial"),
    )
    kernels = (trapezoid, lift_pause_lower)

    def emit(self, e):
        v, s = e.call(lift_pause_lower, "t", e.th("start_time"), e.th("duration"), e.th("ramp_time"),
                      e.th("pause"), e.th("stroke"), e.th("initial_position"), n=2)
        e.sig_out("velocity", v)
        e.sig_out("position", s)
        e.record("velocity", v, "velocity")
        e.record("position", s, "length")

    def sizing_rules(self):
        return [self._max_velocity]

    def _max_velocity(self, ctx):
        """v_max of the trapezoidal profile (eq. 3), which the actuator's flow is sized for."""
        v = self.values
        v_max = max_velocity(v["stroke"], v["duration"], v["ramp_time"])
        ctx.add(self, "v_max", Result(v_max, "velocity", "eq. 3", None, None, "maximum velocity"), 3)
        ctx.provide(self, "max_velocity", v_max)


def controller_output(v_ref, s_ref, s, integral, kv1, kv2, kp, ki):
    """u_ref = u_FF + K_p e_s + K_i ∫e_s, u_FF = K_v1 v_ref lifting, K_v2 v_ref lowering (eq. 28)."""
    u_ff = kv1 * v_ref if v_ref >= 0.0 else kv2 * v_ref
    return u_ff + kp * (s_ref - s) + ki * integral


@register
class Controller(Component):
    type = "controller"
    doc = "Feedforward K_v1/K_v2 plus PI on position (section 3.7); K_p = K_i = 0 is feedforward only."
    assumptions = ("Valve command from feedforward K_v1/K_v2 plus a PI on position (section 3.7), ideal sensors; "
                   "K_p = K_i = 0 is feedforward only, as in Fig. 11-13.",)
    ports = (
        Port("velocity_ref", SIGNAL, "v_ref [m/s]", role="in", quantity="velocity"),
        Port("position_ref", SIGNAL, "s_ref [m]", role="in", quantity="length"),
        Port("position", SIGNAL, "measured s [m]", role="in", quantity="length"),
        Port("command", SIGNAL, "valve command u_ref", role="out"),
    )
    params = (
        Param("kv_lift", "inverse_velocity", None, "feedforward gain K_v1 (eq. 29)", 0, 1e4, "sizing"),
        Param("kv_lower", "inverse_velocity", None, "feedforward gain K_v2 (eq. 29)", 0, 1e4, "sizing"),
        Param("kp", "per_length", 0.0, "position gain K_p of the PI", 0, 1e6),
        Param("ki", "integral_gain", 0.0, "integral gain K_i of the PI", 0, 1e6),
    )
    states = (state("error_integral", "position_integral", "∫(s_ref - s) dt"),)
    kernels = (controller_output,)

    def emit(self, e):
        s_ref, s = e.sig_in("position_ref"), e.sig_in("position")
        e.deriv("error_integral", s_ref - s)
        u = e.call(controller_output, e.sig_in("velocity_ref"), s_ref, s, e.state("error_integral"),
                   e.th("kv_lift"), e.th("kv_lower"), e.th("kp"), e.th("ki"))
        e.sig_out("command", u)
        e.record("command", u, "dimensionless")

    # --- sizing: feedforward gains (eq. 26-29) -------------------------------------------------------
    def sizing_rules(self):
        return [self._gains]

    def _gains(self, ctx):
        a_p, phi, rated = ctx.fact("piston_area"), ctx.fact("area_ratio"), ctx.fact("rated_flow")
        k1, k2 = feedforward_gain(a_p, rated), feedforward_gain(phi * a_p, rated)
        ctx.add(self, "kv_lift", Result(k1, "inverse_velocity", "eq. 29", self.values["kv_lift"], None, "K_v1"), 11)
        ctx.add(self, "kv_lower", Result(k2, "inverse_velocity", "eq. 29", self.values["kv_lower"], None, "K_v2"), 12)
        ctx.notes.append(f"{self.name}: declared K_v1 = {self.values['kv_lift']:g}, K_v2 = {self.values['kv_lower']:g} "
                         f"against eq. 29's {k1:.2f} and {k2:.2f}.")


@register
class Profile(Component):
    type = "profile"
    doc = "A signal given by points (time, value), linear between them and held outside."
    ports = (Port("out", SIGNAL, "the value [SI]", role="out"),)
    tables = _ProfileTables()
    kernels = (pwl, pwl_long)

    def signal_quantity(self, port: str) -> str:
        """The points' quantity, where their values were written with units."""
        return self.table_quantities.get("points", "")

    def read_tables(self, reader, body, path) -> None:
        """`points:` as [[time, value], ...] of any length, or {file: CSV, column: NAME}: a file in
        the measured-data format beside the circuit (time first, units in the header)."""
        if isinstance(body, dict):
            self._read_file(reader, body, path)
            return
        pts = reader.points(body, path, "time", None, PROFILE_POINTS_MAX)
        if pts:
            self.table_values["points"] = pts
            quantity = reader.points_quantity(body, path)
            if quantity:
                self.table_quantities["points"] = quantity

    def _read_file(self, reader, body, path) -> None:
        from pathlib import Path
        from ..read.data import read_data
        from ..units import quantity_of_text
        from ..errors import HydroError
        extra = set(body) - {"file", "column"}
        if "file" not in body or extra:
            reader.err(path, "expected {file: CSV, column: NAME} (column may be left out where the file has one)")
            return
        where = Path(str(reader.src.filename)).parent / str(body["file"])
        try:
            raw = read_data(where)
        except HydroError as exc:
            reader.err(path + ("file",), str(exc))
            return
        columns = [n for n in raw if n != "time"]
        name = body.get("column", columns[0] if len(columns) == 1 else None)
        if name not in raw or name == "time":
            reader.err(path + ("column" if "column" in body else "file",),
                       f"{where.name} has columns {', '.join(columns)}: name one as column: NAME")
            return
        t, x = raw["time"][1], raw[name][1]
        ok = np.isfinite(x)
        if not 1 <= ok.sum() <= PROFILE_POINTS_MAX:
            reader.err(path + ("file",), f"a profile takes 1 to {PROFILE_POINTS_MAX} points, {where.name} has {ok.sum()}")
            return
        self.table_values["points"] = (list(t[ok]), list(x[ok]))
        unit = raw[name][0]
        quantity = quantity_of_text(f"1 {unit}") if unit not in ("", "-") else None
        if quantity:
            self.table_quantities["points"] = quantity

    def emit(self, e):
        vec, at, n = e.table("points")
        e.sig_out("out", e.call(pwl if int(n) <= PROFILE_POINTS else pwl_long, "t", vec, at, n))
