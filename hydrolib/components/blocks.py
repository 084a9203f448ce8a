"""Generic signal blocks: sources (step, ramp, sine), gain, sum, saturation, integrator, rate
limiter and a PID with anti-windup. Values are SI (a pressure signal in Pa)."""
import math

from ..component import SIGNAL, Component, Param, Port, register, state
from ..expr import fn


def _out(doc="the output"):
    return Port("out", SIGNAL, doc, role="out")


def _in(name="in", doc="the input"):
    return Port(name, SIGNAL, doc, role="in")


def step_signal(t, t0, y0, y1):
    """y0 before t0, y1 from t0 on."""
    return y1 if t >= t0 else y0


def ramp_signal(t, t0, dt, y0, y1):
    """y0 until t0, linear to y1 over dt, then held."""
    return y0 + (y1 - y0) * min(1.0, max(0.0, (t - t0) / dt))


def sine_signal(t, a, f, phase, offset):
    return offset + a * math.sin(2.0 * math.pi * f * t + phase)


def pid_output(e, integral, d_state, kp, ki, kd, tau_d, lo, hi):
    """(u, d(integral)/dt, d(d_state)/dt): u = kp e + ki ∫e + kd ė (ė filtered by tau_d), clamped to
    [lo, hi]. Anti-windup by clamping: the integral stops while the output is saturated and the
    error would drive it further into the limit."""
    d = (kd * e - d_state) / tau_d          # filtered derivative: d_state follows kd·e
    raw = kp * e + ki * integral + d
    u = min(hi, max(lo, raw))
    stop = 1.0 if (raw > hi and e > 0.0) or (raw < lo and e < 0.0) else 0.0   # or: a test, never a value
    return u, 0.0 if stop > 0.5 else e, d


@register
class Step(Component):
    type = "step"
    doc = "A step signal: initial value, then final value from a time on."
    ports = (_out(),)
    params = (Param("time", "time", 0.0, "step time", 0, 1e5), Param("initial", "any", 0.0, "value before", -1e12, 1e12),
              Param("final", "any", 1.0, "value after", -1e12, 1e12))
    kernels = (step_signal,)

    def emit(self, e):
        e.sig_out("out", e.call(step_signal, "t", e.th("time"), e.th("initial"), e.th("final")))


@register
class Ramp(Component):
    type = "ramp"
    doc = "A ramp signal from an initial to a final value over a duration."
    ports = (_out(),)
    params = (Param("start_time", "time", 0.0, "ramp start", 0, 1e5), Param("duration", "time", 1.0, "ramp time", 1e-9, 1e5),
              Param("initial", "any", 0.0, "value before", -1e12, 1e12), Param("final", "any", 1.0, "value after", -1e12, 1e12))
    kernels = (ramp_signal,)

    def emit(self, e):
        e.sig_out("out", e.call(ramp_signal, "t", e.th("start_time"), e.th("duration"), e.th("initial"), e.th("final")))


@register
class Sine(Component):
    type = "sine"
    doc = "A sine signal: offset + amplitude·sin(2π f t + phase)."
    ports = (_out(),)
    params = (Param("amplitude", "any", 1.0, "amplitude", -1e12, 1e12), Param("frequency", "frequency", 1.0, "f", 0, 1e6),
              Param("phase", "angle", 0.0, "phase at t = 0", -100, 100), Param("offset", "any", 0.0, "offset", -1e12, 1e12))
    kernels = (sine_signal,)

    def emit(self, e):
        e.sig_out("out", e.call(sine_signal, "t", e.th("amplitude"), e.th("frequency"), e.th("phase"), e.th("offset")))


@register
class Gain(Component):
    type = "gain"
    doc = "out = gain · in."
    ports = (_in(), _out())
    params = (Param("gain", "any", 1.0, "gain k", -1e12, 1e12),)

    def emit(self, e):
        e.sig_out("out", e.th("gain") * e.sig_in("in"))


@register
class Sum(Component):
    type = "sum"
    doc = "out = gain_a · a + gain_b · b (gain_b = -1: a difference)."
    ports = (_in("a", "first input"), _in("b", "second input"), _out())
    params = (Param("gain_a", "dimensionless", 1.0, "gain on a", -1e12, 1e12),
              Param("gain_b", "dimensionless", 1.0, "gain on b", -1e12, 1e12))

    def emit(self, e):
        e.sig_out("out", e.th("gain_a") * e.sig_in("a") + e.th("gain_b") * e.sig_in("b"))


@register
class Saturation(Component):
    type = "saturation"
    doc = "out = in, limited to [lower, upper]."
    ports = (_in(), _out())
    params = (Param("lower", "any", -1.0, "lower limit", -1e12, 1e12), Param("upper", "any", 1.0, "upper limit", -1e12, 1e12))

    def validate(self):
        lo, hi = self.values.get("lower"), self.values.get("upper")
        return [("upper", "upper must exceed lower")] if lo is not None and hi is not None and not hi > lo else []

    def emit(self, e):
        e.sig_out("out", fn.min(e.th("upper"), fn.max(e.th("lower"), e.sig_in("in"))))


@register
class Integrator(Component):
    type = "integrator"
    doc = "out = ∫ gain · in dt (a state; its input imposes no order, so it can close a loop)."
    ports = (_in(), _out())
    params = (Param("gain", "any", 1.0, "gain k", -1e12, 1e12), Param("initial", "any", 0.0, "out at t = 0", -1e12, 1e12, "initial"))
    states = (state("value", "dimensionless", "the integral"),)
    dynamics_inputs = ("in",)

    def emit(self, e):
        e.sig_out("out", e.state("value"))

    def emit_dynamics(self, e):
        e.deriv("value", e.th("gain") * e.sig_in("in"))

    def initial(self, value):
        return {"value": value("initial")}


@register
class RateLimiter(Component):
    type = "rate_limiter"
    doc = "out follows in, but no faster than ±rate (a state tracking in with a 1 ms lag, chosen)."
    ports = (_in(), _out())
    params = (Param("rate", "any", 1.0, "largest |d out/dt| per second", 1e-12, 1e12),
              Param("tracking_time", "time", 1e-3, "lag with which out follows in inside the limit (chosen)",
                    1e-6, 10.0, fit=False))
    states = (state("value", "dimensionless", "the limited signal"),)
    dynamics_inputs = ("in",)

    def emit(self, e):
        e.sig_out("out", e.state("value"))

    def emit_dynamics(self, e):
        r = e.th("rate")
        e.deriv("value", fn.min(r, fn.max(-r, (e.sig_in("in") - e.state("value")) / e.th("tracking_time"))))


@register
class PID(Component):
    type = "pid"
    doc = "PID on error = reference − measurement, output clamped to [lower, upper], anti-windup by clamping."
    ports = (_in("reference", "set point"), _in("measurement", "measured value"), _out("controller output u"))
    params = (Param("kp", "any", 1.0, "proportional gain", 0, 1e12), Param("ki", "any", 0.0, "integral gain", 0, 1e12),
              Param("kd", "any", 0.0, "derivative gain", 0, 1e12),
              Param("derivative_time", "time", 0.01, "filter of the derivative τ_d (chosen: 10 ms)", 1e-6, 100.0),
              Param("lower", "any", -1e12, "output lower limit", -1e12, 1e12), Param("upper", "any", 1e12, "output upper limit", -1e12, 1e12))
    states = (state("integral", "dimensionless", "∫ error dt"), state("derivative", "dimensionless", "filter of kd·error"))
    kernels = (pid_output,)

    def validate(self):
        lo, hi = self.values.get("lower"), self.values.get("upper")
        return [("upper", "upper must exceed lower")] if lo is not None and hi is not None and not hi > lo else []

    def emit(self, e):
        err = e.local("error", e.sig_in("reference") - e.sig_in("measurement"))
        u, d_int, d_der = e.call(pid_output, err, e.state("integral"), e.state("derivative"), e.th("kp"), e.th("ki"),
                                 e.th("kd"), e.th("derivative_time"), e.th("lower"), e.th("upper"), n=3)
        e.sig_out("out", u)
        e.deriv("integral", d_int)
        e.deriv("derivative", d_der)
        e.record("output", u, "dimensionless")

    def initial(self, value):
        return {"integral": 0.0, "derivative": 0.0}
