"""`hydro migrate`: the circuits as the older release shipped them (tests/circuits/old_release/, taken
from the project's history: the retired directional_valve) rewritten into today's format give
what today's bundled circuits of the same machines give, to 1e-9, with their comments kept."""
import json
import shutil

import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.read.migrate import FORMAT, migrate_text

from .conftest import CIRCUITS, ROOT

OLD = ROOT / "tests" / "circuits" / "old_release"
NAMES = ("crane", "valve_lift", "winch_lowering")


def _metrics(path, tmp_path, tag):
    out = tmp_path / tag
    r = CliRunner().invoke(app, ["simulate", str(path), "--out", str(out), "--json", str(tmp_path / f"{tag}.json")])
    assert r.exit_code == 0, r.output
    return {k: v["value"] for k, v in json.loads((tmp_path / f"{tag}.json").read_text())["metrics"].items()}


@pytest.mark.parametrize("name", NAMES)
def test_an_old_release_circuit_is_refused_and_says_how_to_migrate(tmp_path, name):
    r = CliRunner().invoke(app, ["simulate", str(OLD / f"{name}.yaml"), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "hydro migrate FILE" in r.output, r.output


@pytest.mark.parametrize("name", NAMES)
def test_a_migrated_circuit_gives_what_todays_bundled_one_gives(tmp_path, name):
    path = tmp_path / f"{name}.yaml"
    shutil.copy(OLD / f"{name}.yaml", path)
    r = CliRunner().invoke(app, ["migrate", str(path)])
    assert r.exit_code == 0 and "migrated" in r.output, r.output
    kept = tmp_path / f"{name}.format1.yaml"
    assert kept.read_text() == (OLD / f"{name}.yaml").read_text()          # nothing lost
    new = path.read_text()
    assert f"format: {FORMAT}" in new and "directional_valve" not in new and "compensator: inlet" in new
    for line in (OLD / f"{name}.yaml").read_text().splitlines():          # every comment kept
        if line.lstrip().startswith("#"):
            assert line.strip() in new, line
    got, today = _metrics(path, tmp_path, "migrated"), _metrics(CIRCUITS / f"{name}.yaml", tmp_path, "today")
    assert set(got) == set(today)
    for k, v in today.items():
        assert got[k] == pytest.approx(v, rel=1e-9, abs=1e-300), k
    again = CliRunner().invoke(app, ["migrate", str(path)])                 # a second time: nothing to do
    assert again.exit_code == 0 and "nothing changed" in again.output


def test_todays_circuits_need_no_migration():
    for path in CIRCUITS.glob("*.yaml"):
        text = path.read_text()
        assert migrate_text(text.replace("name:", f"format: {FORMAT}\nname:", 1))[1] == [], path.name


@pytest.mark.parametrize("value, words", [(99, "install a newer hydro"), (1, "hydro migrate FILE"), ("two", "whole number")])
def test_a_file_says_its_format_and_another_one_is_refused(tmp_path, value, words):
    path = tmp_path / "c.yaml"
    path.write_text((CIRCUITS / "meter_out.yaml").read_text().replace("name: meter_out", f"name: meter_out\nformat: {value}"))
    r = CliRunner().invoke(app, ["simulate", str(path), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and words in r.output and "c.yaml:" in r.output, r.output
