"""Where hydro keeps what it makes once and reads again: compiled modules, C libraries, unit answers."""
from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    """$HYDRO_CACHE_DIR, else hydro/ in the user's cache folder (XDG_CACHE_HOME or ~/.cache)."""
    root = os.environ.get("HYDRO_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "hydro")
    return Path(root)
