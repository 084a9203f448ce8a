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
        raise HydroError("a result is not a finite number (NaN or inf); the file was not written", str(path)) from None
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text + "\n")
    tmp.replace(path)
    return path
