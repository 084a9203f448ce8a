"""Result files for scripts: strict JSON (no NaN or inf, which are not JSON), written atomically."""
from __future__ import annotations

import json
import os
from pathlib import Path

from .errors import HydroError


def write_json(path: Path, payload) -> Path:
    """Write payload as JSON beside, then rename: an interrupted run never leaves half a file, and a
    non-finite number is refused (a user error or a failed run, never silently written)."""
    path = Path(path)
    try:
        text = json.dumps(payload, indent=2, allow_nan=False)
    except ValueError:
        where = first_nonfinite(payload)
        raise HydroError(f"the result {where} is not a finite number (NaN or inf); the file was not written",
                         str(path)) from None
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text + "\n")
    tmp.replace(path)
    return path


def first_nonfinite(x, path="") -> str:
    """The key path of the first NaN or inf in a JSON-like payload ('' if none)."""
    import math
    if isinstance(x, float) and not math.isfinite(x):
        return path or "(top)"
    items = x.items() if isinstance(x, dict) else enumerate(x) if isinstance(x, (list, tuple)) else ()
    for k, v in items:
        found = first_nonfinite(v, f"{path}.{k}" if path else str(k))
        if found:
            return found
    return ""
