"""What a component's design rules and checks need, in a module that imports nothing above it:
a rule's result, the exception a rule raises when it cannot run, a value of a circuit section in
SI at its file:line, the nearest valid name, and the time span of a violation.

Components import these at the top of their files; `sizing`, `validity` and the circuit loader
use them too, so no component reaches back into the modules that load it (no import cycle).
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass

import numpy as np

from .units import fmt, to_si


@dataclass
class Result:
    """One design rule's answer: the required value, and the declared one it is judged against."""
    value: float
    quantity: str
    equation: str
    declared: float | None = None
    ok: bool | None = None
    what: str = ""
    kind: str = "value"       # "min": declared ≥ value passes, "max": declared ≤ value, "value": ≈ 2 %

    def as_json(self, unit) -> dict:
        return {"value": float(self.value), "unit": unit, "display": fmt(self.value, self.quantity),
                "equation": self.equation, "declared": None if self.declared is None else float(self.declared),
                "ok": None if self.ok is None else bool(self.ok), "what": self.what, "kind": self.kind}


class Missing(Exception):
    """A rule cannot run: an input is not in the sizing section, or a fact is not (yet) provided."""


def si_at(src, path, value, quantity: str) -> float:
    """A value of a circuit section in SI; a bad one is an error at its file:line."""
    try:
        return to_si(value, quantity)
    except ValueError as exc:
        raise src.error(path, str(exc)) from None


def did_you_mean(word: str, options) -> str:
    close = difflib.get_close_matches(str(word), [str(o) for o in options], n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def spans(t: np.ndarray, bad: np.ndarray) -> tuple[float, float]:
    """First and last time of a violation."""
    i = np.nonzero(bad)[0]
    return float(t[i[0]]), float(t[i[-1]])
