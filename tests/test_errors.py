"""Bad input: one line naming file:line:col and the key path, exit code 2, never a traceback."""
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from cli.main import app
from hydrolib.api import load_model
from hydrolib.errors import HydroError

from .conftest import CIRCUITS

CRANE = (CIRCUITS / "crane.yaml").read_text()

BROKEN = {
    "unknown_type": (("type: counterbalance_valve", "type: counterbalanse_valve"), r":\d+:\d+: components.cbv.type: .*did you mean"),
    # a file written for the paper's port naming is refused, never read with ISO's (A and B flipped)
    "retired_type": (("type: valve_4_3 ", "type: directional_valve "),
                     r":\d+:\d+: components.dcv.type: 'directional_valve' is now 'valve_4_3' .*exchange A and B"),
    "misspelt_param": (("    crack_pressure: 235 bar", "    crack_presure: 235 bar"),
                       r":\d+:\d+: components.cbv.crack_presure: .*did you mean 'crack_pressure'"),
    "no_unit": (("    piston_dead_volume: 0.5 l", "    piston_dead_volume: 0.5"), r"piston_dead_volume: .0.5. has no unit"),
    "wrong_quantity": (("pilot_ratio: $psi", "pilot_ratio: 4 bar"), r"pilot_ratio: '4 bar' is a pressure; expected a dimensionless"),
    "unknown_port": (("[cbv.load, cylinder.piston]", "[cbv.lode, cylinder.piston]"), r"has no port 'lode'.*did you mean 'load'"),
    "port_in_two_nets": (("[tank.t, dcv.T]", "[tank.t, dcv.T, dcv.P]"), r"port 'dcv.P' is already in net"),
    "port_in_none": (("  rod: [cylinder.mech, boom.mech]\n", "  rod: [boom.mech]\n"), r"port 'cylinder.mech' .* is in no net"),
    "net_without_volume": (("[dcv.A, line_volume.a]", "[dcv.A]\n  spare: [line_volume.a]"),
                           r"net 'line' has no volume"),
    "duplicate_key": (("  tank: {type: tank, pressure: 0 bar}", "  tank: {type: tank, pressure: 0 bar}\n  tank: {type: tank}"),
                      r":\d+:\d+: components.tank: duplicate key"),
    "yaml_syntax": (("  supply: {type: supply, pressure: 210 bar}", "  supply: {type: supply, pressure: 210 bar"),
                    r":\d+:\d+: YAML syntax error"),
    # a section whose only line is deleted reads as nothing (hypothesis found the traceback)
    "empty_section": (("  piston_side: hold                # the closed CBV holds the boom at rest at s = 0\n", ""),
                      r":90:1: initial: must be a mapping of names to values, got nothing"),
    "section_not_a_mapping": (("  piston_side: hold                # the closed CBV holds the boom at rest at s = 0\n",
                               "  - piston_side\n"), r":90:1: initial: must be a mapping of names to values, got list"),
}


@pytest.fixture(scope="module")
def broken(tmp_path_factory):
    d = tmp_path_factory.mktemp("broken")
    files = {}
    for name, ((old, new), _) in BROKEN.items():
        assert old in CRANE, name
        (d / f"{name}.yaml").write_text(CRANE.replace(old, new, 1))
        files[name] = d / f"{name}.yaml"
    return files


@pytest.mark.parametrize("name", list(BROKEN))
def test_broken_circuit_gives_one_line_error(broken, name):
    result = CliRunner().invoke(app, ["simulate", str(broken[name]), "--t-end", "0.1", "--out", str(broken[name].parent / "o")])
    assert result.exit_code == 2, result.output
    err = result.stderr if hasattr(result, "stderr") else result.output
    assert "Traceback" not in result.output
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert lines and re.search(BROKEN[name][1], lines[0]), err
    assert str(broken[name]) in lines[0]


def test_set_of_unknown_name():
    result = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "crane.yaml"), "--set", "pis=2"])
    assert result.exit_code == 2
    assert re.search(r"--set pis: no circuit parameter 'pis' \(did you mean 'psi'\?\)", result.output)


def test_yaml_builds_no_objects(tmp_path):
    bad = tmp_path / "evil.yaml"
    bad.write_text("name: !!python/object/apply:os.system ['echo hi']\n")
    with pytest.raises(HydroError):
        load_model(bad)


LINES = CRANE.splitlines()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, len(LINES) - 1), st.sampled_from(["delete", "garble", "number", "indent", "unit"]),
       st.text(alphabet="abc:{}[]$-. 0123456789", max_size=8))
def test_mutated_circuits_load_or_raise_user_error(i, how, junk):
    lines = list(LINES)
    if how == "delete":
        del lines[i]
    elif how == "garble":
        lines[i] = lines[i][: len(lines[i]) // 2] + junk
    elif how == "number":
        lines[i] = re.sub(r"\d+(\.\d+)?", junk or "0", lines[i], count=1)
    elif how == "indent":
        lines[i] = "  " + lines[i]
    else:
        lines[i] = lines[i].replace(" bar", " " + (junk or "m"))
    from hydrolib.read.circuit import loads_circuit
    from hydrolib.compile.compiler import compile_circuit
    try:
        compile_circuit(loads_circuit("\n".join(lines), "mutant.yaml"))
    except HydroError as exc:
        assert str(exc).strip()


def test_a_typo_in_one_type_is_one_error_not_a_cascade(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text(CRANE.replace("type: counterbalance_valve", "type: counterbalanse_valve"))
    r = CliRunner().invoke(app, ["simulate", str(bad)])
    errors = [ln for ln in r.output.splitlines() if ln.startswith("error:")]
    assert r.exit_code == 2 and len(errors) == 1 and "no component" not in r.output, r.output


def test_a_misspelt_required_parameter_is_one_error_not_two(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text(CRANE.replace("    crack_pressure: 235 bar", "    crak_pressure: 235 bar"))
    r = CliRunner().invoke(app, ["simulate", str(bad)])
    errors = [ln for ln in r.output.splitlines() if ln.startswith("error:")]
    assert r.exit_code == 2 and len(errors) == 1 and "did you mean 'crack_pressure'" in errors[0], r.output


def test_hold_without_a_mechanism_names_the_initial_section(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text(CRANE.replace("  piston_side: hold ", "  piston_side: hold\n  rod_side: hold "))
    r = CliRunner().invoke(app, ["simulate", str(bad), "--t-end", "0.1", "--out", str(tmp_path / "o")])
    line = next(i for i, s in enumerate(bad.read_text().splitlines(), 1) if s.startswith("initial:"))
    assert r.exit_code == 2 and f"c.yaml:{line}:" in r.output and "one held net per mechanism" in r.output


def test_a_nan_set_is_refused(tmp_path):
    r = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "crane.yaml"), "--set", "psi=nan"])
    assert r.exit_code == 2 and "not a finite number" in r.output


def test_unused_parameter_warns_with_its_line(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text((CIRCUITS / "volume_charge.yaml").read_text().replace(
        "components:", "parameters:\n  spare: {value: 3, doc: not used}\ncomponents:"))
    r = CliRunner().invoke(app, ["simulate", str(f), "--out", str(tmp_path / "o")])
    line = next(i for i, s in enumerate(f.read_text().splitlines(), 1) if "spare:" in s)
    assert r.exit_code == 0 and "warning:" in r.output and f"c.yaml:{line}:" in r.output and "'spare'" in r.output


def test_two_kernels_with_one_name_are_an_error():
    from hydrolib.compile.compiler import unique_kernels

    def orifice_flow(a):       # same name as the orifice's kernel, another function
        return a
    from hydrolib.components.restrictors import orifice_flow as real
    assert unique_kernels([real, real]) == [real]
    with pytest.raises(RuntimeError, match="two kernels named 'orifice_flow'"):
        unique_kernels([real, orifice_flow])


def test_show_code_names_every_state_parameter_and_kernel_call():
    import re as _re
    r = CliRunner().invoke(app, ["show-code", str(CIRCUITS / "crane.yaml")])
    assert r.exit_code == 0, r.output
    code = r.output
    assert "# cbv (counterbalance_valve)" in code and "y[1] piston_side.p" in code
    for line in code.splitlines():
        if _re.search(r"\b(th|y|dy)\[\d+\]", line) and not line.strip().startswith(("y[", '"""')):
            assert "#" in line, line          # every index read or written is named on its line
    calls = [ln for ln in code.splitlines() if _re.search(r"= [a-z_]+\(", ln) and "__" in ln.split("=")[0]]
    assert calls and all(ln.split("=")[0].strip().split("__")[0] in
                         {"supply", "tank", "line_volume", "boom", "reference", "cbv", "cylinder", "dcv", "controller"}
                         for ln in calls if "__" in ln.split("=")[0])
