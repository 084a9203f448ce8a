"""The machine's surfaces: a structural parameter (one the compiler reads) refused wherever a value
arrives after compiling, a record's glitch told from its signal, an output folder locked for the
whole of a run. The corpus (tests/corpus, group 'surfaces') holds each case at the command line;
these are the library's side and the ones a corpus case cannot hold (a second process)."""
import math
import subprocess
import sys
import time

import numpy as np
import pytest

from hydrolib.analyses.filters import worst_spike
from hydrolib.api import load_model
from hydrolib.errors import HydroError
from hydrolib.results.fmu import _fmu_params

from .conftest import CIRCUITS, ROOT


@pytest.fixture(scope="module")
def machine():
    return load_model(CIRCUITS / "loader_crane.yaml", {})[0]


def test_a_changed_segment_count_is_refused_after_compiling_and_the_same_one_is_not(machine):
    with pytest.raises(HydroError, match="fixes the circuit's structure"):
        machine.theta({"hose.segments": 8.0})
    th = machine.theta({"hose.segments": 6.0, "hose.length": 6.0})   # as compiled: nothing changes
    assert th[machine.layout.param_index["hose.length"]] == 6.0


def test_the_fmu_does_not_offer_a_structural_parameter(machine):
    names = [name for name, _ in _fmu_params(machine, {})]
    assert "hose.length" in names and "hose.segments" not in names


def test_set_recompiles_a_whole_segment_count():
    model = load_model(CIRCUITS / "loader_crane.yaml", {"hose.segments": "3"})[0]
    assert sum(s.startswith("hose.flow_") for s in model.layout.states) == 3


@pytest.mark.parametrize("make", [
    lambda t: np.where(t > 0.5, 200e5, 10e5),                              # a step, one sample wide
    lambda t: 1e5 * np.sin(2 * math.pi * 7 * t),                           # 14 samples a period
    lambda t: np.round(40 + 3 * np.sin(2 * math.pi * t), 1),               # quantised at 0.1
    lambda t: np.exp(-((t - 0.3) / 0.02) ** 2) * 300e5,                    # a sharp peak, 3 samples wide
    lambda t: 5 + np.random.default_rng(1).normal(0, 0.05, t.size),       # noise only
])
def test_a_signal_however_sharp_is_no_spike(make):
    t = np.arange(0.0, 1.0, 0.01)
    assert worst_spike(make(t)) is None


@pytest.mark.parametrize("value", [1e12, -5e9, 4e3])
def test_a_glitch_the_records_noise_cannot_explain_is_found_at_its_sample(value):
    t = np.arange(0.0, 2.0, 0.01)
    x = 40 + 4 * np.cos(2 * math.pi * t) + np.random.default_rng(2).normal(0, 0.05, t.size)
    x[123] = value
    k, ratio = worst_spike(x)
    assert k == 123 and ratio > 50


def test_a_second_run_into_a_locked_folder_is_refused_while_the_first_writes(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c",
                               "import sys, time; from pathlib import Path; "
                               "from hydrolib.folder_lock import folder_lock; "
                               f"folder_lock(Path({str(tmp_path)!r})); print('held', flush=True); time.sleep(30)"],
                              stdout=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        assert holder.stdout.readline().strip() == "held"
        for args in (["simulate", str(CIRCUITS / "meter_out.yaml"), "--out", str(tmp_path)],
                     ["export", str(CIRCUITS / "meter_out.yaml"), "--fmu", str(tmp_path / "m.fmu")]):
            r = subprocess.run([sys.executable, "-m", "cli", *args], capture_output=True, text=True, cwd=ROOT)
            assert r.returncode == 2 and "another hydro run" in r.stderr, r.stderr
        assert not (tmp_path / "results.csv").exists() and not (tmp_path / "m.fmu").exists()
    finally:
        holder.kill()
        holder.wait()
    time.sleep(0.1)
    r = subprocess.run([sys.executable, "-m", "cli", "simulate", str(CIRCUITS / "meter_out.yaml"), "--out",
                        str(tmp_path)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr                     # the killed holder's lock went with it
    assert not (tmp_path / ".hydro.lock").exists()         # and a run that ends leaves none behind
