"""The front door: the README a newcomer starts from, the docs built strictly by MkDocs with their
reference generated from the code, and the tutorial's commands run as the page writes them, with
the numbers it quotes."""
import json
import re
import shlex
import subprocess
import sys

import pytest

from .conftest import ROOT

DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]


def test_the_readme_is_a_front_door():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    for words in ("python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/hydro simulate circuits/crane.yaml",
                  'python3 -m venv .venv && .venv/bin/pip install -q ".[test]" && .venv/bin/python -m pytest -q',
                  "docs/tutorial.md", "## Dependency notes"):
        assert words in text, words
    assert (ROOT / ".ci" / "run").read_text().rstrip().endswith('.venv/bin/pip install -q ".[test]" && .venv/bin/python -m pytest -q')


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_no_page_names_what_a_user_does_not_have(page):
    text = page.read_text()
    for pattern in (r"\.\./shared", r"\bissues?\b", r"\bthis stop\b", r"\bstop \d+", r"\bthis VM\b"):
        assert not re.search(pattern, text, re.I), (pattern, re.search(pattern, text, re.I).group(0))


def test_the_docs_build_strictly_with_their_reference_made_from_the_code(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(tmp_path / "site")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    components = (DOCS / "reference" / "components.md").read_text()
    from hydrolib.component import REGISTRY
    for name in REGISTRY:                                  # every component has its section
        assert f"\n## {name}\n" in components, name
    assert "`sense_passage` | fixed, with_spool | fixed" in components
    assert (DOCS / "reference" / "symbols" / "valve_4_3.png").stat().st_size > 1000     # its symbol, drawn
    assert "`flow_pa` [l/min]" in components                                         # what it records
    outputs = (DOCS / "reference" / "json-outputs.md").read_text()
    for key in ("| oscillation | number |", "| p2_ss_max | number |", "| energy.supplied_J |", "| results.pilot_ratio_max.value |"):
        assert key in outputs, key
    cli = (DOCS / "reference" / "cli.md").read_text()
    assert "## hydro simulate" in cli and "`--output-rate`" in cli and "`--check-convergence`" in cli
    circuit = (DOCS / "reference" / "circuit-format.md").read_text()
    for section in ("solver", "phases", "robustness", "sizing"):
        assert f"`{section}`" in circuit
    assert (tmp_path / "site" / "tutorial" / "index.html").exists()


def _tutorial():
    """The tutorial's files (```yaml title="NAME"```) and commands (```sh``` lines), in order."""
    text = (DOCS / "tutorial.md").read_text()
    files = dict(re.findall(r'```yaml title="([\w.]+)"\n(.*?)```', text, re.S))
    commands = [ln for block in re.findall(r"```sh\n(.*?)```", text, re.S) for ln in block.splitlines() if ln.strip()]
    return text, files, commands


def test_the_tutorial_runs_as_written_and_prints_what_it_says(tmp_path):
    text, files, commands = _tutorial()
    assert set(files) == {"lift.yaml", "lift_cbv.yaml"} and len(commands) == 5
    for name, body in files.items():
        (tmp_path / name).write_text(body)
    for line in commands:
        args = shlex.split(line)
        assert args[0] == "hydro"
        r = subprocess.run([sys.executable, "-m", "cli", *args[1:]], cwd=tmp_path, capture_output=True, text=True,
                           timeout=600)
        assert r.returncode == 0, (line, r.stderr[-2000:])
        assert "Traceback" not in r.stderr
    sim = json.loads((tmp_path / "sim" / "summary.json").read_text())
    assert f"{sim['v_lift']:.4f}" == "0.0844" and "0.0844 m/s" in text
    assert 159.5 < sim["p_pump_max"] < 161.5 and "160 bar" in text      # on the relief
    subprocess.run([sys.executable, "-m", "cli", "size", "lift_cbv.yaml", "--out", "s2", "--json", "s2.json"],
                   cwd=tmp_path, capture_output=True, check=True)
    size = json.loads((tmp_path / "s2.json").read_text())
    bound = size["results"]["pilot_ratio_max"]["value"]
    assert f"{bound:.2f}" == "3.66" and "3.66" in text and size["results"]["pilot_ratio_choice"]["ok"]
    cbv = json.loads((tmp_path / "sim_cbv" / "summary.json").read_text())
    assert f"{cbv['v_lower']:.3f}" == "-0.075" and "0.075 m/s" in text
    assert any("rod_side below -1 bar" in w for w in cbv["warnings"])   # the pair that oscillates
    relief = cbv["energy"]["phases"]["cycle"]["components"]["relief"]
    assert relief["share"] > 0.5 and "over half" in text
    assert (tmp_path / "report" / "index.html").exists()
