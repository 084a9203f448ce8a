"""The `hydro` application object the commands register on (cli/main.py imports them all)."""
from __future__ import annotations

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="hydro: declare, size, simulate, optimise, calibrate and report electro-hydraulic circuits (Bak & Hansen 2013).")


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
