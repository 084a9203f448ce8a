"""One reading of the whole circuit: every section a command may read (metrics, sizing, optimize,
calibration, robustness, ratings) is read when the circuit is loaded, by every command, so a typo
in any of them is refused by `hydro simulate` as by the one command that uses it, all of a file's
sections' errors together, one line each."""
from __future__ import annotations

from ..errors import HydroError


def section_errors(model) -> list[HydroError]:
    """The first error of each section the circuit declares ([] where every one reads)."""
    from .metrics import read_metrics
    spec, errors = model.spec, []
    metrics = _read(errors, lambda: read_metrics(model))
    readers = {"sizing": _sizing, "optimize": lambda m: _optimize(m, metrics),
               "calibration": _calibration, "robustness": lambda m: _robustness(m, metrics), "ratings": _ratings}
    for section, read in readers.items():
        if metrics is None and section in ("optimize", "robustness"):
            continue   # they name metrics: with the metrics' error reported, theirs would cascade
        if spec.sections.get(section) is not None:
            _read(errors, lambda read=read: read(model))
    return errors


def _read(errors, read):
    try:
        return read()
    except HydroError as exc:
        errors.extend(getattr(exc, "errors", [exc]))
        return None


def _sizing(model):
    from .sizing import read_sizing
    return read_sizing(model.spec)


def _optimize(model, metrics):
    from .optimize.problem import read_optimize_spec
    return read_optimize_spec(model.spec, metrics)


def _calibration(model):
    from .calibrate.spec import read_calibration_spec
    return read_calibration_spec(model)


def _robustness(model, metrics):
    from .robustness import read_robustness_spec
    return read_robustness_spec(model, metrics)


def _ratings(model):
    from .validity import read_ratings
    return read_ratings(model)
