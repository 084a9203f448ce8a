"""Measured experiments bound to a circuit: data columns drive its inputs and meet its outputs."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import HydroError
from ..filters import savgol_slope, worst_spike
from ...compile.model import signal_quantity
from ...read.data import read_data
from ...units import QUANTITIES, _dims, angle_power


@dataclass
class Experiment:
    name: str
    path: str
    t: np.ndarray                                  # sample times [s]
    inputs: dict[str, tuple[np.ndarray, np.ndarray]]  # drive the circuit (SI, finite samples)
    outputs: dict[str, np.ndarray]                 # compared (SI at t; NaN = missing)
    ignored: list[str] = field(default_factory=list)
    derived: set = field(default_factory=set)     # inputs made from another column (v from s)
    # output -> the RMS error [SI] the measured inputs' noise alone leaves in it (calibrate/inputs.py):
    # a residual at that level is the inputs', not an effect's
    input_floor: dict = field(default_factory=dict)
    _tables: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def t_end(self) -> float:
        return float(self.t[-1])

    def table(self, model) -> np.ndarray:
        """The input table these data make for `model` (simulate.input_table), made once: the
        samples never change after loading, and every fit simulates them again."""
        from ...solve.simulate import input_table
        key = tuple(model.layout.inputs.items())
        if key not in self._tables:
            self._tables[key] = input_table(model, model.theta(), self.inputs)
        return self._tables[key]


def derivative(t: np.ndarray, x: np.ndarray, window_s: float = 0.1) -> np.ndarray:
    """dx/dt of a sampled signal: Savitzky-Golay (quadratic) on a uniform resampling, because a raw
    difference of a position sensor's quantisation steps gives a velocity made of spikes."""
    ok = np.isfinite(x)
    t_ok, x_ok = t[ok], x[ok]
    dt = float(np.median(np.diff(t_ok)))
    grid = np.arange(t_ok[0], t_ok[-1] + 0.5 * dt, dt)
    n = max(5, int(round(window_s / dt)) | 1)
    if grid.size <= n:
        return np.interp(t, t_ok, np.gradient(x_ok, t_ok))
    d = savgol_slope(np.interp(grid, t_ok, x_ok), n, dt)
    return np.interp(t, grid, d)


def load_experiment(model, path) -> Experiment:
    spec, raw = model.spec, read_data(path)
    path = Path(path)
    t = raw["time"][1]
    used, inputs, outputs, derived = {"time"}, {}, {}, set()
    for name, sig in spec.inputs.items():
        if name in raw:
            _same_dimension(path, name, raw[name][0], sig.unit)
            ok = np.isfinite(raw[name][1])
            inputs[name] = (t[ok], raw[name][1][ok])
            used.add(name)
        elif sig.derivative_of and sig.derivative_of in raw:
            inputs[name] = (t, derivative(t, raw[sig.derivative_of][1]))
            used.add(sig.derivative_of)
            derived.add(name)
        elif _driven_by_data_only(model, sig):
            col = sig.derivative_of or name
            raise HydroError(f"missing column '{col}': it drives the input '{name}', which nothing else drives",
                             f"{path}:1")
    for name, sig in spec.outputs.items():
        if name in raw:
            q = signal_quantity(model, sig.ref)
            _check_unit(path, name, raw[name][0], q)
            outputs[name] = raw[name][1]
            used.add(name)
    if not outputs:
        raise HydroError(f"no column matches the circuit's outputs ({', '.join(spec.outputs) or 'none declared'})",
                         f"{path}:1")
    for name in sorted(used - {"time"}):
        _refuse_spike(path, raw, name)
    ignored = [n for n in raw if n not in used and n not in spec.inputs]
    return Experiment(path.stem, str(path), t, inputs, outputs, ignored, derived)


def _refuse_spike(path, raw, name) -> None:
    """A sample the record's own noise cannot explain (a torn field, a sensor's glitch) would be
    fitted as if it were the machine: refused at its line, with what to do about it."""
    unit, x = raw[name]
    spike = worst_spike(x)
    if spike is None:
        return
    k, ratio = spike
    from ...units import si_factor
    shown = x[k] / (1.0 if unit in ("", "-") else si_factor(unit))
    raise HydroError(f"column '{name}': {shown:.6g} {unit} at {raw['time'][1][k]:.6g} s is an outlier, "
                     f"{ratio:.3g} times the record's own scatter about its neighbours: a glitch, not the "
                     "machine; correct the field or leave it empty (a missing value)", f"{path}:{raw.lines[k]}")


def _driven_by_data_only(model, sig) -> bool:
    """An input net with no component driving it (the controller drives u_ref without data)."""
    return not any(model.spec.components[c].port(p).role == "out" for c, p in model.spec.nets.get(sig.ref, []))


def _check_unit(path, column, unit, quantity):
    if quantity in QUANTITIES:
        _same_dimension(path, column, unit, QUANTITIES[quantity][0], quantity.replace("_", " "))


def _same_dimension(path, column, unit, declared, what=None):
    """The column's unit measures what the circuit declares (bar vs mm is an error, bar vs Pa is not)."""
    if declared in ("", "-", None):
        return
    bare = lambda u: u if u not in ("", "-") else "dimensionless"  # noqa: E731
    if _dims(bare(unit)) != _dims(bare(declared)):
        raise HydroError(f"column '{column}': unit '{unit}' is not a {what or 'quantity in ' + declared}", f"{path}:1")
    if angle_power(f"1 {bare(unit)}") != angle_power(f"1 {bare(declared)}"):   # see units.angle_rule
        raise HydroError(f"column '{column}': unit '{unit}' and '{declared}' differ by an angle (pint would read a "
                         "revolution as a radian, 2π off); name the angle: rev/s, rpm, rad/s, cm^3/rev", f"{path}:1")


def load_experiments(model, paths) -> list[Experiment]:
    if not paths:
        raise HydroError("give at least one data file")
    return [load_experiment(model, p) for p in paths]
