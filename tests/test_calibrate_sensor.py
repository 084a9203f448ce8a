"""The measurement chain as a place for the residual (issue 28, calibrate/sensor.py): an offset per
record of a force sensor is proposed, fitted, reported and taken out of the data before any
effect is chosen; it is refused where a fitted parameter makes the same level (a piston area at a
record's constant pressure); `hydro compare` predicts a new record as zeroed and with the offset
read at its standstill. The records are written here from the physical description of a seal
bench (own formulas: F = A·p + F_c·tanh(ṡ/v_0) + b, the chamber held at p, the rod driven by a
sine after a rest; tanh as the bundled seal bench declares its friction's transition), not by
hydrolib's kernels."""
import json
import math
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS

BORE = 25.0e-3             # m: the circuit's declared piston diameter, here not fitted
V0 = 3e-3                  # m/s
F_C = 4.0                  # N: the seal's static friction
NOISE = 0.05               # N


def seal_record(path, p_bar: float, offset: float, seed: int, rest: float = 0.5, t_end: float = 8.0):
    """One record at p_bar, 100 Hz: at rest for `rest` s, then s = 15 mm·(1 − cos 2π·0.4 (t − rest))
    (the speed starts from zero); the force sensor reads `offset` N more than the rod's force, with
    white noise of NOISE."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, t_end, 0.01)
    w = 2 * math.pi * 0.4
    moving = t >= rest
    s = np.where(moving, 15e-3 * (1.0 - np.cos(w * (t - rest))), 0.0)
    s_dot = np.where(moving, 15e-3 * w * np.sin(w * (t - rest)), 0.0)
    p = np.full_like(t, p_bar * 1e5)
    f = math.pi / 4 * BORE ** 2 * p + F_C * np.tanh(s_dot / V0) + offset + rng.normal(0.0, NOISE, t.size)
    rows = "\n".join(f"{a:.3f},{b * 1e3:.5f},{c / 1e5:.5f},{d:.5f}" for a, b, c, d in zip(t, s, p, f))
    path.write_text("time [s],s [mm],p [bar],F [N]\n" + rows + "\n")
    return path


def bench(tmp_path, fit_diameter: bool):
    """The bundled seal bench with the bore known (declared, not fitted) or fitted, as it ships."""
    text = (CIRCUITS / "seal_friction.yaml").read_text()
    if not fit_diameter:
        text = text.replace("    cylinder.piston_diameter: {min: 24 mm, max: 26 mm}      # the README's \"≈ 25 mm\"\n", "")
        assert "piston_diameter: {min" not in text
    path = tmp_path / "seal.yaml"
    path.write_text(text)
    return path


def calibrate(tmp_path, circuit, files):
    r = CliRunner().invoke(app, ["calibrate", str(circuit), *map(str, files), "--out", str(tmp_path / "cal"),
                                 "--json", str(tmp_path / "cal.json")])
    assert r.exit_code == 0, r.output
    return json.loads((tmp_path / "cal.json").read_text()), r.output


OFFSETS = {1: 0.8, 4: -0.3, 7: 0.2}   # N, what the sensor reads over the force, per record


def test_an_offset_per_record_is_traced_to_the_sensor_and_no_effect_is_taken_for_it(tmp_path):
    files = [seal_record(tmp_path / f"seal_{p}bar.csv", p, b, seed) for seed, (p, b) in enumerate(OFFSETS.items())]
    cal, out = calibrate(tmp_path, bench(tmp_path, fit_diameter=False), files)
    sensor = cal["sensor"]["F"]
    assert sensor["taken"] and sensor["unit"] == "N"
    got = {p: sensor["offsets"][f"seal_{p}bar"] for p in OFFSETS}
    for p, b in OFFSETS.items():   # each within 0.05 N; between records within 0.01 N (their common
        assert got[p] == pytest.approx(b, abs=0.05)                       # part trades with the friction
        assert got[p] - got[1] == pytest.approx(b - OFFSETS[1], abs=0.01)  # law's regularisation)
    assert "follows" not in sensor          # 0.8, -0.3, 0.2 N at 1, 4, 7 bar: no line in p
    assert cal["selected"] == []            # the physics is the declared law: nothing to add
    assert cal["error_after"]["signals"]["F"]["rms"] < 2 * NOISE
    assert re.search(r"force sensor of F reads \+0\.\d+ N in seal_1bar, -0\.\d+ N in seal_4bar", cal["verdict"])
    assert "measurement chain" in cal["verdict"]
    # a record it never saw, at 2.5 bar, its sensor 0.5 N off: as zeroed, the RMS is that offset;
    # with the offset read in its first 0.5 s at rest, the noise
    new = seal_record(tmp_path / "seal_2.5bar.csv", 2.5, 0.5, 9)
    r = CliRunner().invoke(app, ["compare", cal["calibrated_circuit"], str(new), "--out", str(tmp_path / "cmp"),
                                 "--json", str(tmp_path / "cmp.json")])
    assert r.exit_code == 0, r.output
    cmp = json.loads((tmp_path / "cmp.json").read_text())
    assert cmp["signals"]["F"]["rms"] == pytest.approx(0.5, abs=0.05)
    still = cmp["files"]["seal_2.5bar"]["standstill"]["F"]
    assert still["offset"] == pytest.approx(0.5, abs=0.05) and still["rows"] >= 40
    assert still["rms"] < 2 * NOISE


def test_records_read_by_a_zeroed_sensor_get_no_offset(tmp_path):
    files = [seal_record(tmp_path / f"seal_{p}bar.csv", p, 0.0, seed) for seed, p in enumerate(OFFSETS)]
    cal, _ = calibrate(tmp_path, bench(tmp_path, fit_diameter=False), files)
    sensor = cal["sensor"]["F"]
    assert not sensor["taken"] and sensor["delta_bic"] > -10
    assert all(abs(b) < 0.02 for b in sensor["offsets"].values())
    assert "reads" not in cal["verdict"]


def test_an_offset_the_piston_area_can_make_is_refused_and_named(tmp_path):
    """With the diameter fitted, each record's constant pressure makes A·p a level per record: an
    offset per record is the same column, and the report says so instead of fitting it."""
    files = [seal_record(tmp_path / f"seal_{p}bar.csv", p, b, seed) for seed, (p, b) in enumerate(OFFSETS.items())]
    cal, _ = calibrate(tmp_path, bench(tmp_path, fit_diameter=True), files)
    sensor = cal["sensor"]["F"]
    assert not sensor["taken"] and sensor["confounded_with"] == ["cylinder.piston_diameter"]
    assert "offsets" not in sensor
    assert "cannot be told from cylinder.piston_diameter" in cal["verdict"]


def test_a_record_that_never_rests_states_it_has_no_standstill(tmp_path):
    moving = seal_record(tmp_path / "moving.csv", 3.0, 0.0, 5, rest=0.0)
    r = CliRunner().invoke(app, ["compare", str(bench(tmp_path, fit_diameter=False)), str(moving),
                                 "--out", str(tmp_path / "cmp"), "--json", str(tmp_path / "cmp.json")])
    assert r.exit_code == 0, r.output
    still = json.loads((tmp_path / "cmp.json").read_text())["files"]["moving"]["standstill"]["F"]
    assert still["offset"] is None and "does not start at rest" in still["why"]


def test_two_runs_at_one_pressure_show_the_sensor_and_two_pressures_cannot(tmp_path):
    """Repeated runs at one operating point that differ in level can only be the sensor; two runs
    at different pressures always lie on a line in p, so their levels may as well be physics."""
    same = [seal_record(tmp_path / f"run_{k}.csv", 4.0, b, k) for k, b in enumerate((0.6, -0.2))]
    cal, _ = calibrate(tmp_path, bench(tmp_path, fit_diameter=False), same)
    sensor = cal["sensor"]["F"]
    assert sensor["taken"]
    assert sensor["offsets"]["run_0"] - sensor["offsets"]["run_1"] == pytest.approx(0.8, abs=0.01)
    apart = [seal_record(tmp_path / f"p_{p}.csv", p, b, k) for k, (p, b) in enumerate(((1.0, 0.6), (7.0, -0.2)))]
    cal, _ = calibrate(tmp_path, bench(tmp_path, fit_diameter=False), apart)
    sensor = cal["sensor"]["F"]
    assert not sensor["taken"] and sensor["follows"]["input"] == "p"
    assert "follow p" in cal["verdict"]


def test_a_fitted_parameter_that_moves_no_output_is_refused_at_its_line(tmp_path):
    """A LuGre friction beside the bench's cylinder: the rod's motion is prescribed by the data, so
    the drive takes the seal's force and the compared F (the cylinder's) never sees it. Fitting its
    Coulomb force would let it wander and make every standard error unknown: refused, exit 2, at
    its line in calibration.fit."""
    text = (CIRCUITS / "seal_friction.yaml").read_text()
    text = text.replace("  drive:\n", "  seal: {type: lugre_friction, coulomb_force: 4 N, static_force: 5 N}\n  drive:\n")
    text = text.replace("  rod: [cylinder.mech, drive.mech]", "  rod: [cylinder.mech, drive.mech, seal.mech]")
    text = text.replace("  fit:\n", "  fit:\n    seal.coulomb_force: {min: 0 N, max: 50 N}\n")
    circuit = tmp_path / "seal_lugre.yaml"
    circuit.write_text(text)
    line = text.splitlines().index("    seal.coulomb_force: {min: 0 N, max: 50 N}") + 1
    data = seal_record(tmp_path / "seal_3bar.csv", 3.0, 0.0, 1, t_end=3.0)
    r = CliRunner().invoke(app, ["calibrate", str(circuit), str(data), "--out", str(tmp_path / "cal")])
    assert r.exit_code == 2, r.output
    assert f"seal_lugre.yaml:{line}:" in r.output and "fit 'seal.coulomb_force' moves no compared output (F)" in r.output
    assert "Traceback" not in r.output



def test_offsets_at_one_pressure_are_told_from_the_bore_by_what_it_does_across_the_records(tmp_path):
    """Three runs of one stroke at one pressure (3 bar), the bore fitted: the bore's A·p moves
    every record by the same level, which an offset per record would take whole. Read as the
    records' differences (offsets that sum to zero), they are the sensor's, and the common level
    is the bore's: the differences come back within 0.02 N (before, the offsets were refused as
    'cannot be told from cylinder.piston_diameter')."""
    offsets = (0.8, -0.3, 0.2)
    files = [seal_record(tmp_path / f"run_{k}.csv", 3.0, b, seed=10 + k) for k, b in enumerate(offsets)]
    cal, out = calibrate(tmp_path, bench(tmp_path, fit_diameter=True), files)
    sensor = cal["sensor"]["F"]
    assert sensor["taken"], sensor.get("why")
    assert sensor["common_level"]["with"] == ["cylinder.piston_diameter"]
    got = [sensor["offsets"][f"run_{k}"] for k in range(3)]
    assert sum(got) == pytest.approx(0.0, abs=1e-9)
    mean = sum(offsets) / 3
    for g, b in zip(got, offsets):
        assert g == pytest.approx(b - mean, abs=0.02)
