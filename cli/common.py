"""What every command shares: user errors as one line and exit 2, --set parsing, output folders."""
from __future__ import annotations

import functools
import json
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
        try:
            return fn(*args, **kwargs)
        except HydroError as exc:
            for line in str(exc).splitlines():
                print(f"error: {line}", file=sys.stderr)
            raise typer.Exit(2)
    return wrapper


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
    d.mkdir(parents=True, exist_ok=True)
    return d


def write_json(path: Path | None, payload: dict) -> None:
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(payload, indent=2) + "\n")
