"""Every command on every bundled circuit; two cranes in one file; effect parameters as parameters."""
import json
import math
import shutil

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from cli.main import app
from hydrolib.api import load_model
from hydrolib.analyses.metrics import solution_metrics
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS, ROOT

G = 9.81
BUNDLED = sorted(p.stem for p in CIRCUITS.glob("*.yaml"))


def _run(*args):
    """The real entry point (cli.main.main, as `hydro` runs it), in this process: exit code,
    stdout, stderr (a process per command would spend most of the test starting Python)."""
    from .test_corpus import run_case
    return run_case({"args": [str(a) for a in args], "files": {}, "binary": {}}, ROOT)


def _ok_or_one_line_reason(code, stdout, stderr):
    assert "Traceback" not in stderr, stderr
    assert code in (0, 2), (code, stderr)
    if code == 2:
        lines = [s for s in stderr.strip().splitlines() if s.startswith("error:")]
        assert len(lines) == 1, stderr


@pytest.mark.parametrize("name", BUNDLED)
def test_every_command_on_every_bundled_circuit(tmp_path, name):
    """size, simulate, optimize, compare, calibrate, report, linearize, robustness, export: results
    or a one-line reason (robustness without a robustness: section says so)."""
    circuit = CIRCUITS / f"{name}.yaml"
    code, out, err = _run("simulate", circuit, "--out", tmp_path / "sim", "--json", tmp_path / "sim.json")
    assert code == 0, err
    summary = json.loads((tmp_path / "sim.json").read_text())
    assert all(math.isfinite(v["value"]) for v in summary["metrics"].values())
    assert summary["figures"], "every circuit with outputs gets figures"
    data = tmp_path / "sim" / "results.csv"
    for args in (("size", circuit, "--out", tmp_path / "size"),
                 ("optimize", circuit, "--out", tmp_path / "opt", *_small_design_space(name)),
                 ("compare", circuit, data, "--out", tmp_path / "cmp"),
                 ("calibrate", circuit, data, "--effects", "none", "--out", tmp_path / "cal"),
                 ("report", circuit, "--out", tmp_path / "rep"),
                 ("robustness", circuit, "--samples", "16", "--out", tmp_path / "rob")):
        _ok_or_one_line_reason(*_run(*args))
    code, out, err = _run("linearize", circuit, "--out", tmp_path / "lin", "--json", tmp_path / "lin.json")
    assert code == 0, err
    lin = json.loads((tmp_path / "lin.json").read_text())
    modes = lin["modes"]
    assert len(modes) <= len(lin["states"]) and (modes or not lin["states"])   # one per state (a pair once)
    assert all(math.isfinite(m["natural_frequency"]) and math.isfinite(m["damping_ratio"]) for m in modes)
    if shutil.which("cc"):
        code, out, err = _run("export", circuit, "--fmu", tmp_path / f"{name}.fmu")
        assert code == 0, err
        from fmpy import read_model_description
        from fmpy.validation import validate_fmu
        assert validate_fmu(str(tmp_path / f"{name}.fmu")) == []      # as fmpy's own check reads it (issue 27)
        outputs = [v for v in read_model_description(str(tmp_path / f"{name}.fmu")).modelVariables
                   if v.causality == "output"]
        assert outputs and all(v.unit for v in outputs)


def _small_design_space(name) -> list[str]:
    """A small design space so that the loop stays quick (the crane's: two pilot ratios; the
    machine's: two pumps at two margins)."""
    return {"crane": ["--variable", "psi=1,1.5"],
            "loader_crane": ["--variable", "displacement=45 cm^3/rev,70 cm^3/rev", "--variable", "margin=20 bar,12 bar"],
            }.get(name, [])


def _twin() -> dict:
    """Two complete cranes in one file: every name prefixed a_ / b_, b at ψ = 1."""
    src = yaml.safe_load((CIRCUITS / "crane.yaml").read_text())

    def ren(p, v):
        return f"{p}{v}"
    out = {"name": "two_cranes", "fluid": src["fluid"], "parameters": {}, "components": {}, "connections": {},
           "initial": {}, "inputs": {}, "outputs": {}, "metrics": {"t_end": "25 s"}}
    for p in ("a_", "b_"):
        for k, v in src["parameters"].items():
            out["parameters"][ren(p, k)] = dict(v)
        for k, v in src["components"].items():
            body = {kk: (f"${p}{vv[1:]}" if isinstance(vv, str) and vv.startswith("$") else vv) for kk, vv in v.items()}
            out["components"][ren(p, k)] = body
        for k, ports in src["connections"].items():
            out["connections"][ren(p, k)] = [ren(p, x) for x in ports]
        out["initial"][ren(p, "piston_side")] = "hold"
        for k, v in src["outputs"].items():
            out["outputs"][ren(p, k)] = {"signal": ren(p, v["signal"]), "unit": v["unit"]}
        for k, v in src["metrics"].items():
            if k != "t_end":
                sig = v["signal"]
                out["metrics"][ren(p, k)] = {**v, "signal": ren(p, sig)}
    out["parameters"]["b_psi"]["value"] = 1
    out["optimize"] = {"variables": {"b_psi": {"values": [1, 1.5]}, "b_cv_bt": {"min": "0.8e-6 m^3/s/Pa^0.5",
                                                                                 "max": "1.2e-6 m^3/s/Pa^0.5"}},
                       "load": "b_mass", "max_load": "5000 kg", "min_load": "3000 kg",
                       "objective": [{"metric": "b_oscillation", "normalise": "nominal"}],
                       "constraints": {"b_p3_ss_max": {"max": "180 bar"}, "b_p2_ss_max": {"max": "250 bar"}},
                       "max_evaluations": 12}
    return json.loads(json.dumps(out))   # no shared objects: a YAML dump would write them as aliases


@pytest.fixture(scope="module")
def twin(tmp_path_factory):
    path = tmp_path_factory.mktemp("twin") / "two_cranes.yaml"
    path.write_text(yaml.safe_dump(_twin(), sort_keys=False, allow_unicode=True))
    return path


def test_two_cranes_in_one_file_report_each_copys_metrics(twin, crane_runs):
    """Each copy's metrics, by their declared names, equal a single crane's at that copy's design
    (no 'first CBV': b's opening is b's)."""
    model, _ = load_model(twin)
    m = solution_metrics(simulate(model))
    one = {"a_": solution_metrics(crane_runs["psi3"]), "b_": solution_metrics(crane_runs["psi1"])}
    for prefix, single in one.items():
        for name, value in single.items():
            assert m[prefix + name] == pytest.approx(value, rel=2e-3, abs=1e-6), (prefix + name, m[prefix + name], value)


def test_optimising_one_copy_by_its_own_variable_names(twin, tmp_path):
    js = tmp_path / "o.json"
    r = CliRunner().invoke(app, ["optimize", str(twin), "--out", str(tmp_path), "--json", str(js)])
    assert r.exit_code == 0, r.output
    best = json.loads(js.read_text())["best"]
    assert set(best) >= {"b_psi", "b_cv_bt", "objective"} and best["b_psi"] in (1.0, 1.5)
    assert 0.8e-6 <= best["b_cv_bt"] <= 1.2e-6 and best["objective"] < 1.0   # better than b's ψ = 1
    header = (tmp_path / "evaluations.csv").read_text().splitlines()[0]
    assert header.startswith("b_psi,b_cv_bt,b_mass [kg],") and "b_oscillation" in header and "a_psi" not in header


LIFT = (CIRCUITS / "cylinder_lift.yaml").read_text()


def _lift_with_bound_friction(tmp_path):
    text = LIFT.replace("parameters:\n", "parameters:\n  b: {value: 2e4 N*s/m, doc: viscous friction}\n") \
               .replace("{viscous_friction: {coefficient: 2e4 N*s/m}}", "{viscous_friction: {coefficient: $b}}")
    path = tmp_path / "lift.yaml"
    path.write_text(text)
    return path


def test_an_effect_parameter_binds_to_a_circuit_parameter_and_is_set_by_either_name(tmp_path):
    """p = (m g + b v) / A_p at steady speed: --set b and --set cylinder.viscous_friction.coefficient
    move the pressure by Δb·v/A_p, the same either way."""
    path = _lift_with_bound_friction(tmp_path)
    a_p = math.pi / 4 * 0.063 ** 2
    v = 20 / 60000 / a_p
    p = {}
    for name in ("b", "cylinder.viscous_friction.coefficient"):
        model, values = load_model(path, {name: "5e4 N*s/m"})
        p[name] = simulate(model, values=values)["p"][-1]
    model, values = load_model(path)
    p0 = simulate(model, values=values)["p"][-1]
    assert p["b"] == pytest.approx(p["cylinder.viscous_friction.coefficient"], rel=1e-9)
    assert p["b"] - p0 == pytest.approx(3e4 * v / a_p, rel=2e-3)


def _independent_lift(b, t):
    """The lift circuit written here from its physical description (own formulas, own RK4):
    dp/dt = β/(V0 + A s)·(Q - A v), m dv/dt = p A - m g - b v, from rest at p = m g / A."""
    beta, q, m, a = 1e9, 20 / 60000, 1000.0, math.pi / 4 * 0.063 ** 2
    v0 = 0.2e-3

    def f(y):
        p, s, v = y
        return np.array([beta / (v0 + a * s) * (q - a * v), v, (p * a - m * G - b * v) / m])
    y = np.array([m * G / a, 0.1, 0.0])
    out, dt, k = [], 2e-5, 0
    for tk in t:
        while k * dt < tk - 1e-12:
            k1 = f(y)
            k2 = f(y + 0.5 * dt * k1)
            k3 = f(y + 0.5 * dt * k2)
            k4 = f(y + dt * k3)
            y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            k += 1
        out.append(y.copy())
    return np.array(out)


def test_an_effect_parameter_is_fitted_by_fit_on_independent_data(tmp_path):
    path = _lift_with_bound_friction(tmp_path)
    t = np.arange(0, 2.0, 0.002)
    y = _independent_lift(3.5e4, t)
    rng = np.random.default_rng(3)
    data = tmp_path / "lift.csv"
    rows = ["time [s],p [bar],s [m]"] + [f"{a:.4f},{p / 1e5 + rng.normal(0, 0.05):.5f},{s:.6f}"
                                          for a, (p, s, _) in zip(t, y)]
    data.write_text("\n".join(rows) + "\n")
    js = tmp_path / "cal.json"
    r = CliRunner().invoke(app, ["calibrate", str(path), str(data), "--fit",
                                 "cylinder.viscous_friction.coefficient=1e3:1e5", "--effects", "none",
                                 "--out", str(tmp_path / "cal"), "--json", str(js)])
    assert r.exit_code == 0, r.output
    fit = json.loads(js.read_text())["fit"]["cylinder.viscous_friction.coefficient"]
    assert fit["value"] == pytest.approx(3.5e4, rel=0.05)
