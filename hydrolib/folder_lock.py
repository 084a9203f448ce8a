"""An exclusive lock on an output folder while a run writes into it.

Held through an flock on `.hydro.lock`, which the kernel releases however the process ends
(kill -9 included), so a second run into the same folder is refused, never interleaved. Within one
process the lock is re-entrant (a command and the study it runs may both ask for it), counted, and
its file removed when the last holder lets go: a run that ends leaves no lock file behind.
"""
from __future__ import annotations

import os
from pathlib import Path

from .errors import HydroError

_HELD: dict[str, list] = {}   # resolved folder -> [open file, holders]


def folder_lock(folder: Path):
    """Lock `folder` for this process (refused with HydroError if another process holds it)."""
    import fcntl
    key = str(Path(folder).resolve())
    if key in _HELD:
        _HELD[key][1] += 1
        return _HELD[key][0]
    fh = open(Path(folder) / ".hydro.lock", "a+")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.seek(0)
        other = fh.read().strip() or "another process"
        fh.close()
        raise HydroError(f"another hydro run ({other}) is writing into this folder; wait for it, or give "
                         "another --out", str(folder)) from None
    fh.seek(0)
    fh.truncate()
    fh.write(f"pid {os.getpid()}")
    fh.flush()
    _HELD[key] = [fh, 1]
    return fh


def release(fh) -> None:
    """Let go of one hold on the folder whose lock file `fh` is; the last removes the file."""
    for key, held in list(_HELD.items()):
        if held[0] is fh:
            held[1] -= 1
            if held[1] == 0:
                del _HELD[key]
                Path(fh.name).unlink(missing_ok=True)   # removed while still held
                fh.close()
            return


def release_all() -> None:
    """Let go of every lock this process holds (a command that ends)."""
    while _HELD:
        fh, _ = _HELD.popitem()[1]
        Path(fh.name).unlink(missing_ok=True)
        fh.close()
