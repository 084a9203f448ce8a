"""Property test: every bundled circuit and data file, mutated, through the real entry point.

Mutations of values (numbers, units), types (a list, a mapping, null, text), structure (a line
deleted or duplicated) and encodings (latin-1, UTF-16, a BOM, a NUL byte). The property: exit 2
with `error:` lines only, or exit 0 with finite results — never a traceback, never NaN with exit
0, never longer than the bound (tests/test_corpus.py's runner).
"""
import math
import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from .conftest import CIRCUITS, ROOT
from .test_corpus import _has_nan_values, _strict, run_case

NAMES = sorted(p.stem for p in CIRCUITS.glob("*.yaml"))
TEXTS = {n: (CIRCUITS / f"{n}.yaml").read_text() for n in NAMES}
DATA = (ROOT / "tests" / "data" / "oring_3bar_part.csv").read_text().splitlines()
JUNK = st.sampled_from(["nan", "inf", "-1", "0", "1e30", "~", "[]", "{}", "[1, 2]", "abc", "'x'", "3 furlong",
                        "-5 bar", "0 l", "1e-300 m", "true", "\"\"", "$nope", "!!int x", "&a", "*a"])


def _mutate(text: str, i: int, how: str, junk: str) -> bytes:
    lines = text.splitlines()
    i %= len(lines)
    if how == "number":
        lines[i] = re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", junk, lines[i], count=1)
    elif how == "value":
        lines[i] = re.sub(r":\s+\S.*$", f": {junk}", lines[i], count=1)
    elif how == "unit":
        lines[i] = re.sub(r"\b(bar|mm|kg|l/min|s|m|l|N|Pa)\b", junk.split()[-1], lines[i], count=1)
    elif how == "delete":
        del lines[i]
    elif how == "duplicate":
        lines.insert(i, lines[i])
    text = "\n".join(lines) + "\n"
    if how == "latin1":
        return text.encode("utf-8").replace(b"\xcf\x88", b"\xe9")   # ψ as a latin-1 byte
    if how == "utf16":
        return text.encode("utf-16")
    if how == "bom":
        return b"\xef\xbb\xbf" + text.encode()
    if how == "nul":
        raw = text.encode()
        return raw[: len(raw) // 2] + b"\x00" + raw[len(raw) // 2:]
    return text.encode()


def _check(code, out, err, folder: Path):
    assert "Traceback" not in out + err
    assert code in (0, 2), (code, err)
    if code == 2:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert lines and all(ln.startswith(("error:", "warning:")) for ln in lines), err
        return
    for f in folder.rglob("summary.json"):
        assert all(math.isfinite(m["value"]) for m in _strict(f.read_text())["metrics"].values())
    for f in folder.rglob("results.csv"):
        assert not _has_nan_values(f), f


HOW = st.sampled_from(["number", "value", "unit", "delete", "duplicate", "latin1", "utf16", "bom", "nul"])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(NAMES), i=st.integers(0, 400), how=HOW, junk=JUNK)
def test_mutated_bundled_circuits_run_or_refuse(tmp_path_factory, name, i, how, junk):
    folder = tmp_path_factory.mktemp("fuzz")
    case = {"args": ["simulate", "c.yaml", "--t-end", "0.05", "--out", "out"], "files": {},
            "binary": {"c.yaml": __import__("base64").b64encode(_mutate(TEXTS[name], i, how, junk)).decode()}}
    _check(*run_case(case, folder), folder)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(i=st.integers(0, 700), how=HOW, junk=JUNK)
def test_mutated_data_files_compare_or_refuse(tmp_path_factory, i, how, junk):
    folder = tmp_path_factory.mktemp("fuzzdata")
    data = _mutate("\n".join(DATA), i, how, junk.replace(",", ";"))
    case = {"args": ["compare", str(CIRCUITS / "seal_friction.yaml"), "d.csv", "--out", "out"], "files": {},
            "binary": {"d.csv": __import__("base64").b64encode(data).decode()}}
    _check(*run_case(case, folder), folder)
