"""Section 5 on the crane: the objectives of eq. 32-34, the optimiser against the grid map, resume."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.analyses.optimize.evaluate import Evaluator
from hydrolib.analyses.metrics import read_metrics
from hydrolib.analyses.optimize.problem import design_error, load_error, read_optimize_spec, works
from hydrolib.analyses.optimize.study import grid_map, nominal_metrics, optimize

from .conftest import CIRCUITS, ROOT


@pytest.fixture(scope="module")
def problem(crane):
    ospec = read_optimize_spec(crane.spec, read_metrics(crane))
    values = dict(ospec.initial)
    ev = Evaluator(crane, values, tuple(v.name for v in ospec.variables), ospec.load, None)
    return ospec, ev, nominal_metrics(ev, ospec)


def m(o, p2=150.0, p3=100.0, xi=0.5, xi_min=0.4):
    return {"oscillation": o, "p2_ss_max": p2, "p3_ss_max": p3, "xi_cbv_mean": xi, "xi_cbv_ss_min": xi_min}


def test_objectives_follow_eq_32_to_34(problem):
    ospec, _, _ = problem
    nom = {"oscillation": 200.0}
    assert load_error("cbv+dcv", m(50.0), nom, ospec) == 0.25                       # eq. 32
    assert load_error("dcv", m(50.0, xi=0.8), nom, ospec) == pytest.approx(0.5 * 0.25 + 0.5 * 0.2)  # eq. 33
    assert load_error("cbv+dcv", m(1.0, p3=180.01), nom, ospec) == 1.0              # implicit constraint
    assert load_error("cbv+dcv", m(1.0, p3=180.0), nom, ospec) == 0.005             # on the limit: holds
    assert load_error("cbv+dcv", m(1.0, p2=250.01), nom, ospec) == 1.0
    assert load_error("cbv+dcv", None, nom, ospec) == 1.0                           # a failed simulation
    assert design_error("cbv+dcv", [m(50.0), m(1.0, p3=200)], nom, ospec) == pytest.approx(0.625)  # eq. 34
    assert works("dcv", [m(1, xi_min=1.0), m(1, xi_min=0.99)], ospec)
    assert not works("dcv", [m(1, xi_min=1.0), m(1, xi_min=0.5)], ospec)
    assert works("dcv", [m(1, xi_min=1.0), m(1, xi_min=0.5)], ospec, own_condition=False)


def test_nominal_design_is_the_paper_initial_one(problem, crane_runs):
    ospec, _, nominal = problem
    assert ospec.initial["psi"] == 3.0 and ospec.initial["cv_bt"] == 2e-6 and ospec.max_load == 5000.0
    from hydrolib.analyses.metrics import solution_metrics
    assert nominal["oscillation"] == pytest.approx(solution_metrics(crane_runs["psi3"])["oscillation"], rel=1e-9)


@pytest.mark.parametrize("concept", ["cbv+dcv", "dcv"])
def test_the_default_search_beats_all_but_two_grid_cells_for_every_seed(problem, concept):
    """The default start (a scan, then a Complex per best ψ) beats all but at most two of the 7 x 16
    grid cells for every seed, at no more than twice the paper's single complex's evaluations
    (median 26 for cbv+dcv, 43 for dcv, measured in bench/bench_optimize.py)."""
    ospec, ev, o_nom = problem
    gm = grid_map(ev, concept, ospec, 3000.0, o_nom)
    assert gm.e.shape == (7, 16) and gm.feasible.any() and not gm.feasible.all()
    for seed in range(3):
        opt = optimize(ev, concept, ospec, 3000.0, o_nom, seed=seed)
        assert opt.design["psi"] in ospec.variables[0].values
        assert int((gm.e < opt.e).sum()) <= 2, (seed, opt.design, opt.e)
        assert opt.evaluations <= 2 * {"cbv+dcv": 26, "dcv": 43}[concept]
    paper = optimize(ev, concept, ospec.with_(start="random"), 3000.0, o_nom, seed=0)   # still there
    assert paper.design["psi"] in ospec.variables[0].values and paper.history[0][0] != opt.history[0][0]
    assert gm.e.min() < 0.15  # throttling with the return edge removes most of the oscillation


def test_classical_concept_only_moves_psi(problem):
    ospec, ev, o_nom = problem
    opt = optimize(ev, "classical", ospec, 3000.0, o_nom)
    assert {d["cv_bt"] for d, _ in opt.history} == {2e-6}
    assert opt.design["psi"] == 1.0  # the lowest pilot ratio damps most (paper, section 5.1)


def _cli(out, *extra):
    return [sys.executable, "-m", "cli", "optimize", str(CIRCUITS / "crane.yaml"), "--concept", "cbv+dcv",
            "--search-load-range", "--out", str(out), "--json", str(out / "r.json"), *extra]


def test_resume_after_a_killed_run_gives_the_same_result(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    full, cut = tmp_path / "full", tmp_path / "cut"
    subprocess.run(_cli(full), check=True, env=env, capture_output=True)
    proc = subprocess.Popen(_cli(cut), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = cut / "evaluations.csv"
    t0 = time.time()
    while time.time() - t0 < 120 and not (log.exists() and len(log.read_text().splitlines()) > 150):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = len(log.read_text().splitlines()) - 1
    assert not (cut / "r.json").exists() and done > 100
    r = subprocess.run(_cli(cut, "--resume"), env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    a, b = (json.loads((d / "r.json").read_text()) for d in (full, cut))
    assert a["best"] == b["best"] and a["load_range"] == b["load_range"] and a["stages"] == b["stages"]
    assert b["simulations"] < a["simulations"]    # the killed run's simulations were not repeated
    assert b["simulations"] + done >= a["simulations"]


def test_dask_local_cluster_gives_the_same_metrics(problem, crane):
    distributed = pytest.importorskip("distributed", reason="Dask is the optional extra hydro[dask]")
    from hydrolib.analyses.optimize.evaluate import DaskBackend
    ospec, ev, _ = problem
    designs = [({"psi": 1.5, "cv_bt": 0.85e-6}, 5000.0), ({"psi": 5.0, "cv_bt": 0.7e-6}, 3000.0)]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = Evaluator(crane, ospec.initial, ev.names, ospec.load, None,
                           backend=DaskBackend(client, CIRCUITS / "crane.yaml", None))
        got = remote.metrics(designs)
    want = ev.metrics(designs)
    for g, w in zip(got, want):
        assert g == pytest.approx(w, rel=1e-12)


def test_cli_errors_name_the_concept_and_the_yaml_line(tmp_path):
    r = CliRunner().invoke(app, ["optimize", str(CIRCUITS / "crane.yaml"), "--concept", "cbv"])
    assert r.exit_code == 2 and "unknown concept 'cbv'" in r.output and "cbv+dcv" in r.output
    bad = tmp_path / "bad.yaml"
    bad.write_text((CIRCUITS / "crane.yaml").read_text().replace("    cv_bt: {min:", "    cv_tb: {min:"))
    r = CliRunner().invoke(app, ["optimize", str(bad)])
    line = next(i for i, s in enumerate(bad.read_text().splitlines(), 1) if "cv_tb: {min:" in s)
    assert r.exit_code == 2 and f"bad.yaml:{line}:" in r.output and "'cv_tb' is not a circuit parameter" in r.output


def test_command_line_overrides_the_design_variables(problem, crane):
    from hydrolib.analyses.optimize.problem import override_variables
    ospec, _, _ = problem
    new = override_variables(crane.spec, ospec, ["psi=1,2", "cv_bt=0.6e-6:1e-6"])
    assert [v.values for v in new.variables] == [(1.0, 2.0), None]
    assert (new.variables[1].lo, new.variables[1].hi) == (0.6e-6, 1e-6)
    r = CliRunner().invoke(app, ["optimize", str(CIRCUITS / "crane.yaml"), "--variable", "cv_bt=2e-6:1e-6"])
    assert r.exit_code == 2 and "LO must be below HI" in r.output
    r = CliRunner().invoke(app, ["optimize", str(CIRCUITS / "crane.yaml"), "--variable", "beta=1:2"])
    assert r.exit_code == 2 and "NAME a circuit parameter" in r.output


@pytest.mark.parametrize("start", ["scan", "random"])
def test_max_evaluations_bounds_the_designs_of_a_whole_optimisation(tmp_path, start):
    """max_evaluations: 10 ran 35 simulations (the scan and two Complexes each had their own 10);
    now it bounds them all, and a finished run leaves no lock or partial result behind."""
    text = (CIRCUITS / "meter_out.yaml").read_text().replace("  max_evaluations: 60", "  max_evaluations: 10")
    (tmp_path / "m.yaml").write_text(text)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["optimize", str(tmp_path / "m.yaml"), "--start", start, "--restarts", "2",
                                 "--out", str(out), "--json", str(tmp_path / "r.json")])
    assert r.exit_code == 0, r.output
    res = json.loads((tmp_path / "r.json").read_text())
    rows = (out / "evaluations.csv").read_text().splitlines()[1:]
    assert 0 < len(rows) <= 10 and res["simulations"] <= 10   # one load case: one simulation per design
    assert not (out / ".hydro.lock").exists() and not (out / "optimize.partial.json").exists()
