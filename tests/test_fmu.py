"""hydro export --fmu: the crane's self-contained FMU simulated by fmpy against hydro simulate
(issue 16), its variables by name, and the refusals."""
import json
import shutil
import zipfile

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.api import load_model
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (apt install gcc)")


def test_the_crane_fmu_simulated_by_fmpy_gives_hydros_p2_within_half_a_bar(tmp_path):
    from fmpy import read_model_description, simulate_fmu
    fmu = tmp_path / "crane.fmu"
    r = CliRunner().invoke(app, ["export", str(CIRCUITS / "crane.yaml"), "--fmu", str(fmu), "--set", "psi=5",
                                 "--set", "cv_bt=0.7e-6", "--json", str(tmp_path / "e.json")])
    assert r.exit_code == 0, r.output
    names = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
    assert names["psi"].causality == "parameter" and float(names["psi"].start) == 5.0
    assert names["p2"].unit == "Pa" and names["p2"].displayUnit == "bar"          # SI, shown in bar
    assert names["cbv.crack_pressure"].unit == "Pa" and names["boom.angle"].unit == "rad"
    assert names["der(piston_side.p)"].unit == "Pa/s"
    assert names["p2"].causality == "output" and names["u_ref"].causality == "input"
    assert "cbv.crack_pressure" in names and "sources/hydro_crane.c" in zipfile.ZipFile(fmu).namelist()
    res = simulate_fmu(str(fmu), stop_time=25.0, output_interval=0.01, relative_tolerance=1e-7, output=["p2"])
    model, values = load_model(CIRCUITS / "crane.yaml", {"psi": "5", "cv_bt": "0.7e-6"})
    sol = simulate(model, 25.0, values)
    p2 = np.interp(res["time"], sol.t, sol["p2"])
    assert np.max(np.abs(res["p2"] - p2)) < 0.5e5                   # measured: 0.02 bar
    assert res["p2"].max() > 200e5                                   # it really lowered the load
    # a parameter set in the host acts: the paper's ψ = 3 oscillates where ψ = 5 did not
    res3 = simulate_fmu(str(fmu), stop_time=25.0, output_interval=0.01, relative_tolerance=1e-7, output=["p2"],
                        start_values={"psi": 3.0, "cv_bt": 2e-6})
    assert np.ptp(res3["p2"][res3["time"] > 14]) > 2 * np.ptp(res["p2"][res["time"] > 14])
    assert json.loads((tmp_path / "e.json").read_text())["outputs"] == list(model.spec.outputs)


def test_a_circuit_without_inputs_or_outputs_and_a_wrong_file_name_are_refused(tmp_path):
    text = (CIRCUITS / "volume_charge.yaml").read_text()
    body = text.split("\noutputs:")[0] + "\nmetrics:" + text.split("\nmetrics:")[1]
    (tmp_path / "c.yaml").write_text(body)
    r = CliRunner().invoke(app, ["export", str(tmp_path / "c.yaml"), "--fmu", str(tmp_path / "c.fmu")])
    assert r.exit_code == 2 and "declares neither" in r.output and "c.yaml" in r.output, r.output
    r = CliRunner().invoke(app, ["export", str(CIRCUITS / "meter_out.yaml"), "--fmu", str(tmp_path / "c.zip")])
    assert r.exit_code == 2 and ".fmu file" in r.output


def test_a_host_set_load_starts_the_fmu_at_its_own_hold_pressure(tmp_path):
    """initial: hold is solved again in the FMU's initialisation with the host's parameters: at
    mass = 3000 kg p2 starts at its 79.5 bar (the export's 5000 kg gave 132.5 bar and a second
    of ringing), as hydro simulate --set mass=3000kg does; and fmpy's validation still passes."""
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu
    fmu = tmp_path / "crane.fmu"
    assert CliRunner().invoke(app, ["export", str(CIRCUITS / "crane.yaml"), "--fmu", str(fmu)]).exit_code == 0
    assert validate_fmu(str(fmu)) == []
    res = simulate_fmu(str(fmu), stop_time=2.0, output_interval=0.01, relative_tolerance=1e-7, output=["p2"],
                       start_values={"mass": 3000.0})
    model, values = load_model(CIRCUITS / "crane.yaml", {"mass": "3000 kg"})
    sol = simulate(model, 2.0, values)
    at = lambda t, x, y: float(np.interp(t, x, y))   # noqa: E731
    assert at(0.05, res["time"], res["p2"]) == pytest.approx(at(0.05, sol.t, sol["p2"]), abs=0.05e5)
    assert at(0.05, sol.t, sol["p2"]) == pytest.approx(79.5e5, rel=0.01)


def _at(t, x, y) -> float:
    return float(np.interp(t, x, y))


def test_the_co_simulation_crane_follows_hydro_simulate_over_the_cycle(tmp_path):
    """--fmi-type cs: hydro's RODAS4 inside the FMU integrates each 1 ms communication step with
    its own steps; fmpy as the master, p2 over the whole ψ = 3 cycle against hydro simulate
    (issue 27 asks for 0.2 bar RMS; measured 0.006 bar, 0.03 bar at worst)."""
    from fmpy import read_model_description, simulate_fmu
    from fmpy.validation import validate_fmu
    fmu = tmp_path / "crane.fmu"
    r = CliRunner().invoke(app, ["export", str(CIRCUITS / "crane.yaml"), "--fmu", str(fmu), "--fmi-type", "cs"])
    assert r.exit_code == 0, r.output
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.defaultExperiment.stopTime == "25.0"
    model, values = load_model(CIRCUITS / "crane.yaml", {})
    sol = simulate(model, 25.0, values)
    res = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=25.0, output_interval=1e-3, output=["p2"])
    err = res["p2"] - np.interp(res["time"], sol.t, sol["p2"])
    assert np.sqrt(np.mean(err ** 2)) < 0.05e5 and np.ptp(res["p2"]) > 100e5
    # an input the host drives: the reference's command from the master, held over each step
    u = np.array([(0.0, 0.0), (25.0, 0.0)], dtype=[("time", float), ("u_ref", float)])
    res_u = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=2.0, output_interval=1e-2, output=["s"],
                         input=u, start_values={"u_ref.from_input": 1.0})
    assert np.ptp(res_u["s"]) < 1e-3                                # commanded still, it stays still


@pytest.mark.parametrize("kind", ["ModelExchange", "CoSimulation"])
def test_a_host_set_initial_stroke_and_load_start_the_fmu_where_hydro_starts(tmp_path, kind):
    """boom.initial_stroke set in the host moves the start state (the component's initial_kernels,
    translated to C, in initialisation mode), and hold is solved there: s and p2 at 0.05 s as
    hydro simulate --set boom.initial_stroke=0.5m --set mass=3000kg gives them, in both interfaces."""
    from fmpy import simulate_fmu
    fmu = tmp_path / "crane.fmu"
    assert CliRunner().invoke(app, ["export", str(CIRCUITS / "crane.yaml"), "--fmu", str(fmu)]).exit_code == 0
    sets = {"mass": 3000.0, "boom.initial_stroke": 0.5, "reference.initial_position": 0.5}
    res = simulate_fmu(str(fmu), fmi_type=kind, stop_time=0.2, output_interval=1e-3, output=["p2", "s"],
                       relative_tolerance=1e-7 if kind == "ModelExchange" else None, start_values=sets)
    model, values = load_model(CIRCUITS / "crane.yaml", {"mass": "3000 kg", "boom.initial_stroke": "0.5 m",
                                                         "reference.initial_position": "0.5 m"})
    sol = simulate(model, 0.2, values)
    assert _at(0.05, res["time"], res["s"]) == pytest.approx(0.5, abs=1e-6)
    assert _at(0.05, sol.t, sol["s"]) == pytest.approx(0.5, abs=1e-6)
    assert _at(0.05, res["time"], res["p2"]) == pytest.approx(_at(0.05, sol.t, sol["p2"]), abs=0.05e5)
    # hold at 0.5 m is not hold at 0 m: the moment arm changed, and p2 with it
    model0, values0 = load_model(CIRCUITS / "crane.yaml", {"mass": "3000 kg"})
    sol0 = simulate(model0, 0.2, values0)
    assert abs(_at(0.05, sol0.t, sol0["p2"]) - _at(0.05, sol.t, sol["p2"])) > 0.2e5


def test_every_bundled_circuit_as_a_co_simulation_fmu_follows_hydro_simulate(tmp_path):
    """Each bundled circuit's CS FMU in fmpy at 10 ms communication steps, its first output over
    the circuit's own run (the default experiment) against hydro simulate: within 1e-3 of the
    output's size (measured 1e-7 .. 7e-5; the stateless benches exactly)."""
    from fmpy import simulate_fmu
    from hydrolib.results.fmu import export_fmu
    for path in sorted(CIRCUITS.glob("*.yaml")):
        model, values = load_model(path, {})
        fmu = tmp_path / f"{path.stem}.fmu"
        export_fmu(model, values, fmu, interfaces=("cs",))
        sol = simulate(model, None, values)
        out = next(iter(model.spec.outputs))
        res = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=sol.t[-1], output_interval=1e-2, output=[out])
        ref = np.interp(res["time"], sol.t, sol[out])
        scale = max(np.ptp(ref), np.max(np.abs(ref)), 1e-9)
        assert np.sqrt(np.mean((res[out] - ref) ** 2)) < 1e-3 * scale, path.stem


def test_an_unknown_fmi_type_is_refused(tmp_path):
    r = CliRunner().invoke(app, ["export", str(CIRCUITS / "crane.yaml"), "--fmu", str(tmp_path / "c.fmu"),
                                 "--fmi-type", "co-sim"])
    assert r.exit_code == 2 and "me, cs or both" in r.output and not (tmp_path / "c.fmu").exists()
