"""`hydro schema`: the circuit format as a JSON Schema made from the registry, which every bundled
circuit and every valid corpus case passes and a misspelt key fails (checked with jsonschema, the
validator an editor's YAML support uses)."""
import json

import jsonschema
import pytest
import yaml
from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS, ROOT

CASES = json.loads((ROOT / "tests" / "corpus" / "cases.json").read_text())


@pytest.fixture(scope="module")
def validator(tmp_path_factory):
    out = tmp_path_factory.mktemp("schema") / "circuit.schema.json"
    r = CliRunner().invoke(app, ["schema", "--out", str(out)])
    assert r.exit_code == 0, r.output
    schema = json.loads(out.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


CIRCUIT_FILES = sorted([*CIRCUITS.glob("*.yaml"), *(ROOT / "tests" / "circuits").glob("*.yaml")])


@pytest.mark.parametrize("path", CIRCUIT_FILES, ids=[p.name for p in CIRCUIT_FILES])
def test_every_bundled_circuit_passes_the_schema(validator, path):
    errors = [f"{'/'.join(map(str, e.path))}: {e.message}" for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
    assert not errors, errors


@pytest.mark.parametrize("old, new", [
    ("    piston_diameter: 125 mm", "    piston_diametr: 125 mm"),            # a component's parameter
    ("optimize:                          # section 5", "optimise:                          # section 5"),   # a section
    ("    compensator: inlet ", "    compensator: inlett "),                 # a choice's value
    ("    type: counterbalance_valve", "    type: counterbalance_valves"),   # a component type
    ("  tolerances:", "  tolerance:"),                                       # a section's key
    ("    {kind: steady_max, signal: p2,", "    {kind: steady_maxx, signal: p2,"),   # a metric's kind
])
def test_a_misspelt_key_fails_the_schema(validator, old, new):
    text = (CIRCUITS / "crane.yaml").read_text()
    assert old in text, old
    assert list(validator.iter_errors(yaml.safe_load(text.replace(old, new, 1))))


VALID = [c for c in CASES if c["expect"] == 0 and any(n.endswith(".yaml") for n in c["files"])]


@pytest.mark.parametrize("case", VALID, ids=[f"{c['group']}-{c['name']}" for c in VALID])
def test_every_valid_corpus_circuit_passes_the_schema(validator, case):
    for name, text in case["files"].items():
        if name.endswith(".yaml"):
            data = yaml.safe_load(text)
            if isinstance(data, dict) and "components" in data:
                errors = [f"{'/'.join(map(str, e.path))}: {e.message}" for e in validator.iter_errors(data)]
                assert not errors, (name, errors)
