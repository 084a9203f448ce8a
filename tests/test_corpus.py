"""The hostile-input corpus (tests/corpus/cases.json, made by tests/corpus/make_corpus.py).

Every case runs the real command-line entry point and must end in one of two ways: exit 2 (exit
1 for `size --check`) with only `error:`/`warning:` lines on stderr, or exit 0 with finite
results. Never a traceback, never NaN written with exit 0, never longer than the bound.
"""
import base64
import contextlib
import io
import json
import math
import os
import signal
import sys
from pathlib import Path

import pytest

from cli.main import main

CASES = json.loads((Path(__file__).parent / "corpus" / "cases.json").read_text())
BOUND_S = 120


def _strict(text: str):
    def refuse(name):
        raise ValueError(f"{name} in JSON")
    return json.loads(text, parse_constant=refuse)


def _has_nan_values(path: Path) -> bool:
    """A NaN (or inf) among the values of a results file (its header may hold any names)."""
    lines = path.read_text().splitlines()[1:]
    return any(field.strip().lower() in ("nan", "inf", "-inf") for ln in lines for field in ln.split(","))


def _timeout(signum, frame):
    raise TimeoutError(f"case ran longer than {BOUND_S} s")


def run_case(c, folder: Path):
    for name, text in c["files"].items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(text)
    for name, data in c["binary"].items():
        (folder / name).write_bytes(base64.b64decode(data))
    out, err = io.StringIO(), io.StringIO()
    cwd, argv = os.getcwd(), sys.argv
    os.chdir(folder)
    sys.argv = ["hydro", *c["args"]]
    old = signal.signal(signal.SIGALRM, _timeout)
    signal.alarm(BOUND_S)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main()
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
        os.chdir(cwd)
        sys.argv = argv
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("c", CASES, ids=[f"{c['group']}-{c['name']}" for c in CASES])
def test_hostile_input(tmp_path, c):
    code, out, err = run_case(c, tmp_path)
    assert "Traceback" not in err + out
    assert code == c["expect"], (code, err)       # valid input runs; broken input is refused
    assert c.get("says", "") in err + out, err     # and says why, where the case names the words
    for name in c.get("absent", []):
        assert not (tmp_path / name).exists(), f"{name} was left behind"
    if c.get("errors") is not None:                 # one mistake, one error line: no cascade
        assert sum(ln.startswith("error:") for ln in err.splitlines()) == c["errors"], err
    if code != 0:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert lines and all(ln.startswith(("error:", "warning:")) for ln in lines), err
        assert any(ln.startswith("error:") for ln in lines), err
        return
    for f in tmp_path.rglob("*.json"):
        if f.name in c["files"] or str(f.relative_to(tmp_path)) in c["files"]:
            continue
        _strict(f.read_text())
    for f in tmp_path.rglob("results.csv"):
        assert not _has_nan_values(f), f
    for f in tmp_path.rglob("*.calibrated.yaml"):   # a file name cannot inject lines into its header
        header = [ln for ln in f.read_text().splitlines() if not ln.startswith("#")]
        assert not any(ln.startswith("name: injected") for ln in header), f
    for f in tmp_path.rglob("summary.json"):
        summary = _strict(f.read_text())
        assert all(math.isfinite(m["value"]) for m in summary["metrics"].values())
