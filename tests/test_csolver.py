"""The C library (csolver.py: the circuit and solve/rodas.py translated, with rodas.c's glue) is the
same integrator as the numba and the plain-Python modules: the same numbers to the last bit, the
same step counts, the same failures."""
from pathlib import Path

import numpy as np
import pytest

from hydrolib.compile import csolver, sparsity
from hydrolib.api import load_model
from hydrolib.errors import SolverError
from hydrolib.solve.simulate import SolverOptions, simulate

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = sorted((ROOT / "circuits").glob("*.yaml"))
needs_cc = pytest.mark.skipif(csolver.compiler() is None, reason="no C compiler: the numba module runs instead")


@needs_cc
def test_crane_cycle_in_c_is_the_numba_cycle_bit_for_bit(crane):
    """The whole 25 s cycle at ψ = 3, the README's numbers: every state, record and counter."""
    c = simulate(crane, values={"psi": 3.0})
    assert c.stats["method"] == "RODAS4 (C)"
    numba_mod = crane.module(True)
    saved = crane._modules["c"]
    crane._modules["c"] = None          # the numba module, as without a compiler
    try:
        nb = simulate(crane, values={"psi": 3.0})
    finally:
        crane._modules["c"] = saved
    assert nb.stats["method"] == "RODAS4 (numba)" and numba_mod.__name__.endswith("nb")
    assert np.array_equal(c.y, nb.y) and np.array_equal(c.rec, nb.rec)
    for k in ("rhs_evals", "jacobians", "steps", "rejected"):
        assert c.stats[k] == nb.stats[k]


# two flow-sharing sections on one LS pump, a LuGre seal and a pressure-law cylinder: the kernels of
# the 40-state loader crane and of issue 28 in a circuit small enough (15 states) for the dense
# inverse, so C and the plain-Python twin must agree to the last bit (the machine itself factorises
# sparse: its C and its twin agree to rounding, which test_a_large_circuit_... checks on a line)
TWO_SECTIONS = """name: two_sections
fluid: {bulk_modulus: 1.2e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pump: {type: variable_pump, control: load_sensing, displacement: 20 cm^3/rev, speed: 1500 rpm,
         margin_pressure: 20 bar, leakage_coefficient: 0.01 l/min/bar, initial_fraction: 0}
  pump_line: {type: volume, volume: 0.5 l}
  ls_line: {type: volume, volume: 0.05 l}
  ls_bleed: {type: orifice, nominal_flow: 0.5 l/min, nominal_pressure_drop: 200 bar}
  a_valve: {type: valve_4_3, compensator: flow_sharing, rated_flow: 30 l/min, rated_pressure_drop: 20 bar}
  b_valve: {type: valve_4_3, compensator: flow_sharing, rated_flow: 20 l/min, rated_pressure_drop: 20 bar}
  a_cyl: {type: cylinder, piston_diameter: 63 mm, rod_diameter: 36 mm, stroke: 500 mm, piston_dead_volume: 0.2 l,
          rod_dead_volume: 0.2 l, static_friction: 200 N,
          effects: {pressure_law: {coefficient: 0.02, exponent: 0.6}}}
  b_cyl: {type: cylinder, piston_diameter: 50 mm, rod_diameter: 28 mm, stroke: 500 mm, piston_dead_volume: 0.2 l,
          rod_dead_volume: 0.2 l}
  b_seal: {type: lugre_friction, coulomb_force: 150 N, static_force: 250 N}
  a_load: {type: mass, mass: 1500 kg, initial_position: 0.05 m}
  b_load: {type: mass, mass: 800 kg, initial_position: 0.05 m}
  u_a: {type: profile, points: [[0 s, 0], [0.2 s, 0], [0.4 s, 1], [1.5 s, 1]]}
  u_b: {type: profile, points: [[0 s, 0], [0.3 s, 0], [0.5 s, 1], [1.5 s, 1]]}
connections:
  suction: [tank.t, pump.inlet, ls_bleed.b, a_valve.T, b_valve.T]
  supply: [pump.outlet, pump_line.a, a_valve.P, b_valve.P]
  ls: [ls_line.a, ls_bleed.a, pump.load_sense, a_valve.LS, b_valve.LS]
  a_p: [a_valve.A, a_cyl.piston]
  a_r: [a_valve.B, a_cyl.rod]
  a_m: [a_cyl.mech, a_load.mech]
  b_p: [b_valve.A, b_cyl.piston]
  b_r: [b_valve.B, b_cyl.rod]
  b_m: [b_cyl.mech, b_load.mech, b_seal.mech]
  ca: [u_a.out, a_valve.command]
  cb: [u_b.out, b_valve.command]
initial: {a_p: hold, b_p: hold, a_r: 5 bar, b_r: 5 bar, supply: 20 bar, ls: 0 bar}
outputs:
  p_pump: {signal: supply.p, unit: bar}
metrics: {t_end: 2 s}
"""


@needs_cc
def test_flow_sharing_lugre_and_the_pressure_law_in_c_are_their_python_twin(tmp_path):
    path = tmp_path / "two_sections.yaml"
    path.write_text(TWO_SECTIONS)
    model, values = load_model(path)
    assert model.n_states <= sparsity.SPARSE_MIN
    c = simulate(model, values=values, t_end=1.5)
    py = simulate(model, values=values, t_end=1.5, options=SolverOptions(compiled=False))
    assert c.stats["method"] == "RODAS4 (C)" and py.stats["method"] == "RODAS4 (python)"
    assert np.array_equal(c.y, py.y) and np.array_equal(c.rec, py.rec) and c.stats["steps"] == py.stats["steps"]
    assert np.ptp(c["a_valve.flow_ls"]) > 0 and np.ptp(c["b_seal.force"]) > 100   # the kernels did run


@needs_cc
@pytest.mark.parametrize("path", [p for p in BUNDLED if p.stem != "loader_crane"], ids=lambda p: p.stem)
def test_every_bundled_circuit_in_c_is_its_python_twin(path):
    """The first 2 s of each bundled circuit (but the 40-state machine: its kernels are in the test
    above, its sparse factor in the line's): C and the plain-Python module (the same source run
    by the interpreter) agree exactly, so the translation of the circuit and of the integrator hold."""
    model, values = load_model(path)
    c = simulate(model, values=values, t_end=2.0)
    py = simulate(model, values=values, t_end=2.0, options=SolverOptions(compiled=False))
    assert c.stats["method"] == "RODAS4 (C)" and py.stats["method"] == "RODAS4 (python)"
    assert np.array_equal(c.y, py.y) and np.array_equal(c.rec, py.rec)
    assert c.stats["steps"] == py.stats["steps"]
    # a batch that keeps only the declared outputs computes just those (the generated `outputs`,
    # the lines they need): the same numbers as the whole rhs
    from hydrolib.solve.simulate import simulate_batch
    names = list(model.spec.outputs)
    if names:
        kept = simulate_batch(model, thetas=np.array([c.theta]), t_end=2.0, keep=names)[0]
        assert all(np.array_equal(kept[n], c[n]) for n in names)


@needs_cc
def test_a_circuit_driven_by_data_in_c_is_its_python_twin_and_reads_the_data():
    """The seal bench driven by its measured s, v and p (uneven samples, gaps): C, plain Python and
    a C batch agree exactly, and every input is np.interp of its data at the output times."""
    from hydrolib.analyses.calibrate.data import load_experiments
    from hydrolib.solve.simulate import simulate_batch
    model, _ = load_model(ROOT / "circuits" / "seal_friction.yaml")
    exp = load_experiments(model, [ROOT / "tests" / "data" / "seal_friction" / "oring_1bar.csv"])[0]
    t_out = np.concatenate([exp.t[:400], [exp.t[400] + 0.003, exp.t[-1] + 1.0]])   # between samples, beyond
    run = dict(t_end=float(t_out[-1]), data=exp.inputs, t_out=t_out)
    c = simulate(model, **run)
    py = simulate(model, **run, options=SolverOptions(compiled=False))
    batch = simulate_batch(model, thetas=np.array([c.theta, c.theta]), **run)
    kept = simulate_batch(model, thetas=np.array([c.theta, c.theta]), keep=["F", "v"], **run)
    assert np.array_equal(c.rec, py.rec) and np.array_equal(c.rec, batch[1].rec)
    assert np.array_equal(kept[1]["F"], c["F"]) and np.array_equal(kept[0]["v"], c["v"])
    # the records-only pass of the plain-Python module (numba's twin) writes the same columns
    cols = np.array([model.layout.records.index("cylinder.force"), 0.0])
    out = np.zeros((t_out.size, 2))
    model.module(False).observe_cols(t_out, c.y, c.theta, _table(model, c, exp), cols, out)
    assert np.array_equal(out[:, 0], c["F"]) and np.array_equal(out[:, 1], c.rec[:, 0])
    # a batch that keeps declared outputs only computes just those (the generated `outputs`): the
    # same numbers, in C and in Python
    assert model.layout.output_records == [model.layout.records.index("cylinder.force")]
    only = simulate_batch(model, thetas=np.array([c.theta]), keep=["F"], **run)
    assert np.array_equal(only[0]["F"], c["F"])
    out = np.zeros((t_out.size, 1))
    model.module(False).observe_cols(t_out, c.y, c.theta, _table(model, c, exp), cols[:1], out, True)
    assert np.array_equal(out[:, 0], c["F"])
    for name, (t, v) in exp.inputs.items():
        assert np.allclose(c[name], np.interp(t_out, t, v), rtol=1e-12, atol=1e-12 * np.abs(v).max())


def _table(model, sol, exp):
    from hydrolib.solve.simulate import input_table
    return input_table(model, sol.theta.copy(), exp.inputs)


@needs_cc
def test_a_failure_in_c_is_the_same_failure(crane):
    """A step limit hit in C stops where the Python integrator stops, with the same message."""
    opt = SolverOptions(max_steps=50)
    with pytest.raises(SolverError) as c_err:
        simulate(crane, values={"psi": 3.0}, t_end=5.0, options=opt)
    with pytest.raises(SolverError) as py_err:
        simulate(crane, values={"psi": 3.0}, t_end=5.0, options=SolverOptions(max_steps=50, compiled=False))
    assert "step limit" in str(c_err.value) and str(c_err.value) == str(py_err.value)


def test_without_a_compiler_numba_runs(monkeypatch):
    """HYDRO_BACKEND=numba (or no cc on the PATH) gives the numba module, with the same API."""
    monkeypatch.setenv("HYDRO_BACKEND", "numba")
    assert csolver.compiler() is None
    model, values = load_model(ROOT / "circuits" / "orifice_volume.yaml")
    assert model.integrator(True) is model.module(True)


@needs_cc
def test_the_library_is_built_once_and_shared(tmp_path, monkeypatch):
    """The cache holds one library per C text; a second build finds it and compiles nothing."""
    monkeypatch.setenv("HYDRO_CACHE_DIR", str(tmp_path))
    text = "double twice(double x) { return 2.0 * x; }\n"
    a = csolver.build(text, csolver.compiler(), "probe")
    mtime = a.stat().st_mtime_ns
    b = csolver.build(text, csolver.compiler(), "probe")
    assert a == b and b.stat().st_mtime_ns == mtime
    assert [p.name for p in tmp_path.iterdir()] == [a.name]   # no source or temporary file left behind


@needs_cc
def test_a_forked_child_runs_batches_on_threads_of_its_own(crane):
    """The batch threads are kept between calls; a child forked after they started must not wait
    on its parent's threads (they do not exist in the child)."""
    import multiprocessing as mp
    from hydrolib.solve.simulate import simulate_batch
    th = np.array([crane.theta({"psi": 3.0})] * 2)
    first = simulate_batch(crane, thetas=th, t_end=1.0, keep=["p2"])[0]["p2"]
    ctx = mp.get_context("fork")
    with ctx.Pool(1) as pool:
        again = pool.apply_async(_batch_p2, (th,)).get(timeout=60)
    assert np.array_equal(again, first)


def _batch_p2(th):
    from hydrolib.solve.simulate import simulate_batch
    model, _ = load_model(ROOT / "circuits" / "crane.yaml")
    return simulate_batch(model, thetas=th, t_end=1.0, keep=["p2"])[0]["p2"]


def _chain(n):
    """A supply, n orifice + volume segments, a throttle to tank: a chain of n pressure states."""
    comps = ["  supply: {type: supply, pressure: 100 bar}", "  tank: {type: tank}",
             "  throttle: {type: orifice, nominal_flow: 5 l/min, nominal_pressure_drop: 50 bar}"]
    nets = ["  n_in: [supply.p, r0.a]", "  n_out: [throttle.b, tank.t]"]
    for i in range(n):
        comps += [f"  r{i}: {{type: orifice, nominal_flow: 5 l/min, nominal_pressure_drop: 1 bar}}",
                  f"  v{i}: {{type: volume, volume: 0.05 l}}"]
        nets.append(f"  n{i}: [r{i}.b, v{i}.a, {f'r{i + 1}.a' if i + 1 < n else 'throttle.a'}]")
    return "\n".join(["name: chain", "fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.001 bar}",
                      "components:", *comps, "connections:", *nets, "metrics: {t_end: 0.2 s}", ""])


@needs_cc
def test_a_large_circuit_factorises_sparse_in_both_backends_and_falls_back_safely(monkeypatch):
    """Above SPARSE_MIN states the integrator solves with its indexed sparse L U (an order from
    reverse Cuthill-McKee, no fill on a chain); here SPARSE_MIN is set to 16 and the straight-line
    L U is not written, so that a 24-state chain is large. The C library and the plain-Python
    module (numba's arithmetic without its compile) run that one text, bit for bit. With every
    pivot declared too small (PIVOT_MIN = 1e300) each step falls back to the dense inverse and
    gives the numbers of a module without the sparse structure, bit for bit; against that, the
    sparse trajectory agrees to rounding."""
    from hydrolib.read.circuit import loads_circuit
    from hydrolib.compile.compiler import compile_circuit
    monkeypatch.setattr(sparsity, "SPARSE_MIN", 16)
    monkeypatch.setattr(sparsity, "STRAIGHT_LU_MAX", 0)
    n = sparsity.SPARSE_MIN + 8
    model = compile_circuit(loads_circuit(_chain(n)))
    assert "SPARSE = 1" in model.source and "LU_NNZ = " in model.source
    c_sparse = simulate(model, 1.0)
    py_sparse = simulate(model, 1.0, options=SolverOptions(compiled=False))
    assert np.array_equal(c_sparse.y, py_sparse.y) and c_sparse.stats["steps"] == py_sparse.stats["steps"]
    monkeypatch.setattr(sparsity, "PIVOT_MIN", 1e300)
    refused = simulate(compile_circuit(loads_circuit(_chain(n))), 1.0)
    monkeypatch.setattr(sparsity, "SPARSE_MIN", 10 ** 6)
    dense = compile_circuit(loads_circuit(_chain(n)))
    assert "SPARSE = 0" in dense.source
    d = simulate(dense, 1.0)
    assert np.array_equal(refused.y, d.y) and refused.stats["steps"] == d.stats["steps"]
    np.testing.assert_allclose(c_sparse.y, d.y, rtol=1e-7, atol=1.0)   # Pa: rounding through the step control
    # the steady chain: every segment's orifice passes the throttle's flow, turbulent (Δp ≫ Δp_t),
    # Σ (q/Cv)² = p_S (own formula, eq. 4-6)
    cv_r, cv_t = 5 / 6e4 / 1e5 ** 0.5, 5 / 6e4 / 50e5 ** 0.5
    q = (100e5 / (n / cv_r ** 2 + 1 / cv_t ** 2)) ** 0.5
    end = c_sparse.y[-1, model.layout.state_index[f"n{n - 1}.p"]]
    assert end == pytest.approx((q / cv_t) ** 2, rel=1e-3)


@needs_cc
def test_the_straight_line_lu_is_one_text_in_both_backends_and_falls_back_safely(monkeypatch):
    """Up to STRAIGHT_LU_MAX states the step's L U is straight-line code in the generated module
    (sparsity.lu_kernels): the C library and the plain-Python twin run that one text, bit for bit.
    With every pivot refused (PIVOT_MIN = 1e300) each step falls back to the dense inverse with
    partial pivoting and gives the numbers of a module without the straight-line code, bit for
    bit; with the L U the same trajectory to rounding."""
    from hydrolib.compile import sparsity
    from hydrolib.read.circuit import loads_circuit
    from hydrolib.compile.compiler import compile_circuit
    n = 24
    text = _chain(n)
    lu = compile_circuit(loads_circuit(text))
    c, py = simulate(lu, 1.0), simulate(lu, 1.0, options=SolverOptions(compiled=False))
    assert "def lu_factor" in lu.source and "lu[" in lu.source
    assert np.array_equal(c.y, py.y) and c.stats["steps"] == py.stats["steps"]
    monkeypatch.setattr(sparsity, "PIVOT_MIN", 1e300)
    refused = simulate(compile_circuit(loads_circuit(text)), 1.0)
    monkeypatch.setattr(sparsity, "STRAIGHT_LU_MAX", 0)
    dense = compile_circuit(loads_circuit(text))
    assert "lu[" not in dense.source
    d = simulate(dense, 1.0)
    assert np.array_equal(refused.y, d.y) and refused.stats["steps"] == d.stats["steps"]
    twin = simulate(dense, 1.0, options=SolverOptions(compiled=False))
    assert np.array_equal(refused.y, twin.y)   # the fallback is the twin's dense inverse, bit for bit
    np.testing.assert_allclose(c.y, d.y, rtol=1e-7, atol=1.0)   # Pa: rounding through the step control


def test_the_generated_lu_solves_the_iteration_matrix(crane):
    """lu_factor and lu_solve of the crane's module against numpy's solve, on matrices with the
    crane's Jacobian pattern (random entries, a diagonal that makes them well posed), and a matrix
    whose first pivot vanishes is refused, not divided by."""
    mod, n = crane.module(False), crane.n_states
    rows, cols = np.nonzero(np.asarray(mod.JAC_BASE)[:, :n])   # the pattern (column n is t)
    rng = np.random.default_rng(7)
    lu, dinv, x = np.empty(mod.GEN_LU_NNZ), np.empty(n), np.empty(n)
    for _ in range(20):
        jac = np.zeros((n, n))
        jac[rows, cols] = rng.normal(size=rows.size) * 10.0 ** rng.uniform(-3, 3, rows.size)
        g = 10.0 ** rng.uniform(2, 6)
        b = rng.normal(size=n)
        assert mod.lu_factor(jac.ravel(), g, lu, dinv) > 0.5
        mod.lu_solve(lu, dinv, b, x)
        np.testing.assert_allclose(x, np.linalg.solve(g * np.eye(n) - jac, b), rtol=1e-9, atol=1e-15)
    first = int(mod.lu_factor.__doc__.split("[")[1].split(",")[0])   # the first row in the order
    jac = np.zeros((n, n))
    jac[first, first] = 1e3
    assert mod.lu_factor(jac.ravel(), 1e3, lu, dinv) < 0.5


def test_the_integrator_is_one_text_and_rodas_c_only_its_glue(crane):
    """RODAS4 is written once (solve/rodas.py): every function above its `# --- Python only ---`
    line is translated into the C library, and rodas.c holds none of the method's arithmetic
    (no tableau, no step, no Jacobian, no error norm), only allocation, batches and observation."""
    import ast
    solve = ROOT / "hydrolib" / "solve"
    text = (solve / "rodas.py").read_text().split("# --- template begins ---", 1)[1]
    shared, python_only = text.split("# --- Python only ---", 1)
    names = [n.name for n in ast.parse(shared).body if isinstance(n, ast.FunctionDef)]
    assert {"rodas_step", "jacobian", "jacobian_structure", "error_norm", "sparse_lu", "invert",
            "integrate_core"} <= set(names)
    model = crane
    c = csolver.c_source(model.source, model.n_states, len(model.layout.records))
    assert all(f"k_{name}(" in c for name in names)
    glue = (solve / "rodas.c").read_text()
    for mark in ("RO_", "pow(", "k_jacobian", "k_lu_", "sqrt(", "k_rodas_step"):
        assert mark not in glue, mark
    assert "integrate_core(" in python_only and "def rodas_step" not in python_only
