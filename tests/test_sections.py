"""One reading of the whole circuit: a typo in any section (a key, a name, a unit) is refused when
the circuit is loaded, by `hydro simulate` as by the command that reads it, one line at its place
with the valid names beside it; the errors of several sections come together."""
import pytest
from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS

CRANE = (CIRCUITS / "crane.yaml").read_text()

CASES = [   # (section, the file's text, the change, words the one error line holds)
    ("metrics", "    {kind: steady_max, signal: p2,", "    {kind: steady_max, sigal: p2,",
     "unknown metric key 'sigal' (did you mean 'signal'?); keys: kind, signal"),
    ("sizing: key", "  buckling_safety: 4 ", "  bucling_safety: 4 ", "did you mean 'buckling_safety'"),
    ("sizing: unit", "  max_force: 195 kN ", "  max_force: 195 bar ", "'195 bar' is a pressure; expected a force"),
    ("optimize", "\n  variables:\n", "\n  variablez:\n",
     "unknown optimize setting 'variablez' (did you mean 'variables'?); settings: variables"),
    ("calibration", "  starts: 2                        # (chosen)", "  startz: 2                        # (chosen)",
     "unknown calibration setting 'startz' (did you mean 'starts'?); settings: fit, noise"),
    ("robustness: key", "  tolerances:                      # all (chosen)", "  tolerancez:                      # all (chosen)",
     "unknown robustness setting 'tolerancez' (did you mean 'tolerances'?)"),
    ("robustness: tolerance", "    cylinder.static_friction: {distribution: uniform, min: 290 N",
     "    cylinder.static_fricton: {distribution: uniform, min: 290 N", "did you mean 'cylinder.static_friction'"),
    ("robustness: limit", "    p3_ss_max: {max: 180 bar}      # the implicit", "    p3_ss_mx: {max: 180 bar}      # the implicit",
     "p3_ss_mx"),
    ("ratings", "robustness:                        # hydro robustness", "ratings: {rod_sde: 250 bar}\nrobustness:                        # hydro robustness",
     "no hydraulic net 'rod_sde'"),
    ("solver", "robustness:                        # hydro robustness", "solver: {rtl: 1e-6}\nrobustness:                        # hydro robustness",
     "unknown solver setting 'rtl' (did you mean 'rtol'?); settings: rtol, atol"),
    ("phases", "robustness:                        # hydro robustness", "phases: {lift: [5 s, 1 s]}\nrobustness:                        # hydro robustness",
     "a phase runs forward"),
]


@pytest.mark.parametrize("section, old, new, words", CASES, ids=[c[0] for c in CASES])
def test_a_typo_in_any_section_is_refused_by_simulate(tmp_path, section, old, new, words):
    assert old in CRANE, old
    path = tmp_path / "c.yaml"
    path.write_text(CRANE.replace(old, new, 1))
    r = CliRunner().invoke(app, ["simulate", str(path), "--out", str(tmp_path / "o")])
    lines = [ln for ln in r.output.splitlines() if ln.startswith("error:")]
    assert r.exit_code == 2 and len(lines) == 1, r.output
    assert "c.yaml:" in lines[0] and words in lines[0], lines[0]
    assert not (tmp_path / "o" / "results.csv").exists()


def test_the_errors_of_several_sections_come_together(tmp_path):
    text = CRANE
    for _, old, new, _ in (CASES[1], CASES[3], CASES[4]):
        text = text.replace(old, new, 1)
    path = tmp_path / "c.yaml"
    path.write_text(text)
    r = CliRunner().invoke(app, ["simulate", str(path), "--out", str(tmp_path / "o")])
    lines = [ln for ln in r.output.splitlines() if ln.startswith("error:")]
    assert r.exit_code == 2 and len(lines) == 3, r.output
    assert {ln.split(": ")[2].split(".")[0] for ln in lines} == {"sizing", "optimize", "calibration"}
