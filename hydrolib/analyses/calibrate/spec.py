"""The circuit's `calibration:` section (and `--fit` overrides) in SI, every error at its line."""
from __future__ import annotations

from dataclasses import dataclass, field

from ...read.circuit import si_at
from ...errors import HydroError
from ...units import to_si
from .fit import FitParam, check_bounds


# the section's keys: what they hold (the reference in docs/ is made from this)
SETTINGS = {"fit": "NAME: {min, max}: the parameters fitted (circuit parameters or component.param), with units",
            "noise": "OUTPUT: sigma: the sensor noise of a declared output, in its unit (else estimated from the data)",
            "starts": "whole number ≥ 1 (default 3): starts of each fit",
            "seed": "whole number ≥ 0 (default 0): the starts' seed",
            "threshold": "number > 0 (default 10): the BIC drop an effect must bring to be taken"}


@dataclass
class CalibrationSpec:
    params: list[FitParam]
    noise: dict[str, float] = field(default_factory=dict)   # declared σ per output [SI]
    starts: int = 3
    seed: int = 0
    threshold: float = 10.0


def not_fittable(model, name) -> str:
    """Why calibration cannot fit `name` ("" if it can): no component reads it, or it fixes the
    circuit's structure when it compiles."""
    spec = model.spec
    if name in spec.parameters and not model.layout.bindings.get(name):
        return f"circuit parameter '{name}' is read by no component: fitting it would move nothing"
    fixed = spec.fixed_at_compile(name)
    return f"calibration cannot fit it: {fixed}" if fixed else ""


def declared(model, name):
    """(quantity, lo, hi, value) of a circuit or qualified parameter; None if there is none."""
    lay, spec = model.layout, model.spec
    if name in spec.parameters:
        quals = lay.bindings.get(name, [])
        lo = max([lay.params[q].lo for q in quals if q in lay.params] or [float("-inf")])
        hi = min([lay.params[q].hi for q in quals if q in lay.params] or [float("inf")])
        return spec.parameters[name].quantity, lo, hi, spec.parameters[name].value
    if name in lay.params:
        p = lay.params[name]
        return p.quantity, p.lo, p.hi, lay.theta0[lay.param_index[name]]
    return None


def read_calibration_spec(model, fit_options: list[str] | None = None) -> CalibrationSpec:
    spec = model.spec
    src, sec = spec.source, spec.sections.get("calibration") or {}
    if not isinstance(sec, dict):
        raise src.error(("calibration",), "expected a mapping")
    unknown = set(sec) - set(SETTINGS)
    if unknown:
        from ...rules import did_you_mean
        k = sorted(unknown)[0]
        raise src.error(("calibration", k), f"unknown calibration setting '{k}'{did_you_mean(k, SETTINGS)}; "
                        f"settings: {', '.join(SETTINGS)}")
    fits = sec.get("fit") or {}
    if not isinstance(fits, dict):
        raise src.error(("calibration", "fit"), "expected a mapping NAME: {min: ..., max: ...}")
    section = {}
    for name, body in fits.items():
        where = ("calibration", "fit", name)
        d = declared(model, name)
        if d is None:
            raise src.error(where, f"'{name}' is not a circuit parameter or a component parameter")
        if not_fittable(model, name):
            raise src.error(where, not_fittable(model, name))
        if not isinstance(body, dict) or not {"min", "max"} <= set(body):
            raise src.error(where, f"fit '{name}' needs {{min: ..., max: ...}}")
        q, lo_d, hi_d, value = d
        lo, hi = si_at(src, where + ("min",), body["min"], q), si_at(src, where + ("max",), body["max"], q)
        p = FitParam(name, q, lo, hi, min(max(value, lo), hi))
        check_bounds(p, lo_d, hi_d, src.where(where))
        section[name] = p
    params = list(section.values()) if fit_options is None else [_option(model, o, section) for o in fit_options]
    noise = {}
    if not isinstance(sec.get("noise") or {}, dict):
        raise src.error(("calibration", "noise"), "expected a mapping OUTPUT: sigma")
    for name, value in (sec.get("noise") or {}).items():
        if name not in spec.outputs:
            raise src.error(("calibration", "noise", name), f"'{name}' is not a declared output")
        from ...compile.model import signal_quantity
        noise[name] = si_at(src, ("calibration", "noise", name), value, signal_quantity(model, spec.outputs[name].ref))
    return CalibrationSpec(params, noise, _whole(src, sec, "starts", 3, 1), _whole(src, sec, "seed", 0, 0),
                           _positive(src, sec, "threshold", 10.0))


def _whole(src, sec, key, default, low) -> int:
    v = sec.get(key, default)
    if not isinstance(v, int) or isinstance(v, bool) or v < low:
        raise src.error(("calibration", key), f"'{key}' must be a whole number ≥ {low}, got {v!r}")
    return v


def _positive(src, sec, key, default) -> float:
    import math
    v = sec.get(key, default)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not (math.isfinite(v) and v > 0):
        raise src.error(("calibration", key), f"'{key}' must be a positive number, got {v!r}")
    return float(v)


def _option(model, text: str, section: dict) -> FitParam:
    """--fit NAME or NAME=LO:HI (values with units, or bare SI)."""
    name, _, rng = text.partition("=")
    name = name.strip()
    d = declared(model, name)
    if d is None:
        raise HydroError(f"--fit {text}: '{name}' is not a circuit parameter or a component parameter")
    if not_fittable(model, name):
        raise HydroError(f"--fit {text}: {not_fittable(model, name)}")
    q, lo_d, hi_d, value = d
    if rng:
        try:
            lo, hi = (to_si(x.strip(), q, allow_bare=True) for x in rng.split(":"))
        except ValueError as exc:
            raise HydroError(f"--fit {text}: {exc} (expected NAME=LO:HI)") from None
    elif name in section:
        return section[name]
    elif all(map(lambda x: abs(x) < float("inf"), (lo_d, hi_d))):
        lo, hi = lo_d, hi_d
    else:
        raise HydroError(f"--fit {text}: give a range, NAME=LO:HI")
    p = FitParam(name, q, lo, hi, min(max(value, lo), hi))
    check_bounds(p, lo_d, hi_d, f"--fit {text}")
    return p
