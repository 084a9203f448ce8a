from pathlib import Path

import pytest

from hydrolib.api import load_model

ROOT = Path(__file__).resolve().parents[1]
CIRCUITS = ROOT / "circuits"


@pytest.fixture(scope="session")
def crane():
    model, values = load_model(CIRCUITS / "crane.yaml")
    return model


@pytest.fixture(scope="session")
def crane_runs(crane):
    """The crane cycle at the designs the paper discusses (each simulated once per session)."""
    from hydrolib.solve.simulate import simulate
    designs = {"psi3": {"psi": 3.0}, "psi1": {"psi": 1.0}, "dcv": {"psi": 5.0, "cv_bt": 0.7e-6},
               "psi1.5": {"psi": 1.5, "cv_bt": 0.85e-6}, "psi5": {"psi": 5.0}}
    return {k: simulate(crane, values=v) for k, v in designs.items()}


def model_of(name):
    return load_model(CIRCUITS / f"{name}.yaml")[0]
