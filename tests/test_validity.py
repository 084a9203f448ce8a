"""Warnings where a result leaves physics, and the cavitation effect that keeps it in (issue 14)."""
import json

import numpy as np
import pytest

from hydrolib.api import load_model, run_simulation
from hydrolib.analyses.metrics import solution_metrics
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS


def test_the_crane_at_psi_3_warns_of_tension_and_cavitation_keeps_p3_above_vapour(tmp_path, crane_runs):
    """The paper's model takes p3 to about -190 bar; with the fluid's cavitation effect the rod side
    stops at the vapour pressure, and the oscillation O is reported beside the paper model's."""
    r = run_simulation(CIRCUITS / "crane.yaml", {}, None, lambda name: tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    tension = [w for w in summary["warnings"] if w.startswith("rod_side (p3) below -1 bar")]
    assert tension and "minimum -19" in tension[0] and "cavitation effect" in tension[0], summary["warnings"]
    assert r["warnings"] == summary["warnings"]
    crane = load_model(CIRCUITS / "crane.yaml")[0]
    cav = simulate(crane, values={"fluid.cavitation.on": 1.0})
    assert cav["p3"].min() > -1.0e5 and crane_runs["psi3"]["p3"].min() < -150e5
    o_paper, o_cav = solution_metrics(crane_runs["psi3"])["oscillation"], solution_metrics(cav)["oscillation"]
    assert 0.3 * o_paper < o_cav < 0.9 * o_paper      # still oscillating, less violently


def test_a_cylinder_driven_to_its_stroke_end_is_held_by_the_stop_and_warned(tmp_path):
    """The valve-lift circuit with the valve held open past the end of the 500 mm stroke: the end
    stop holds the rod (overtravel below a millimetre), the piston pressure stays bounded by the
    160 bar supply, and the warning names the end it passed."""
    text = (CIRCUITS / "valve_lift.yaml").read_text() \
        .replace("[2.5 s, 0.6], [2.7 s, 0]", "[5.5 s, 0.6], [5.7 s, 0]").replace("  t_end: 4 s", "  t_end: 6 s")
    f = tmp_path / "lift.yaml"
    f.write_text(text)
    out = tmp_path / "o"
    out.mkdir()
    r = run_simulation(f, {}, None, lambda name: out)
    sol = r["solution"]
    assert sol["s"].max() < 0.5 + 1e-3
    assert sol["p_piston"].max() < 161e5                      # the supply bounds it, no 28 000 bar
    assert any("past its extended end (s = 500 mm)" in w and "end stop holds" in w for w in r["warnings"]), r["warnings"]


def test_a_pressure_above_a_declared_rating_is_warned_with_the_net_and_the_rating(tmp_path):
    """valve_lift declares 210 bar ratings; on a 250 bar supply, held open against the end stop, the
    piston side reaches the supply: above its rating, warned with the net, the rating and the peak."""
    text = (CIRCUITS / "valve_lift.yaml").read_text().replace("pressure: 160 bar", "pressure: 250 bar") \
        .replace("[2.5 s, 0.6], [2.7 s, 0]", "[5.5 s, 0.6], [5.7 s, 0]").replace("  t_end: 4 s", "  t_end: 6 s")
    f = tmp_path / "lift.yaml"
    f.write_text(text)
    r = run_simulation(f, {}, None, lambda name: tmp_path)
    rated = [w for w in r["warnings"] if "above its rating of 210 bar" in w]
    assert rated and rated[0].startswith("piston_side (p_piston)") and "maximum 2" in rated[0], r["warnings"]
    assert not [w for w in run_simulation(CIRCUITS / "valve_lift.yaml", {}, None, lambda name: tmp_path)["warnings"]
                if "rating" in w]


def test_a_rating_on_a_net_that_does_not_exist_is_one_error_at_its_line(tmp_path):
    from hydrolib.errors import HydroError
    f = tmp_path / "lift.yaml"
    f.write_text((CIRCUITS / "valve_lift.yaml").read_text().replace("  rod_side: 210 bar", "  rod_sid: 210 bar"))
    with pytest.raises(HydroError, match=r"lift.yaml:\d+:\d+: ratings.rod_sid: no hydraulic net 'rod_sid'"):
        run_simulation(f, {}, None, lambda name: tmp_path)
