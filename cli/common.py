"""What every command shares: user errors as one line and exit 2, --set parsing, output folders."""
from __future__ import annotations

import functools
import json
import os
import sys
import warnings
from pathlib import Path

import typer
from rich.console import Console

from hydrolib.errors import HydroError

console = Console(stderr=True)
# piped or redirected output keeps whole table headers instead of rich's 80-column default
out = Console(width=None if sys.stdout.isatty() else 200)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """hydro's warnings as one line 'warning: FILE:LINE:COL: message'; others as Python prints them."""
    from hydrolib.errors import HydroWarning
    if issubclass(category, HydroWarning):
        print(f"warning: {message}", file=sys.stderr)
    else:
        _python_show(message, category, filename, lineno, file, line)


_python_show = warnings.showwarning


def user_errors(fn):
    """A HydroError becomes its one-line message (several lines if several errors) and exit 2."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        warnings.showwarning = _show_warning
        from hydrolib.folder_lock import release_all
        try:
            check_json_path(kwargs.get("json_"))   # before the work, not after it
            check_not_an_input(kwargs)
            return fn(*args, **kwargs)
        except HydroError as exc:
            for line in str(exc).splitlines():
                print(f"error: {line}", file=sys.stderr)
            raise typer.Exit(2)
        except OSError as exc:   # a path the user gave: a folder as --json, read-only --out, too long
            where = f"{exc.filename}: " if exc.filename else ""
            print(f"error: {where}cannot write or read ({exc.strerror or exc})", file=sys.stderr)
            raise typer.Exit(2)
        finally:
            release_all()
    return wrapper


def check_not_an_input(kwargs) -> None:
    """No file a run writes (--json, --fmu) may be a file it reads (the circuit, the data): a
    slip of the shell would overwrite the input with the result."""
    inputs = [kwargs.get("circuit"), *(kwargs.get("data") or [])]
    inputs = {Path(p).resolve(): p for p in inputs if p is not None and Path(p).exists()}
    for option, path in (("--json", kwargs.get("json_")), ("--fmu", kwargs.get("fmu"))):
        if path is not None and Path(path).resolve() in inputs:
            raise HydroError(f"{option} names an input of this run ({inputs[Path(path).resolve()]}); "
                             "give another file, the input is not overwritten", str(path))


def parse_sets(items: list[str] | None) -> dict[str, str]:
    sets = {}
    for item in items or []:
        if "=" not in item:
            raise HydroError(f"--set expects NAME=VALUE, got '{item}'")
        k, v = item.split("=", 1)
        sets[k.strip()] = v.strip()
    return sets


def out_dir(explicit: Path | None, circuit_name: str, sub: str = "") -> Path:
    d = explicit or Path("out") / circuit_name / sub
    if d.exists() and not d.is_dir():
        raise HydroError("--out is a file, not a folder", str(d))
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HydroError(f"cannot make the output folder ({exc.strerror})", str(d)) from None
    if not os.access(d, os.W_OK):
        raise HydroError("the output folder is not writable", str(d))
    from hydrolib.folder_lock import folder_lock
    folder_lock(d)   # held until the command ends (user_errors lets it go): a second run is refused
    return d


def check_json_path(path: Path | None) -> None:
    """--json names a file, not a folder (checked before the run, not after it). Its folder is made
    when missing, as scripts write `--out DIR --json DIR/r.json` before DIR exists."""
    if path is not None and Path(path).is_dir():
        raise HydroError("--json is a folder; give a file name", str(path))


def write_json(path: Path | None, payload: dict) -> None:
    """JSON for scripts: strict (NaN and inf are refused, never written as invalid JSON)."""
    if path:
        check_json_path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            text = json.dumps(payload, indent=2, allow_nan=False)
        except ValueError:
            raise HydroError("the result holds a non-finite number (NaN or inf); nothing written", str(path)) from None
        try:
            with open(path, "w") as fh:   # /dev/full fails at write or at close: both name the file
                fh.write(text + "\n")
        except OSError as exc:
            raise HydroError(f"cannot write --json ({exc.strerror or exc})", str(path)) from None
