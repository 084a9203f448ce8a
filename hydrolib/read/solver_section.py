"""The circuit's `solver:` section: how accurately and how densely a run of it is computed; and its
`phases:`, the named stretches of its duty cycle that the energy audit reports apart.

    solver:
      rtol: 1e-6                 # relative tolerance of every state (default 5e-6)
      atol: {pressure: 1 Pa}     # absolute tolerance by the quantity a state stores
      output_rate: 100 Hz        # samples written per second (default 1000 Hz)
      h_max: 0.05 s              # longest step, so that no input feature is stepped over

Every key is optional; without the section a run takes the defaults that bench/ measured on the
crane (solve/simulate.SolverOptions, component.state's tolerances).
"""
from __future__ import annotations

import math

from ..errors import HydroError
from ..rules import did_you_mean
from ..units import QUANTITIES, to_si

KEYS = {"rtol": "dimensionless", "atol": None, "output_rate": "frequency", "h_max": "time"}
LIMITS = {"rtol": (1e-12, 1e-2), "output_rate": (1e-3, 1e6), "h_max": (1e-9, 1e4)}


def check_output_rate(rate: float | None) -> None:
    """A command's --output-rate within the range the section's `output_rate` has."""
    lo, hi = LIMITS["output_rate"]
    if rate is not None and not lo <= rate <= hi:
        raise HydroError(f"--output-rate must be a rate in Hz from 1e-3 to 1e6, got {rate:g}")


def read_solver(builder, body) -> dict:
    """{rtol, output_rate, h_max: SI, atol: {quantity: SI}} of what the section gives (errors at
    their lines through the builder)."""
    if body is None:
        return {}
    path = ("solver",)
    if not isinstance(body, dict):
        builder.err(path, "solver is a mapping: rtol, atol {QUANTITY: value}, output_rate, h_max")
        return {}
    out = {}
    for key, value in body.items():
        if key not in KEYS:
            builder.err(path + (key,), f"unknown solver setting '{key}'{did_you_mean(key, KEYS)}; "
                                       f"settings: {', '.join(KEYS)}")
        elif key == "atol":
            out["atol"] = _atol(builder, value, path + (key,))
        else:
            x = _value(builder, value, KEYS[key], path + (key,))
            lo, hi = LIMITS[key]
            if x is not None and not lo <= x <= hi:
                builder.err(path + (key,), f"{key} must lie in [{lo:g}, {hi:g}] (SI), got {x:g}")
            elif x is not None:
                out[key] = x
    return out


def _atol(builder, body, path) -> dict:
    if not isinstance(body, dict):
        builder.err(path, "atol is a mapping QUANTITY: value, e.g. {pressure: 1 Pa, length: 1e-9 m}")
        return {}
    out = {}
    for quantity, value in body.items():
        if quantity not in QUANTITIES:
            builder.err(path + (quantity,), f"'{quantity}' is not a quantity{did_you_mean(quantity, QUANTITIES)}")
            continue
        x = _value(builder, value, quantity, path + (quantity,))
        if x is not None and not x > 0:
            builder.err(path + (quantity,), f"an absolute tolerance is above 0, got {value!r}")
        elif x is not None:
            out[quantity] = x
    return out


def _value(builder, value, quantity, path):
    try:
        x = to_si(value, quantity)
    except ValueError as exc:
        builder.err(path, str(exc))
        return None
    if not math.isfinite(x):
        builder.err(path, f"expected a finite value, got {value!r}")
        return None
    return x


def read_phases(builder, body, is_name) -> dict[str, tuple[float, float]]:
    """`phases: {lift: [0 s, 6 s], lower: [6 s, 12 s]}`: named windows of the cycle [s] (is_name:
    the circuit's check of a plain identifier)."""
    if body is None:
        return {}
    if not isinstance(body, dict):
        builder.err(("phases",), "phases is a mapping NAME: [start, end], e.g. {lift: [0 s, 6 s]}")
        return {}
    out = {}
    for name, w in body.items():
        path = ("phases", name)
        if not is_name(name) or name == "cycle":
            builder.err(path, "a phase's name is a plain identifier, and not 'cycle' (the whole run's)")
        elif not (isinstance(w, list) and len(w) == 2):
            builder.err(path, "expected a window [start, end] with units, e.g. [0 s, 6 s]")
        else:
            a, b = (_value(builder, v, "time", path + (i,)) for i, v in enumerate(w))
            if a is not None and b is not None and not 0 <= a < b:
                builder.err(path, f"a phase runs forward from t ≥ 0, got [{w[0]}, {w[1]}]")
            elif a is not None and b is not None:
                out[name] = (a, b)
    return out
