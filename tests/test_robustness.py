"""hydro robustness: the probability of leaving a limit against its analytic value, sensitivities
that find the one tolerance that matters, a resumed run equal to an uninterrupted one, and bad
tolerances refused at their line (issue 16)."""
import json
import math

import pytest
from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS

METER = (CIRCUITS / "meter_out.yaml").read_text() + """
robustness:
  seed: 3
  tolerances:
    mass: {distribution: uniform, min: 1000 kg, max: 3000 kg}
    fluid.bulk_modulus: {distribution: normal, mean: 1.0e9 Pa, sd: 0.1e9 Pa}
  limits:
    v_lower: {min: -0.08 m/s}
"""


def _run(tmp_path, text, *extra):
    (tmp_path / "c.yaml").write_text(text)
    return CliRunner().invoke(app, ["robustness", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "out"),
                                    "--json", str(tmp_path / "r.json"), *extra])


def test_probability_of_lowering_too_fast_is_the_analytic_share_of_loads(tmp_path):
    """Steady v = -Cv sqrt(m g / A_p) / A_p: faster than 0.08 m/s above m* = (0.08 A_p^1.5 / Cv)² / g,
    so P = (3000 - m*) / 2000 for a uniform load; β does not enter the steady speed at all."""
    r = _run(tmp_path, METER, "--samples", "256")
    assert r.exit_code == 0, r.output
    res = json.loads((tmp_path / "r.json").read_text())
    a_p = math.pi / 4 * 0.08 ** 2
    m_star = (0.08 * a_p ** 1.5 / 2e-7) ** 2 / 9.81
    p = (3000 - m_star) / 2000
    got = res["metrics"]["v_lower"]
    assert 0.2 < p < 0.8
    assert got["interval"][0] <= p <= got["interval"][1]
    assert got["probability"] == pytest.approx(p, abs=0.03)           # quasi-Monte Carlo: close
    s = res["sensitivities"]["v_lower"]
    assert s["mass"] > 0.8 and s["fluid.bulk_modulus"] < 0.05
    assert res["samples"] == 256 and res["failed_simulations"] == 0


def test_a_resumed_run_equals_an_uninterrupted_one(tmp_path):
    assert _run(tmp_path, METER, "--samples", "96").exit_code == 0
    whole = json.loads((tmp_path / "r.json").read_text())
    log = tmp_path / "out" / "evaluations.csv"
    lines = log.read_text().splitlines()
    log.write_text("\n".join(lines[:40]) + "\n" + lines[40][:17])          # killed mid-row after 39 samples
    r = _run(tmp_path, METER, "--samples", "96", "--resume")
    assert r.exit_code == 0, r.output
    resumed = json.loads((tmp_path / "r.json").read_text())
    assert resumed["simulations"] == 96 - 39
    for key in ("metrics", "sensitivities", "samples"):
        assert resumed[key] == whole[key]


@pytest.mark.parametrize("old, new, message", [
    ("{distribution: uniform, min: 1000 kg, max: 3000 kg}", "{min: 1000 kg, max: 3000 kg}", "needs a distribution"),
    ("distribution: uniform, min: 1000 kg", "distribution: uniform, min: 4000 kg", "min < max"),
    ("distribution: normal, mean", "distribution: gaussian, mean", "unknown distribution 'gaussian'"),
    ("    mass: {", "    masss: {", "no parameter 'masss'"),
    ("v_lower: {min: -0.08 m/s}", "v_lowr: {min: -0.08 m/s}", "no metric 'v_lowr'"),
])
def test_a_bad_tolerance_or_limit_is_one_line_at_its_place(tmp_path, old, new, message):
    r = _run(tmp_path, METER.replace(old, new), "--samples", "8")
    assert r.exit_code == 2 and message in r.output and "c.yaml:" in r.output, r.output


def test_a_set_parameter_is_held_not_drawn(tmp_path):
    """--set mass=3000kg where mass has a tolerance: every sample at 3000 kg (the steady speed then
    the same in all), the tolerance not drawn and said; before, the samples ignored the --set."""
    r = _run(tmp_path, METER, "--samples", "8", "--set", "mass=3000kg")
    assert r.exit_code == 0, r.output
    assert "--set holds 'mass' at its value" in r.output
    res = json.loads((tmp_path / "r.json").read_text())
    assert res["parameters"]["mass"] == 3000.0
    import csv
    rows = list(csv.reader((tmp_path / "out" / "evaluations.csv").open()))
    assert not any(h.startswith("mass") for h in rows[0])        # only the bulk modulus is drawn
    speeds = {round(float(row[rows[0].index(next(h for h in rows[0] if h.startswith("v_lower")))]), 6) for row in rows[1:]}
    assert len(speeds) == 1                                      # β does not enter the steady speed


def test_more_samples_than_a_study_can_run_are_refused(tmp_path):
    r = _run(tmp_path, METER, "--samples", "1000000000000")
    assert r.exit_code == 2 and "--samples must be 1 ... 1048576" in r.output
