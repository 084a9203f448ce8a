"""`hydro`: the command line. Each command is one thin file over one library call."""
from __future__ import annotations

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="hydro: declare, size, simulate, optimise, calibrate and report electro-hydraulic circuits (Bak & Hansen 2013).")

from . import components_cmd, simulate_cmd  # noqa: E402,F401

for optional in ("size_cmd", "optimize_cmd", "calibrate_cmd", "report_cmd", "show_code_cmd", "linearize_cmd",
                 "robustness_cmd", "export_cmd"):
    try:
        __import__(f"cli.{optional}")
    except ModuleNotFoundError as exc:  # a command not written yet
        if exc.name != f"cli.{optional}":
            raise


def _version(value: bool) -> None:
    if value:
        from importlib import metadata
        try:
            print(f"hydro {metadata.version('hydro')}")
        except metadata.PackageNotFoundError:
            print("hydro (not installed)")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="print the version and exit")) -> None:
    """hydro: declare, size, simulate, optimise, calibrate and report electro-hydraulic circuits."""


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
