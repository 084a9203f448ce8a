"""Units at the edges: parse `"210 bar"` into SI, format SI for people. SI everywhere inside.

pint does the parsing and dimensional checks; this module only names the quantities hydro uses.
"""
from __future__ import annotations

import math
import re
from functools import lru_cache

# quantity -> (SI unit, display unit, example)
QUANTITIES: dict[str, tuple[str, str, str]] = {
    "dimensionless": ("", "", "3"),
    "pressure": ("Pa", "bar", "210 bar"),
    "flow": ("m^3/s", "l/min", "100 l/min"),
    "flow_coefficient": ("m^3/s/Pa^0.5", "m^3/s/Pa^0.5", "2e-6 m^3/s/Pa^0.5"),
    "leakage_coefficient": ("m^3/s/Pa", "l/min/bar", "0.01 l/min/bar"),
    "length": ("m", "mm", "125 mm"),
    "area": ("m^2", "cm^2", "122.7 cm^2"),
    "volume": ("m^3", "l", "1.5 l"),
    "mass": ("kg", "kg", "5000 kg"),
    "inertia": ("kg*m^2", "kg*m^2", "80000 kg*m^2"),
    "force": ("N", "kN", "580 N"),
    "stiffness": ("N/m", "N/m", "1e8 N/m"),
    "damping": ("N*s/m", "N*s/m", "3e6 N*s/m"),
    "velocity": ("m/s", "m/s", "0.1 m/s"),
    "acceleration": ("m/s^2", "m/s^2", "9.81 m/s^2"),
    "time": ("s", "s", "10 s"),
    "angular_frequency": ("rad/s", "rad/s", "30 rad/s"),
    "frequency": ("Hz", "Hz", "0.5 Hz"),
    "angle": ("rad", "deg", "10 deg"),
    "angular_velocity": ("rad/s", "rad/s", "0.1 rad/s"),
    "density": ("kg/m^3", "kg/m^3", "870 kg/m^3"),
    "per_length": ("1/m", "1/m", "20 1/m"),
    "flow_per_pressure": ("m^3/s/Pa", "l/min/bar", "1 l/min/bar"),
    "hydraulic_resistance": ("Pa*s/m^3", "bar/(l/min)", "0.1 bar/(l/min)"),
    "rate": ("1/s", "1/s", "10 1/s"),
    "inverse_velocity": ("s/m", "s/m", "7.4 s/m"),
    "position_integral": ("m*s", "m*s", "0.01 m*s"),
    "integral_gain": ("1/m/s", "1/m/s", "1 1/m/s"),
    "torque": ("N*m", "N*m", "250 N*m"),
    "displacement": ("m^3/rad", "cm^3/rev", "100 cm^3/rev"),
    "rotary_damping": ("N*m*s/rad", "N*m*s/rad", "0.5 N*m*s/rad"),
    "shaft_speed": ("rad/s", "rpm", "1500 rpm"),
    "temperature": ("K", "K", "60 degC"),
    "per_temperature": ("1/K", "1/K", "0.004 1/K"),
    "kinematic_viscosity": ("m^2/s", "mm^2/s", "46 mm^2/s"),
    "power": ("W", "kW", "15 kW"),
}


_NUMBER_FIRST = re.compile(r"\s*[-+]?(\d|\.\d)")


@lru_cache(maxsize=1)
def registry():
    import pint  # imported here: only loading a circuit or data pays for it

    try:   # pint's own disk cache of the parsed definitions: a third of a second on every start
        reg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # noqa: BLE001 - a cache that cannot be written must not stop a run
        reg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    reg.define("rev = revolution")   # pump and motor datasheets: cm³/rev
    return reg


MEMO_SIZE = 4000   # answers kept: a few hundred circuits' units; beyond, pint answers as before


@lru_cache(maxsize=1)
def _memo() -> dict:
    """pint's answers remembered in a file beside the compile cache, for this pint install.

    Why: pint costs about 0.3 s to import and build its registry, more than a warm crane
    simulation, and a circuit's unit strings are the same on every run. Only answers are kept,
    never errors (an error always asks pint again, for its own message)."""
    import importlib.util
    import json
    import os
    from .cache import cache_dir
    spec = importlib.util.find_spec("pint")
    origin = spec.origin if spec and spec.origin else ""
    memo = {"pint": f"{origin}:{os.stat(origin).st_mtime_ns if origin else 0}", "answers": {}, "new": False}
    path = cache_dir() / "units-memo.json"
    try:
        disk = json.loads(path.read_text())
        if disk.get("pint") == memo["pint"] and isinstance(disk.get("answers"), dict):
            memo["answers"] = disk["answers"]
    except (OSError, ValueError):
        pass
    import atexit
    atexit.register(_save_memo, path, memo)
    return memo


def _save_memo(path, memo) -> None:
    if not memo["new"]:
        return
    import json
    import os
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"pint": memo["pint"], "answers": memo["answers"]}))
        os.replace(tmp, path)   # atomic: a parallel run reads the old file or this one, never half
    except OSError:
        pass                    # a cache that cannot be written must not stop a run


def _remembered(kind: str, text: str, ask):
    """pint's answer `ask()` for (kind, text), from the memo when known."""
    memo = _memo()
    key = f"{kind}|{text}"
    if key in memo["answers"]:
        return memo["answers"][key]
    value = ask()
    if len(memo["answers"]) < MEMO_SIZE:
        memo["answers"][key] = value
        memo["new"] = True
    return value


def _key(dimensionality) -> str:
    """A dimension as comparable text: '[length]^1;[time]^-1' ('' for dimensionless)."""
    return ";".join(f"{k}^{float(v):g}" for k, v in sorted(dict(dimensionality).items()))


def _dims(unit: str) -> str:
    """The dimension of a unit ('bar', 'l/min'), as _key text."""
    return _remembered("dims", unit, lambda: _key(registry().Quantity(1, unit).dimensionality))


def text_dims(text: str) -> str:
    """The dimension of a value with its unit ('210 bar'), as _key text; pint's error if unreadable."""
    return _remembered("text_dims", text, lambda: _key(registry().Quantity(text).dimensionality))


def base_si(text: str) -> float:
    """A value with a unit in SI base units ('100 l/min' -> 0.001667)."""
    return _remembered("base", text, lambda: float(registry().Quantity(text).to_base_units().magnitude))


def unit_factor(unit: str) -> float:
    """SI per unit ('bar' -> 1e5)."""
    return _remembered("factor", unit, lambda: float(registry().Quantity(1.0, unit).to_base_units().magnitude))


def to_si(value, quantity: str, *, allow_bare: bool = False) -> float:
    """Parse `value` ("210 bar", or a number where the quantity is dimensionless) to SI.

    Raises ValueError with a message fit for the user. `allow_bare` takes a bare number as SI
    (used by `--set NAME=VALUE`, documented there).
    """
    if quantity == "any":   # a signal block's value: a bare number is SI, a value with a unit goes to SI
        return _any_to_si(value)
    si, _, example = QUANTITIES[quantity]
    if isinstance(value, bool):
        raise ValueError(f"expected a {_name(quantity)} like '{example}', got {value!r}")
    if isinstance(value, (int, float)):
        if not math.isfinite(value):   # 'nan' or 'inf' written as text reads as a number
            raise ValueError(f"'{value}' is not a finite number")
        if quantity in ("dimensionless",) or allow_bare:
            return float(value)
        raise ValueError(f"'{value}' has no unit; expected a {_name(quantity)} like '{example}'")
    if not isinstance(value, str):
        raise ValueError(f"expected a {_name(quantity)} like '{example}', got {type(value).__name__}")
    text = value.strip()
    try:
        number = float(text)
    except ValueError:
        number = None
    if number is not None:
        return to_si(number, quantity, allow_bare=allow_bare)
    if not _NUMBER_FIRST.match(text):   # 'kg' alone would read as 1 kg: a value needs its number
        raise ValueError(f"'{value}' has no number; expected something like '{example}'")
    try:
        dims = text_dims(text)
    except Exception:
        raise ValueError(f"cannot read '{value}' as a quantity; expected something like '{example}'") from None
    if dims != _dims(si or "dimensionless"):
        raise ValueError(f"'{value}' is {describe_dims(dims)}; expected a {_name(quantity)} like '{example}'")
    mag = _remembered(f"to {si}", text, lambda: float(registry().Quantity(text).to(si or "dimensionless").magnitude))
    mag *= angle_rule(value, text, quantity, hertz=True)
    if not math.isfinite(mag):
        raise ValueError(f"'{value}' is not a finite number")
    return mag


# --- angles ------------------------------------------------------------------------------------
# pint takes a radian as the number 1, so '16 cc' converts to '16 cc/rad' and '25 Hz' to '25 rad/s'
# without a word — 2π off for an engineer, who means per revolution. The rule, enforced here where
# every value is read: a quantity whose SI unit has an angle in it (a displacement per radian, a
# shaft speed in rad/s, a rotary damping per rad/s) takes a value only if its unit names that angle
# (rev, rad, deg, turn, rpm); an angular speed in Hz is revolutions (cycles) per second, as a
# tachometer's Hz is. A unit without the angle, or with one where none belongs, is refused.

def angle_power(text: str) -> float:
    """The power of the angle in a unit or a value with its unit ('cm^3/rev' -> -1, 'rpm' -> 1)."""
    return _remembered("angle", text, lambda: float(
        dict(registry().Quantity(text).to_root_units()._units).get("radian", 0)))


def _has_hertz(text: str) -> bool:
    return _remembered("hertz", text, lambda: any(
        "hertz" in name for name in dict(registry().Quantity(text)._units)))


def _si_angle(si: str) -> float:
    """The power of the angle in one of QUANTITIES' SI units ('' for a pure number: 0)."""
    return angle_power(f"1 {si}") if si else 0.0


def angle_rule(value, text: str, quantity: str, *, hertz: bool) -> float:
    """The factor the angle rule puts on pint's conversion of `text` to `quantity`'s SI unit (1, or
    2π for an angular speed in Hz when `hertz`); ValueError if the unit misses the angle."""
    si, _, example = QUANTITIES[quantity]
    want = _si_angle(si)
    got = angle_power(text)
    if got == want:
        return 1.0
    if want == 1.0 and got == 0.0 and _has_hertz(text):
        if hertz:
            return 2.0 * math.pi   # Hz on an angular speed: revolutions per second
        raise ValueError(f"'{value}': Hz is ambiguous for a {_name(quantity)}; write 'rev/s', 'rpm' or 'rad/s'")
    if got == 0.0:
        raise ValueError(f"'{value}' names no angle, but a {_name(quantity)} is "
                         f"{'per revolution or radian' if want < 0 else 'in revolutions or radians'} (pint would "
                         f"read a radian for a revolution, 2π off): write it like '{example}'")
    raise ValueError(f"'{value}' has an angle in its unit where a {_name(quantity)} has "
                     f"{'none' if want == 0 else 'another power of it'}: write it like '{example}'")


def quantity_of_text(text: str) -> str | None:
    """The quantity hydro knows a value with a unit as ('16 cm^3/rev' -> displacement, '16 cm^3' ->
    volume): the first of QUANTITIES with its dimension and its power of the angle; None if none."""
    dims, angle = text_dims(text), angle_power(text)
    for name, (si, _, _) in QUANTITIES.items():
        if dims == _dims(si or "dimensionless") and angle == _si_angle(si):
            return name
    return None


def same_quantity(a: str, b: str) -> bool:
    """Two quantities measure the same thing: one dimension and one power of the angle."""
    sa, sb = QUANTITIES[a][0], QUANTITIES[b][0]
    return a == b or (_dims(sa or "dimensionless") == _dims(sb or "dimensionless")
                      and _si_angle(sa) == _si_angle(sb))


def _any_to_si(value) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if not isinstance(value, str) or not _NUMBER_FIRST.match(value):
        raise ValueError(f"expected a number or a value with a unit, got {value!r}")
    try:
        mag = base_si(value.strip())
    except Exception:
        raise ValueError(f"cannot read '{value}' as a value with a unit") from None
    if not math.isfinite(mag):
        raise ValueError(f"'{value}' is not a finite number")
    return mag


def describe_dims(dims: str) -> str:
    """'a pressure', 'dimensionless', or the dimension itself, for a _key text."""
    for name, (si, _, _) in QUANTITIES.items():
        if si and dims == _dims(si):
            return f"a {_name(name)}"
    return "dimensionless" if dims == "" else f"of dimension {dims.replace(';', ' ')}"


def _name(quantity: str) -> str:
    return "dimensionless number" if quantity == "dimensionless" else quantity.replace("_", " ")


# display conversions kept local (no pint) so that tables and plots stay cheap
_DISPLAY = {
    "pressure": ("bar", 1e-5), "flow": ("l/min", 6e4), "length": ("mm", 1e3), "volume": ("l", 1e3),
    "force": ("kN", 1e-3), "angle": ("deg", 180 / math.pi), "area": ("cm^2", 1e4),
    "leakage_coefficient": ("l/min/bar", 6e4 * 1e5), "flow_per_pressure": ("l/min/bar", 6e4 * 1e5),
    "displacement": ("cm^3/rev", 1e6 * 2 * math.pi), "shaft_speed": ("rpm", 60 / (2 * math.pi)),
    "kinematic_viscosity": ("mm^2/s", 1e6),
}


def display_unit(quantity: str) -> tuple[str, float]:
    """(unit, factor) so that value_display = factor * value_si."""
    if quantity == "any":
        return "", 1.0
    if quantity in _DISPLAY:
        return _DISPLAY[quantity]
    return QUANTITIES[quantity][0], 1.0


def fmt(value: float, quantity: str, digits: int = 4) -> str:
    unit, k = display_unit(quantity)
    return f"{k * value:.{digits}g} {unit}".strip()


def si_unit(quantity: str) -> str:
    return "-" if quantity == "any" else QUANTITIES[quantity][0] or "-"


# --- units of values converted by a factor alone (data columns, outputs, figures) ---------------
CSV_UNIT = {"pressure": "bar", "flow": "l/min", "length": "m", "angle": "rad", "force": "N"}


def column_unit(quantity: str, override: str = "") -> tuple[str, float]:
    """(unit, factor): value_in_unit = factor * value_SI."""
    unit = override or CSV_UNIT.get(quantity) or (display_unit(quantity)[0] if quantity != "any" else "")
    if unit in ("", "-"):
        return "-", 1.0
    return unit, 1.0 / si_factor(unit)


class OffsetUnit(ValueError):
    """A unit whose zero is not SI's (degC, degF): no factor converts it, so it is refused."""


def si_factor(unit: str) -> float:
    """SI per unit, for values converted by a factor alone (data columns, outputs, figures)."""
    try:
        k = unit_factor(unit)
        zero = base_si(f"0 {unit}")
    except Exception as exc:  # pint raises its own errors for unknown or malformed units
        raise ValueError(unit) from exc
    if not math.isfinite(k):
        raise ValueError(unit)
    if zero != 0.0:   # 20 degC by its factor would be 5483 K: refused, never converted quietly
        raise OffsetUnit(f"'{unit}' does not start at SI's zero (0 {unit} = {zero:g} in SI): write it in "
                         "an absolute unit (K for a temperature)")
    return k
