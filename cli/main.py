"""`hydro`: the command line. Each command is one thin file over one library call, registered on
cli/app.py's `app`; importing this module imports them all."""
from __future__ import annotations

from . import (components_cmd, simulate_cmd, size_cmd, optimize_cmd, calibrate_cmd, report_cmd,  # noqa: F401
               show_code_cmd, linearize_cmd, robustness_cmd, export_cmd, schema_cmd, migrate_cmd)   # in --help's order
from .app import app  # noqa: F401  (what the tests and scripts invoke)


def main() -> None:
    """Usage errors (a missing argument, a bad option) as one line 'error: ...' and exit 2."""
    import sys

    try:   # the click that typer runs on: its own vendored copy in typer ≥ 0.24, else click
        from typer._click import exceptions as click
    except ImportError:  # pragma: no cover - older typer
        import click.exceptions as click
    try:
        code = app(standalone_mode=False)   # an Exit inside a command comes back as its code
    except click.UsageError as exc:
        hint = f" (see hydro {exc.ctx.command.name} --help)" if exc.ctx and exc.ctx.command.name else ""
        print(f"error: {exc.format_message()}{hint}", file=sys.stderr)
        raise SystemExit(2)
    except click.ClickException as exc:
        print(f"error: {exc.format_message()}", file=sys.stderr)
        raise SystemExit(2)
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        raise SystemExit(130)
    raise SystemExit(code if isinstance(code, int) else 0)
