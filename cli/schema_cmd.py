"""hydro schema [--out FILE]: the circuit format as a JSON Schema, for an editor's YAML support."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from .common import user_errors
from .app import app


@app.command()
@user_errors
def schema(
    out_: Optional[Path] = typer.Option(None, "--out", help="write the schema to this file (default: print it)"),
):
    """The circuit format as a JSON Schema (draft 2020-12), made from the component registry: an
    editor's YAML support completes and checks a circuit as it is typed."""
    from hydrolib.results.schema import circuit_schema

    text = json.dumps(circuit_schema(), indent=1, ensure_ascii=False) + "\n"
    if out_ is None:
        print(text, end="")
        return
    tmp = out_.with_name(out_.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(out_)
    print(f"schema in {out_}")
