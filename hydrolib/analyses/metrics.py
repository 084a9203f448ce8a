"""Metrics declared by the circuit (`metrics:`): named quantities on any signal, each with a window.

A metric is `name: {kind, signal, window, filter_cutoff}`. Kinds (x the signal in its display unit,
x_ss its zero-phase low-pass, W the window):
- `oscillation`: ∫_W (x - x_ss)² dt, the paper's O (eq. 30-31) [unit²·s];
- `steady_max`, `steady_min`: max / min of x_ss over W (eq. 30's p2_ss, p3_ss);
- `mean`, `min`, `max`, `peak` (max |x|), `final` (x at the window's end): of x over W;
- `overshoot`: (max x - x_end) / |x_end - x_start| over W [-] (0 without overshoot);
- `settling_time`: time from W's start until x stays within `band` (default 2 %) of the step
  |x_end - x_start| around x_end [s];
- `integral`: ∫_W x dt; `energy`: ∫_W p·Q dt of a `pressure` and a `flow` signal [kJ];
- `energy_loss`: what a `component` burns or keeps over W [kJ]: the power it draws through its
  ports less what it gives back, plus its own drive's input (analyses/energy.py).
No code path knows a signal by name: the crane declares O, p2_ss_max, ... as any circuit would.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import HydroError
from ..units import display_unit, to_si

KINDS = ("oscillation", "steady_max", "steady_min", "mean", "min", "max", "peak", "final", "overshoot",
         "settling_time", "integral", "energy", "energy_loss")
FILTERED = ("oscillation", "steady_max", "steady_min")
# a metric's keys: what they hold (the reference in docs/ is made from this)
KEYS = {"kind": f"one of {', '.join(KINDS)}", "signal": "an output, an input, or component.quantity (net.p, rod.v)",
        "window": "[t1, t2] with units: the stretch of the run it reads (default: all of it)",
        "filter_cutoff": "frequency (default 0.5 Hz): the zero-phase low-pass of the filtered kinds",
        "band": "number in (0, 1) (default 0.02): settling_time's band, relative to the step",
        "flow": "energy: the flow signal (signal is the pressure)", "component": "energy_loss: the component",
        "doc": "text: what the metric means, for tables and reports"}
CUTOFF = 0.5   # [Hz] default low-pass of eq. 30 (the reference page's)


@dataclass(frozen=True)
class Metric:
    name: str
    kind: str
    signal: str                      # an output/input name or a qualified signal (cbv.opening)
    window: tuple[float, float] | None   # [s]; None: the whole run
    cutoff: float = CUTOFF           # [Hz], filtered kinds
    band: float = 0.02               # settling band, relative to the step
    flow: str = ""                   # energy: the flow signal (signal is the pressure)
    doc: str = ""
    where: str = ""                  # file:line:col, for errors found at run time
    quantity: str = "dimensionless"  # of the signal
    unit: str = "-"                  # the signal's reported unit ...
    scale: float = 1.0               # ... and SI per that unit
    records: tuple = ()              # energy_loss: the component's power records it sums [W]

    @property
    def reported_unit(self) -> str:
        """The unit the metric is reported in: the signal's, its square·s for O, ..."""
        integral = self.unit[:-2] if self.unit.endswith("/s") else f"{self.unit}·s"   # ∫ v dt in m
        return {"energy": "kJ", "energy_loss": "kJ", "overshoot": "-", "settling_time": "s", "oscillation": f"{self.unit}²·s",
                "integral": integral}.get(self.kind, self.unit)


def read_metrics(model) -> dict[str, Metric]:
    """The circuit's declared metrics, each checked against the compiled signals (file:line:col)."""
    spec = model.spec
    sec = spec.sections.get("metrics") or {}
    src = spec.source
    if not isinstance(sec, dict):
        raise src.error(("metrics",), "expected a mapping: t_end and named metrics {kind, signal, window}")
    out = {}
    for name, body in sec.items():
        if name == "t_end":
            continue
        path = ("metrics", name)
        if name in ("lowering", "steady", "filter_cutoff"):
            raise src.error(path, f"'{name}' is the old crane-only form: declare named metrics "
                            "{kind, signal, window} (see circuits/crane.yaml)")
        out[name] = _metric(model, src, path, name, body)
    return out


def _metric(model, src, path, name, body) -> Metric:
    if not isinstance(body, dict):
        raise src.error(path, f"metric '{name}' needs {{kind: ..., signal: ..., window: [t1, t2]}}")
    unknown = set(body) - set(KEYS)
    if unknown:
        from ..read.circuit import did_you_mean
        k = sorted(unknown)[0]
        raise src.error(path + (k,), f"unknown metric key '{k}'{did_you_mean(k, KEYS)}; keys: {', '.join(KEYS)}")
    kind = body.get("kind")
    if kind not in KINDS:
        from ..read.circuit import did_you_mean
        raise src.error(path + ("kind",), f"unknown metric kind {kind!r}{did_you_mean(kind, KINDS)}; "
                        f"kinds: {', '.join(KINDS)}")
    if kind == "energy_loss":
        return _energy_loss(model, src, path, name, body)
    if "component" in body:
        raise src.error(path + ("component",), "'component' names what an energy_loss metric is of")
    signals = [("signal", body.get("signal"))] + ([("flow", body.get("flow"))] if kind == "energy" else [])
    for key, sig in signals:
        if not isinstance(sig, str) or not signal_exists(model, sig):
            from ..read.circuit import did_you_mean
            raise src.error(path + (key,), f"no signal {sig!r} in the circuit{did_you_mean(sig, signal_names(model))}"
                            " (an output, an input, or component.quantity)")
    window = _window(src, path, body)
    try:
        cutoff = to_si(body.get("filter_cutoff", f"{CUTOFF} Hz"), "frequency")
        band = to_si(body.get("band", 0.02), "dimensionless")
    except ValueError as exc:
        raise src.error(path, str(exc)) from None
    if not (cutoff > 0 and 0 < band < 1):
        raise src.error(path, "filter_cutoff must be positive and band between 0 and 1")
    unit, scale = signal_unit(model, body["signal"])
    return Metric(name, kind, body["signal"], window, cutoff, band, str(body.get("flow", "")),
                  str(body.get("doc", "")), src.where(path), _quantity(model, body["signal"]), unit, scale)


def _energy_loss(model, src, path, name, body) -> Metric:
    """{kind: energy_loss, component: NAME, window?}: the component's power records (energy.py)."""
    from .energy import power_records
    from ..read.circuit import did_you_mean
    comp = body.get("component")
    ports = power_records(model).get(comp) if isinstance(comp, str) else None
    if not ports:
        have = sorted(c for c in power_records(model) if c)
        raise src.error(path + ("component",), f"no component {comp!r} that draws or gives power"
                        f"{did_you_mean(str(comp), have)} (components: {', '.join(have)})")
    if "signal" in body:
        raise src.error(path + ("signal",), "an energy_loss metric names its component, not a signal")
    from .energy import energy_input
    drive = energy_input(model.spec.components[comp])
    records = tuple(ports.values()) + ((f"{comp}.{drive}",) if drive else ())
    window = _window(src, path, body)
    return Metric(name, "energy_loss", records[0], window, doc=str(body.get("doc", "")), where=src.where(path),
                  quantity="power", unit="W", records=records)


def _window(src, path, body):
    if "window" not in body:
        return None
    w = body["window"]
    if not (isinstance(w, list) and len(w) == 2):
        raise src.error(path + ("window",), "expected a window [t1, t2] with units, e.g. [13 s, 23 s]")
    try:
        window = tuple(to_si(v, "time") for v in w)
    except ValueError as exc:
        raise src.error(path + ("window",), str(exc)) from None
    if not 0 <= window[0] < window[1]:
        raise src.error(path + ("window",), f"the window must run forward from t ≥ 0, got [{w[0]}, {w[1]}]")
    return window


def signal_names(model) -> list[str]:
    spec = model.spec
    return [*spec.outputs, *spec.inputs, *model.layout.states, *model.layout.records]


def signal_exists(model, name: str) -> bool:
    return name in set(signal_names(model))


def _quantity(model, name: str) -> str:
    from ..compile.model import signal_quantity
    sig = model.spec.outputs.get(name) or model.spec.inputs.get(name)
    q = signal_quantity(model, sig.ref if sig else name)
    return "dimensionless" if q == "any" else q


def signal_unit(model, name: str) -> tuple[str, float]:
    """(unit, SI per unit) of a signal: a declared output's or input's own unit, else the display
    unit of its quantity. Values are SI / factor, so 'bar' is exactly Pa / 1e5."""
    from ..units import si_factor
    spec = model.spec
    sig = spec.outputs.get(name) or spec.inputs.get(name)
    quantity = _quantity(model, name)
    unit = sig.unit if sig and sig.unit else display_unit(quantity)[0]
    if unit in ("", "-"):
        return "-", 1.0
    return unit, si_factor(unit)


def check_windows(metrics: dict[str, Metric], t_end: float, explicit: bool = False) -> dict[str, Metric]:
    """The metrics whose window lies within the simulated time. A window beyond the circuit's own
    t_end is an error in the file; beyond a shorter --t-end, that metric is left out, with a warning."""
    import warnings
    from ..errors import HydroWarning
    keep = {}
    for name, m in metrics.items():
        if m.window and m.window[1] > t_end * (1 + 1e-9):
            message = f"metric '{m.name}': window ends at {m.window[1]:g} s, after the simulated time {t_end:g} s"
            if not explicit:
                raise HydroError(message, m.where)
            warnings.warn(HydroWarning(message + " (--t-end): not computed", m.where))
            continue
        keep[name] = m
    return keep


def bound_quantity(m: Metric) -> tuple[str, float]:
    """The quantity a bound on metric m is written in, and SI per reported unit. Metrics reported
    in their signal's unit (steady_max, mean, ...) take that unit ('180 bar'); others bare numbers."""
    if m.kind in ("steady_max", "steady_min", "mean", "min", "max", "peak", "final"):
        return m.quantity, m.scale
    return "dimensionless", 1.0


def signals_of(metrics: dict) -> list[str]:
    """The signals the metrics read (a batch keeps only these)."""
    return list(dict.fromkeys([m.signal for m in metrics.values()] + [m.flow for m in metrics.values() if m.flow]
                              + [r for m in metrics.values() for r in m.records]))


def low_pass(t: np.ndarray, x: np.ndarray, cutoff: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth (forward-backward), on a uniform grid (eq. 30)."""
    from .filters import lowpass_filtfilt
    return lowpass_filtfilt(x, cutoff, 1.0 / (t[1] - t[0]))


class _Signals:
    """Signals of one solution in display units, each low-passed at most once per cutoff."""

    def __init__(self, sol, metrics):
        self.sol, self.t, self.raw, self.smooth = sol, sol.t, {}, {}
        self.scale = {m.signal: m.scale for m in metrics.values()}

    def __getitem__(self, name) -> np.ndarray:
        if name not in self.raw:
            self.raw[name] = self.sol[name] / self.scale[name]
        return self.raw[name]

    def low(self, name, cutoff) -> np.ndarray:
        if (name, cutoff) not in self.smooth:
            self.smooth[name, cutoff] = low_pass(self.t, self[name], cutoff)
        return self.smooth[name, cutoff]


def evaluate(sol, metrics: dict[str, Metric]) -> dict[str, float]:
    """Every declared metric of one solution, in its display unit."""
    sig, t, out = _Signals(sol, metrics), sol.t, {}
    for m in metrics.values():
        w = (t >= m.window[0]) & (t <= m.window[1]) if m.window else np.ones(t.size, bool)
        if not w.any():
            raise HydroError(f"metric '{m.name}': no output sample in its window", m.where)
        value = float(_KIND[m.kind](sig, m, t, sig[m.signal], w))
        if not np.isfinite(value):
            raise HydroError(f"metric '{m.name}' is {value} ({m.signal} is not finite in its window): "
                             "the simulation left physics", m.where)
        out[m.name] = value
    return out


def _oscillation(sig, m, t, x, w):
    osc = x - sig.low(m.signal, m.cutoff)
    return np.trapezoid(osc[w] ** 2, t[w])


NO_STEP = 1e-6   # (chosen) a change below this fraction of the signal's largest value is rounding, not a step


def _step(m, x, w) -> float:
    """x_end - x_start over the window; 0 (and said) where that is rounding: a velocity at rest
    that ends at 6e-17 m/s would otherwise make any ripple an overshoot of thousands."""
    import warnings
    from ..errors import HydroWarning
    step = float(x[w][-1] - x[w][0])
    if abs(step) <= NO_STEP * float(np.abs(x).max(initial=0.0)) or step == 0:
        warnings.warn(HydroWarning(f"metric '{m.name}' ({m.kind}): '{m.signal}' makes no step in its window "
                                   "(start and end differ by rounding only); reported as 0", m.where), stacklevel=2)
        return 0.0
    return step


def _overshoot(sig, m, t, x, w):
    xw = x[w]
    step = _step(m, x, w)
    if step == 0:
        return 0.0
    return max(0.0, (xw.max() - xw[-1]) / step if step > 0 else (xw[-1] - xw.min()) / -step)


def _settling(sig, m, t, x, w):
    xw, tw = x[w], t[w]
    if _step(m, x, w) == 0:
        return 0.0
    band = m.band * abs(xw[-1] - xw[0])
    outside = np.nonzero(np.abs(xw - xw[-1]) > band)[0]
    return 0.0 if outside.size == 0 else float(tw[min(outside[-1] + 1, tw.size - 1)] - tw[0])


def _energy(sig, m, t, x, w):
    p, q = sig.sol[m.signal], sig.sol[m.flow]       # SI: W = Pa · m³/s
    return np.trapezoid(p[w] * q[w], t[w]) / 1e3


def _energy_loss_kind(sig, m, t, x, w):
    total = sum(sig.sol[r] for r in m.records)          # SI: W
    return np.trapezoid(total[w], t[w]) / 1e3


_KIND = {
    "oscillation": _oscillation,
    "steady_max": lambda sig, m, t, x, w: sig.low(m.signal, m.cutoff)[w].max(),
    "steady_min": lambda sig, m, t, x, w: sig.low(m.signal, m.cutoff)[w].min(),
    "mean": lambda sig, m, t, x, w: x[w].mean(),
    "min": lambda sig, m, t, x, w: x[w].min(),
    "max": lambda sig, m, t, x, w: x[w].max(),
    "peak": lambda sig, m, t, x, w: np.abs(x[w]).max(),
    "final": lambda sig, m, t, x, w: x[w][-1],
    "energy_loss": _energy_loss_kind,
    "overshoot": _overshoot,
    "settling_time": _settling,
    "integral": lambda sig, m, t, x, w: np.trapezoid(x[w], t[w]),
    "energy": _energy,
}


def solution_metrics(sol, metrics: dict[str, Metric] | None = None) -> dict[str, float]:
    return evaluate(sol, read_metrics(sol.model) if metrics is None else metrics)
