"""Each example circuit against a stored reference trace (tests/data), with a tolerance well above
the solver's own error (0.06 bar, bench/) and well below any physics change worth noticing."""
import numpy as np
import pytest

from hydrolib.api import load_model
from hydrolib.read.data import read_data
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS, ROOT

DATA = ROOT / "tests" / "data"


@pytest.mark.parametrize("circuit, sets, ref, tol", [
    ("crane", {"psi": "1.5", "cv_bt": "0.85e-6"}, "reference_crane_psi1.5.csv",
     {"p1": 0.5e5, "p2": 0.5e5, "p3": 0.5e5, "s": 0.5e-3}),
    ("cbv_bench", {}, "reference_cbv_bench.csv", {"p2": 0.1e5}),
])
def test_circuit_reproduces_its_reference_trace(circuit, sets, ref, tol):
    model, _ = load_model(CIRCUITS / f"{circuit}.yaml", sets)
    data = read_data(DATA / ref)
    sol = simulate(model)
    t = data["time"][1]
    for name, limit in tol.items():
        got = np.interp(t, sol.t, sol[name])
        assert np.abs(got - data[name][1]).max() < limit, name
