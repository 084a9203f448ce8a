"""Writes tests/corpus/cases.json: broken, extreme and hostile inputs, one case each (issue 17).

Each case is a command line and the files it reads (text, or bytes as latin-1/base64). The test
(tests/test_corpus.py) runs every case and asserts: exit 2 with `error:` lines and no traceback,
or exit 0 with finite results — never a traceback, never NaN with exit 0, never a hang.
Run `python tests/corpus/make_corpus.py` after changing it; the JSON is committed.
"""
from __future__ import annotations

import base64
import json
import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
CIRCUITS = HERE.parents[1] / "circuits"
CRANE = (CIRCUITS / "crane.yaml").read_text()
METER = (CIRCUITS / "meter_out.yaml").read_text()
CHARGE = (CIRCUITS / "volume_charge.yaml").read_text()
BENCH = (CIRCUITS / "cbv_bench.yaml").read_text()
SEAL = (CIRCUITS / "seal_friction.yaml").read_text()

CASES: list[dict] = []


def case(group, name, args, files=None, binary=None, says="", absent=(), errors=None, expect=None):
    """`says`: text stderr must hold (the warning or error that names the cause); `absent`: files
    the run must not leave; `errors`: the exact number of error lines (no cascade); `expect`: the
    exit code, where VALID below does not decide it."""
    CASES.append({"group": group, "name": name, "args": args, "files": files or {},
                  "binary": {k: base64.b64encode(v).decode() for k, v in (binary or {}).items()},
                  "says": says, "absent": list(absent), "errors": errors, "expect_code": expect})


def sim(group, name, text, *extra, base="c.yaml"):
    case(group, name, ["simulate", base, "--t-end", "0.2", "--out", "out", *extra], {base: text})


def swap(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


# --- YAML structure and encodings --------------------------------------------------------------
for name, body in {
    "empty": "", "only_comment": "# nothing\n", "top_list": "- a\n- b\n", "top_scalar": "crane\n",
    "tab_indent": "name: x\ncomponents:\n\tpump: {type: flow_source}\n", "unclosed": "name: [x\n",
    "self_alias": "a: &a [*a]\n", "alias_bomb": "a: &a [1,1,1,1,1,1,1,1,1]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n"
    "c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]\ne: [*d,*d,*d,*d,*d,*d,*d,*d,*d]\n",
    "merge_key": "base: &b {type: tank}\ncomponents:\n  t: {<<: *b}\n",
    "python_tag": "name: !!python/object/apply:os.system ['echo hi']\n",
    "python_tag_map": "components: !!python/object:collections.OrderedDict {}\n",
    "binary_tag": "name: !!binary aGVsbG8=\n", "int_tag": "name: !!int abc\n", "custom_tag": "name: !foo bar\n",
    "deep_lists": "a: " + "[" * 10000 + "]" * 10000 + "\n", "deep_maps": "a: " + "{b: " * 200 + "1" + "}" * 200 + "\n",
    "duplicate_top": "name: a\nname: b\n", "nan_name": "name: .nan\n", "null_components": "name: x\ncomponents:\n",
    "key_is_list": "? [a, b]\n: 1\n", "huge_string": "name: " + "x" * 3_000_000 + "\n",
}.items():
    sim("yaml", name, body)
sim("yaml", "crane_with_bom_runs", "\ufeff" + CRANE)
case("yaml", "latin1", ["simulate", "c.yaml"], binary={"c.yaml": METER.replace("(chosen)", "(chosen, réf)").encode("latin-1")})
case("yaml", "utf16", ["simulate", "c.yaml"], binary={"c.yaml": CRANE.encode("utf-16")})
case("yaml", "nul_byte", ["simulate", "c.yaml"], binary={"c.yaml": CRANE.encode()[:200] + b"\x00" + CRANE.encode()[200:]})
case("yaml", "missing_file", ["simulate", "nope.yaml"])
case("yaml", "folder_as_circuit", ["simulate", "."])

# --- circuit schema ----------------------------------------------------------------------------
SCHEMA = [
    ("unknown_section", "fluid:", "fluids:"),
    ("unknown_type", "type: counterbalance_valve", "type: counterbalanse_valve"),
    ("type_as_list", "type: counterbalance_valve", "type: [counterbalance_valve]"),
    ("type_missing", "    type: counterbalance_valve\n", ""),
    ("misspelt_param", "    crack_pressure: 235 bar", "    crack_presure: 235 bar"),
    ("no_unit", "    piston_dead_volume: 0.5 l", "    piston_dead_volume: 0.5"),
    ("wrong_quantity", "pilot_ratio: $psi", "pilot_ratio: 4 bar"),
    ("null_param", "    crack_pressure: 235 bar", "    crack_pressure: ~"),
    ("nan_param", "    crack_pressure: 235 bar", "    crack_pressure: .nan"),
    ("nan_text_param", "    crack_pressure: 235 bar", "    crack_pressure: nan bar"),
    ("inf_param", "    crack_pressure: 235 bar", "    crack_pressure: inf bar"),
    ("negative_volume", "    piston_dead_volume: 0.5 l", "    piston_dead_volume: -0.5 l"),
    ("zero_volume", "{type: line, volume: 1.5 l}", "{type: line, volume: 0 l}"),
    ("zero_bulk", "bulk_modulus: 1.0e9 Pa", "bulk_modulus: 0 Pa"),
    ("negative_bulk", "bulk_modulus: 1.0e9 Pa", "bulk_modulus: -1e9 Pa"),
    ("rod_larger", "rod_diameter: 80 mm", "rod_diameter: 130 mm"),
    ("rod_equal", "rod_diameter: 80 mm", "rod_diameter: 125 mm"),
    ("bool_param", "    crack_pressure: 235 bar", "    crack_pressure: true"),
    ("list_param", "    crack_pressure: 235 bar", "    crack_pressure: [235 bar]"),
    ("name_only", None, "name: crane\n"),
    ("name_trailing_newline", "name: crane", 'name: "crane\\n"'),
    ("name_300", "name: crane", "name: " + "c" * 300),
    ("name_slash", "name: crane", "name: ../crane"),
    ("name_markup", "name: crane", "name: '[red]x[/red]'"),
    ("component_bad_name", "  supply: {type: supply", "  sup-ply: {type: supply"),
    ("component_as_list", "  tank: {type: tank, pressure: 0 bar}", "  tank: [tank]"),
    ("unknown_effect", "    end_stop_damping: 3.0e6 N*s/m  # (ref)", "    end_stop_damping: 3.0e6 N*s/m\n    effects: {bogus: {}}"),
    ("effect_param_unknown", "    end_stop_damping: 3.0e6 N*s/m  # (ref)",
     "    end_stop_damping: 3.0e6 N*s/m\n    effects: {leakage: {coef: 1e-12 m^3/s/Pa}}"),
    ("effect_param_bound_unknown", "    end_stop_damping: 3.0e6 N*s/m  # (ref)",
     "    end_stop_damping: 3.0e6 N*s/m\n    effects: {leakage: {coefficient: $leak}}"),
    ("effect_param_nan", "    end_stop_damping: 3.0e6 N*s/m  # (ref)",
     "    end_stop_damping: 3.0e6 N*s/m\n    effects: {leakage: {coefficient: .nan}}"),
    ("effects_as_number", "    end_stop_damping: 3.0e6 N*s/m  # (ref)", "    end_stop_damping: 3.0e6 N*s/m\n    effects: 3"),
    ("unknown_parameter_ref", "pilot_ratio: $psi", "pilot_ratio: $pis"),
    ("parameter_nan", "psi: {value: 3,", "psi: {value: .nan,"),
    ("parameter_null", "psi: {value: 3,", "psi: {value: ~,"),
    ("parameter_text", "psi: {value: 3,", "psi: {value: three,"),
    ("parameter_bad_name", "  psi: {value: 3,", "  'p si': {value: 3,"),
    ("parameter_unused", "  mass: {value: 5000 kg", "  spare: {value: 1, doc: x}\n  mass: {value: 5000 kg"),
    ("parameter_out_of_range", "psi: {value: 3,", "psi: {value: -3,"),
    ("edges_missing", "      PA: {overlap: 0.1}           # 10 % overlap (Table 2)\n", ""),
    ("edge_unknown", "      PA: {overlap: 0.1}", "      PX: {overlap: 0.1}"),
    ("edge_points_unsorted", "[[-0.02, 0], [0.10, 0.03], [1.0, 1.0]]", "[[0.10, 0.03], [-0.02, 0], [1.0, 1.0]]"),
    ("edge_points_text", "[[-0.02, 0], [0.10, 0.03], [1.0, 1.0]]", "[[a, 0], [0.10, 0.03], [1.0, 1.0]]"),
    ("edge_points_too_many", "[[-0.02, 0], [0.10, 0.03], [1.0, 1.0]]", "[" + ", ".join(f"[{i / 10}, 0]" for i in range(10)) + "]"),
    ("ramp_equals_duration", "    ramp_time: 1.5 s", "    ramp_time: 10 s"),
    ("duration_zero", "    duration: 10 s", "    duration: 0 s"),
    ("output_unknown_signal", "  p1: {signal: line.p, unit: bar}", "  p1: {signal: nowhere.p, unit: bar}"),
    ("output_bad_unit", "  p1: {signal: line.p, unit: bar}", "  p1: {signal: line.p, unit: furlong}"),
    ("output_wrong_dimension", "  p1: {signal: line.p, unit: bar}", "  p1: {signal: line.p, unit: mm}"),
    ("output_newline_name", "  p1: {signal: line.p, unit: bar}", '  "p1\\nINJECTED": {signal: line.p, unit: bar}'),
    ("output_script_name", "  p1: {signal: line.p, unit: bar}", "  '<script>': {signal: line.p, unit: bar}"),
    ("output_path_name", "  p1: {signal: line.p, unit: bar}", "  '../../p1': {signal: line.p, unit: bar}"),
    ("input_not_signal", "  u_ref: {net: u_ref, unit: \"-\"}", "  u_ref: {net: line, unit: \"-\"}"),
    ("initial_bad", "  piston_side: hold ", "  piston_side: lots "),
    ("initial_unknown_net", "  piston_side: hold ", "  nowhere: hold "),
    ("initial_two_holds", "  piston_side: hold ", "  piston_side: hold\n  rod_side: hold "),
    ("description_html", "description: Boom crane", "description: <script>alert(1)</script> Boom crane"),
]
for name, old, new in SCHEMA:
    sim("schema", name, new if old is None else swap(CRANE, old, new))

# --- nets --------------------------------------------------------------------------------------
NETS = [
    ("port_twice", "[tank.t, dcv.T]", "[tank.t, dcv.T, dcv.P]"),
    ("port_in_none", "  rod: [cylinder.mech, boom.mech]\n", "  rod: [boom.mech]\n"),
    ("unknown_port", "[cbv.load, cylinder.piston]", "[cbv.lode, cylinder.piston]"),
    ("unknown_component", "[cbv.load, cylinder.piston]", "[cbvv.load, cylinder.piston]"),
    ("no_dot", "[cbv.load, cylinder.piston]", "[cbv, cylinder.piston]"),
    ("number_port", "[cbv.load, cylinder.piston]", "[3, cylinder.piston]"),
    ("mixed_domains", "  rod: [cylinder.mech, boom.mech]", "  rod: [cylinder.mech, boom.mech, tank2.t]\n  spare: []"),
    ("empty_net", "  rod: [cylinder.mech, boom.mech]", "  rod: [cylinder.mech, boom.mech]\n  spare: []"),
    ("net_as_map", "  rod: [cylinder.mech, boom.mech]", "  rod: {a: cylinder.mech}"),
    ("net_bad_name", "  rod: [cylinder.mech, boom.mech]", "  'r od': [cylinder.mech, boom.mech]"),
    ("no_volume", "[dcv.A, line_volume.a]", "[dcv.A]\n  spare: [line_volume.a]"),
    ("two_pressure_sources", "  supply_line: [supply.p, dcv.P]", "  supply_line: [supply.p, dcv.P, tank.t]"),
    ("two_drivers", "  u_ref: [controller.command, dcv.command]", "  u_ref: [controller.command, dcv.command, reference.velocity]"),
    ("signal_no_driver", "  v_ref: [reference.velocity, controller.velocity_ref]", "  v_ref: [controller.velocity_ref]\n  v2: [reference.velocity]"),
    ("algebraic_loop", "  u_ref: [controller.command, dcv.command]", "  u_ref: [controller.command, dcv.command, controller.position]"),
    ("connections_list", "connections:\n", "connections:\n  - [a.b]\nconnections_:\n"),
]
for name, old, new in NETS:
    text = swap(CRANE, old, new)
    if name == "mixed_domains":
        text = swap(text, "  tank: {type: tank, pressure: 0 bar}", "  tank: {type: tank, pressure: 0 bar}\n  tank2: {type: tank}")
    sim("nets", name, text)

# --- --set -------------------------------------------------------------------------------------
for name, value in {
    "unknown": "pis=2", "no_equals": "psi", "empty_value": "psi=", "nan": "psi=nan", "inf": "psi=inf",
    "minus_inf": "psi=-inf", "text": "psi=abc", "wrong_unit": "mass=3 bar", "unit_ok": "mass=3000 kg",
    "bare_si": "cv_bt=0.7e-6", "negative_mass": "mass=-5 kg", "huge_mass": "mass=1e30 kg",
    "component_param": "cbv.crack_pressure=240 bar", "component_unknown": "cvb.crack_pressure=240 bar",
    "component_param_unknown": "cbv.crack=240 bar", "component_out_of_range": "cbv.pilot_ratio=500",
    "effect_param": "cylinder.leakage.coefficient=1e-12", "component_nan": "cbv.crack_pressure=nan",
    "markup": "[red]x[/red]=1", "newline": "psi=3\nx", "zero_psi": "psi=0", "spaces": " psi = 2 ",
    "double_equals": "psi==2", "unit_only": "mass=kg", "percent": "psi=50 %",
}.items():
    case("set", name, ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out", "--set", value], {"c.yaml": CRANE})

# --- options -----------------------------------------------------------------------------------
OPTIONS = {
    "t_end_zero": ["simulate", "m.yaml", "--t-end", "0"], "t_end_negative": ["simulate", "m.yaml", "--t-end", "-1"],
    "t_end_huge": ["simulate", "m.yaml", "--t-end", "1e9"], "t_end_nan": ["simulate", "m.yaml", "--t-end", "nan"],
    "t_end_text": ["simulate", "m.yaml", "--t-end", "soon"], "t_end_short": ["simulate", "m.yaml", "--t-end", "0.5"],
    "out_is_file": ["simulate", "m.yaml", "--out", "m.yaml"], "out_markup": ["simulate", "m.yaml", "--out", "o[/x]"],
    "out_long": ["simulate", "m.yaml", "--out", "o" * 300], "json_is_folder": ["simulate", "m.yaml", "--json", "."],
    "unknown_option": ["simulate", "m.yaml", "--bogus"], "no_circuit": ["simulate"], "unknown_command": ["simulat", "m.yaml"],
    "seed_negative": ["optimize", "m.yaml", "--seed", "-1"], "seed_text": ["optimize", "m.yaml", "--seed", "x"],
    "workers_zero": ["optimize", "m.yaml", "--workers", "0"], "restarts_zero": ["optimize", "m.yaml", "--restarts", "0"],
    "concept_unknown": ["optimize", "m.yaml", "--concept", "cbv"], "method_unknown": ["optimize", "m.yaml", "--method", "nm"],
    "variable_nan": ["optimize", "m.yaml", "--variable", "cv=nan,1e-7"], "variable_empty": ["optimize", "m.yaml", "--variable", "cv="],
    "variable_reversed": ["optimize", "m.yaml", "--variable", "cv=2e-7:1e-7"], "variable_unknown": ["optimize", "m.yaml", "--variable", "cw=1:2"],
    "variable_commas_only": ["optimize", "m.yaml", "--variable", "cv=,,"], "min_load_without_load": ["optimize", "m.yaml", "--min-load", "100"],
    "search_without_load": ["optimize", "m.yaml", "--search-load-range"], "resume_empty_folder": ["optimize", "m.yaml", "--resume", "--out", "fresh"],
    "effects_unknown": ["calibrate", "m.yaml", "d.csv", "--effects", "cylinder.bogus"], "fit_unknown": ["calibrate", "m.yaml", "d.csv", "--fit", "bogus"],
    "fit_bad_range": ["calibrate", "m.yaml", "d.csv", "--fit", "cv=a:b"], "fit_reversed": ["calibrate", "m.yaml", "d.csv", "--fit", "cv=2e-7:1e-7"],
    "fit_outside_range": ["calibrate", "m.yaml", "d.csv", "--fit", "load.mass=-5:1"], "calibrate_no_data": ["calibrate", "m.yaml"],
    "components_unknown": ["components", "relief_valv"], "report_with_missing": ["report", "m.yaml", "--with", "nowhere"],
}
GOOD_DATA = "time [s],p [bar],s [m]\n" + "".join(f"{t / 100:.2f},{39.0 + 0.01 * t:.2f},{0.7 - 0.0008 * t:.4f}\n" for t in range(300))
for name, args in OPTIONS.items():
    case("options", name, args, {"m.yaml": METER, "d.csv": GOOD_DATA})

# --- measured data (CSV) -----------------------------------------------------------------------
HEAD = "time [s],p [bar],s [m]\n"
ROWS = "".join(f"{t / 100:.2f},{39.0 + 0.01 * t:.3f},{0.7 - 0.0008 * t:.5f}\n" for t in range(300))
DATA = {
    "header_only": HEAD, "one_row": HEAD + "0,39,0.7\n", "two_rows": HEAD + "0,39,0.7\n0.01,39,0.7\n",
    "empty": "", "blank_lines": HEAD + "\n\n" + ROWS, "all_nan_column": HEAD + "".join(f"{t / 100},nan,0.7\n" for t in range(50)),
    "inf_value": HEAD + ROWS.replace("39.000", "inf", 1), "text_value": HEAD + ROWS.replace("39.000", "high", 1),
    "duplicate_column": "time [s],p [bar],p [bar],s [m]\n" + "".join(f"{t / 100},39,40,0.7\n" for t in range(50)),
    "time_in_bar": "time [bar],p [bar],s [m]\n" + ROWS, "time_in_ms": "time [ms],p [bar],s [m]\n" + ROWS,
    "no_time": "p [bar],s [m]\n39,0.7\n39,0.7\n39,0.7\n", "time_not_first": "p [bar],time [s],s [m]\n39,0,0.7\n39,1,0.7\n39,2,0.7\n",
    "time_backwards": HEAD + "0,39,0.7\n0.02,39,0.7\n0.01,39,0.7\n0.03,39,0.7\n",
    "time_repeated": HEAD + "0,39,0.7\n0.01,39,0.7\n0.01,39,0.7\n0.03,39,0.7\n",
    "time_missing": HEAD + "0,39,0.7\n,39,0.7\n0.02,39,0.7\n0.03,39,0.7\n",
    "unknown_unit": "time [s],p [furlong],s [m]\n" + ROWS, "wrong_dimension": "time [s],p [mm],s [m]\n" + ROWS,
    "no_unit_brackets": "time,p,s\n" + ROWS, "short_row": HEAD + "0,39\n" + ROWS, "long_row": HEAD + "0,39,0.7,1\n" + ROWS,
    "no_matching_output": "time [s],q [l/min]\n" + "".join(f"{t / 100},1\n" for t in range(50)),
    "last_sample_far": HEAD + "0,39,0.7\n0.01,39,0.7\n10000000,39,0.7\n",
    "shorter_than_dynamics": HEAD + "0,39,0.7\n0.0001,39,0.7\n0.0002,39,0.7\n",
    "constant_signal": HEAD + "".join(f"{t / 100},39,0.7\n" for t in range(100)),
    "bom_header": "\ufeff" + HEAD + ROWS, "semicolons": HEAD.replace(",", ";") + ROWS.replace(",", ";"),
    "huge_numbers": HEAD + ROWS.replace("39.000", "1e300", 1), "markup_header": "time [s],[red]p[/red] [bar]\n0,1\n1,1\n2,1\n",
    "newline_in_field": HEAD + '0,"39\n40",0.7\n' + ROWS,
}
for name, text in DATA.items():
    case("csv", name, ["compare", "m.yaml", "d.csv", "--out", "out"], {"m.yaml": METER, "d.csv": text})
case("csv", "calibrate_too_short", ["calibrate", "m.yaml", "d.csv", "--fit", "cv=1e-7:4e-7", "--out", "out"],
     {"m.yaml": METER, "d.csv": DATA["shorter_than_dynamics"]})
case("csv", "calibrate_constant", ["calibrate", "m.yaml", "d.csv", "--fit", "cv=1e-7:4e-7", "--out", "out"],
     {"m.yaml": METER, "d.csv": DATA["constant_signal"]})
case("csv", "latin1_header", ["compare", "m.yaml", "d.csv"], {"m.yaml": METER},
     {"d.csv": ("time [s],p [bar],s [m],temp [°C]\n" + "".join(f"{t / 100},39,0.7,20\n" for t in range(50))).encode("latin-1")})
case("csv", "data_is_folder", ["compare", "m.yaml", "."], {"m.yaml": METER})
case("csv", "newline_file_name", ["calibrate", "m.yaml", "d\nname: injected.csv", "--effects", "none", "--fit",
                                  "cv=1e-7:4e-7", "--out", "out"],
     {"m.yaml": METER, "d\nname: injected.csv": GOOD_DATA})

# --- sizing ------------------------------------------------------------------------------------
SIZING = [
    ("no_section", "sizing:                            # design inputs", "sizing_:                            # design inputs"),
    ("unknown_input", "  buckling_safety: 4", "  bucling_safety: 4"),
    ("zero_force", "  max_force: 195 kN", "  max_force: 0 kN"),
    ("negative_force", "  max_force: 195 kN", "  max_force: -195 kN"),
    ("zero_efficiency", "  efficiency: 0.9", "  efficiency: 0"),
    ("negative_efficiency", "  efficiency: 0.9", "  efficiency: -0.9"),
    ("zero_inlet", "  inlet_pressure: 180 bar", "  inlet_pressure: 0 bar"),
    ("zero_buckling", "  buckling_safety: 4", "  buckling_safety: 0"),
    ("zero_margin", "  rod_side_margin: 20 bar", "  rod_side_margin: 0 bar"),
    ("sizes_empty", "  valve_sizes: [25 l/min", "  valve_sizes: []\n  x_: [25 l/min"),
    ("sizes_not_list", "  valve_sizes: [25 l/min, 40 l/min, 60 l/min, 80 l/min, 100 l/min, 130 l/min, 160 l/min]", "  valve_sizes: 25 l/min"),
    ("sizes_wrong_unit", "  valve_sizes: [25 l/min", "  valve_sizes: [25 bar"),
    ("datasheet_partial", "  cbv_datasheet: {flow: 120 l/min, pressure_drop: 16 bar}", "  cbv_datasheet: {flow: 120 l/min}"),
    ("loads_zero", "  load_cases: [5000 kg, 3000 kg, 1500 kg]", "  load_cases: [0 kg]"),
    ("force_text", "  max_force: 195 kN", "  max_force: lots"),
    ("sizing_as_list", "sizing:                            # design inputs of section 4 (Table 1, text)", "sizing: [1, 2]\nsizing_x:"),
]
for name, old, new in SIZING:
    text = swap(CRANE, old, new)
    if name == "sizes_empty":
        text = text.replace("  x_: [25 l/min", "  #").replace("valve_sizes: []\n  #", "valve_sizes: []\n  # ")
    case("sizing", name, ["size", "c.yaml", "--out", "out"], {"c.yaml": text})

# --- optimisation section ----------------------------------------------------------------------
OPT = [
    ("variables_list", "    cv: {min: 0.5e-7 m^3/s/Pa^0.5, max: 5.0e-7 m^3/s/Pa^0.5}", "    - cv"),
    ("values_empty", "    cv: {min: 0.5e-7 m^3/s/Pa^0.5, max: 5.0e-7 m^3/s/Pa^0.5}", "    cv: {values: []}"),
    ("values_nan", "    cv: {min: 0.5e-7 m^3/s/Pa^0.5, max: 5.0e-7 m^3/s/Pa^0.5}", "    cv: {values: [.nan]}"),
    ("min_above_max", "    cv: {min: 0.5e-7 m^3/s/Pa^0.5, max: 5.0e-7 m^3/s/Pa^0.5}", "    cv: {min: 5e-7 m^3/s/Pa^0.5, max: 1e-7 m^3/s/Pa^0.5}"),
    ("unknown_variable", "    cv: {min: 0.5e-7", "    cw: {min: 0.5e-7"),
    ("objective_unknown_metric", "    - {metric: v_lower, target: -0.05}", "    - {metric: speed, target: -0.05}"),
    ("objective_nan_weight", "    - {metric: v_lower, target: -0.05}", "    - {metric: v_lower, target: -0.05, weight: .nan}"),
    ("objective_text_weight", "    - {metric: v_lower, target: -0.05}", "    - {metric: v_lower, target: -0.05, weight: a}"),
    ("objective_empty", "  objective:\n    - {metric: v_lower, target: -0.05}   # |v - (-50 mm/s)|", "  objective: []"),
    ("constraint_unknown_metric", "    p_peak: {max: 100 bar}", "    p_top: {max: 100 bar}"),
    ("constraint_no_bound", "    p_peak: {max: 100 bar}", "    p_peak: {}"),
    ("constraint_wrong_unit", "    p_peak: {max: 100 bar}", "    p_peak: {max: 100 mm}"),
    ("constraint_negative", "    p_peak: {max: 100 bar}", "    p_peak: {max: -100 bar}"),
    ("constraint_list", "    p_peak: {max: 100 bar}", "    p_peak: [100 bar]"),
    ("max_evaluations_zero", "  max_evaluations: 60", "  max_evaluations: 0"),
    ("max_evaluations_text", "  max_evaluations: 60", "  max_evaluations: many"),
    ("tolerance_negative", "  tolerance: 1.0e-4", "  tolerance: -1"),
    ("unknown_setting", "  tolerance: 1.0e-4", "  tolerence: 1.0e-4"),
    ("load_unknown", "  tolerance: 1.0e-4", "  tolerance: 1.0e-4\n  load: weight\n  min_load: 100 kg"),
    ("load_without_min", "  tolerance: 1.0e-4", "  tolerance: 1.0e-4\n  load: mass"),
    ("load_step_zero", "  tolerance: 1.0e-4", "  tolerance: 1.0e-4\n  load: mass\n  min_load: 1000 kg\n  load_step: 0 kg"),
    ("load_step_negative", "  tolerance: 1.0e-4", "  tolerance: 1.0e-4\n  load: mass\n  min_load: 1000 kg\n  load_step: -500 kg"),
    ("min_load_above_max", "  tolerance: 1.0e-4", "  tolerance: 1.0e-4\n  load: mass\n  min_load: 9000 kg"),
    ("concept_fixed_unknown", "  tolerance: 1.0e-4", "  tolerance: 1.0e-4\n  concepts: {a: {fixed: [zz]}}"),
    ("concept_as_list", "  tolerance: 1.0e-4", "  tolerance: 1.0e-4\n  concepts: [a, b]"),
    ("no_section", "optimize:", "optimize_x:"),
]
for name, old, new in OPT:
    text = swap(METER, old, new)
    if name == "no_section":
        text = text.replace("optimize_x:", "optimize_x:").replace("optimize_x:", "# optimize:\nx_optimize:")
    case("optimize", name, ["optimize", "m.yaml", "--out", "out"], {"m.yaml": text})

# --- calibration section -----------------------------------------------------------------------
CAL = [
    ("starts_text", "  starts: 2", "  starts: many"), ("starts_zero", "  starts: 2", "  starts: 0"),
    ("starts_negative", "  starts: 2", "  starts: -1"), ("fit_unknown", "    spring_stiffness: {min: 50 bar",
                                                           "    spring_stifness: {min: 50 bar"),
    ("fit_reversed", "{min: 50 bar, max: 1000 bar}", "{min: 1000 bar, max: 50 bar}"),
    ("fit_outside_range", "{min: 50 bar, max: 1000 bar}", "{min: -50 bar, max: 1000 bar}"),
    ("fit_no_max", "{min: 50 bar, max: 1000 bar}", "{min: 50 bar}"), ("fit_wrong_unit", "{min: 50 bar, max: 1000 bar}",
                                                                       "{min: 50 mm, max: 1000 mm}"),
    ("fit_as_list", "    spring_stiffness: {min: 50 bar, max: 1000 bar}", "    - spring_stiffness"),
    ("unknown_setting", "  starts: 2", "  starts: 2\n  seeds: 3"), ("noise_unknown_output", "  starts: 2",
                                                                    "  starts: 2\n  noise: {p9: 0.5 bar}"),
    ("threshold_text", "  starts: 2", "  starts: 2\n  threshold: high"), ("seed_negative", "  starts: 2", "  starts: 2\n  seed: -4"),
    ("section_list", "calibration:                       # section 3.4: the spring stiffness is the unknown",
     "calibration: [a]\nx_calibration:"),
]
BENCH_DATA = "time [s],Q [l/min],p1 [bar],p3 [bar],p2 [bar]\n" + "".join(
    f"{t / 10:.1f},{max(0.0, (t / 10 - 1) * 5):.2f},1,25,{min(180.0, 50 + t):.1f}\n" for t in range(200))
for name, old, new in CAL:
    text = swap(BENCH, old, new)
    if name == "section_list":
        text = text.replace("x_calibration:\n  fit:", "x_calibration:\n  fit:")
    case("calibration", name, ["calibrate", "b.yaml", "d.csv", "--out", "out"], {"b.yaml": text, "d.csv": BENCH_DATA})
case("calibration", "no_calibration_section", ["calibrate", "b.yaml", "d.csv", "--out", "out", "--effects", "none"],
     {"b.yaml": BENCH[: BENCH.index("calibration:")], "d.csv": BENCH_DATA})

# --- metrics section ---------------------------------------------------------------------------
MET = [
    ("as_list", "metrics:\n  t_end: 3 s", "metrics:\n  - t_end\nx_metrics:\n  t_end: 3 s"),
    ("t_end_no_unit", "  t_end: 3 s", "  t_end: 3"), ("t_end_negative", "  t_end: 3 s", "  t_end: -5 s"),
    ("t_end_zero", "  t_end: 3 s", "  t_end: 0 s"), ("t_end_huge", "  t_end: 3 s", "  t_end: 1e9 s"),
    ("t_end_text", "  t_end: 3 s", "  t_end: later"), ("no_t_end", "  t_end: 3 s\n", ""),
    ("window_reversed", "window: [2 s, 3 s]", "window: [3 s, 2 s]"), ("window_outside", "window: [2 s, 3 s]", "window: [2 s, 30 s]"),
    ("window_negative", "window: [2 s, 3 s]", "window: [-2 s, 3 s]"), ("window_no_unit", "window: [2 s, 3 s]", "window: [2, 3]"),
    ("window_one", "window: [2 s, 3 s]", "window: [2 s]"), ("unknown_signal", "signal: v, window", "signal: vv, window"),
    ("unknown_kind", "kind: mean", "kind: average"), ("unknown_key", "kind: mean,", "kind: mean, colour: red,"),
    ("metric_scalar", "  v_lower: {kind: mean, signal: v, window: [2 s, 3 s], doc: steady lowering speed}", "  v_lower: 3"),
    ("cutoff_zero", "kind: mean,", "kind: mean, filter_cutoff: 0 Hz,"), ("old_form", "  t_end: 3 s", "  t_end: 3 s\n  lowering: [1 s, 2 s]"),
    ("energy_without_flow", "kind: mean, signal: v", "kind: energy, signal: p"),
]
for name, old, new in MET:
    case("metrics", name, ["simulate", "m.yaml", "--out", "out"], {"m.yaml": swap(METER, old, new)})

# --- report --------------------------------------------------------------------------------------
case("report", "with_corrupt_json", ["report", "m.yaml", "--with", "res", "--out", "rep"],
     {"m.yaml": METER, "res/optimize.json": "{not json"})
case("report", "with_empty_folder", ["report", "m.yaml", "--with", "res", "--out", "rep"], {"m.yaml": METER, "res/x.txt": "x"})
case("report", "with_other_circuit", ["report", "m.yaml", "--with", "res", "--out", "rep"],
     {"m.yaml": METER, "res/optimize.json": json.dumps({"circuit": "crane", "table3": []})})
case("report", "with_truncated_json", ["report", "m.yaml", "--with", "res", "--out", "rep"],
     {"m.yaml": METER, "res/calibration.json": json.dumps({"circuit": "meter_out"})})
case("report", "with_a_file", ["report", "m.yaml", "--with", "m.yaml", "--out", "rep"], {"m.yaml": METER})
case("report", "html_in_description", ["report", "m.yaml", "--out", "rep"],
     {"m.yaml": swap(METER, "description: A load lowered", "description: <b>bold</b> <script>x</script> A load lowered")})


# --- the component library (issue 14): bad choices and bad wiring --------------------------------
LS = (CIRCUITS / "ls_lift.yaml").read_text()
WINCH = (CIRCUITS / "winch_lowering.yaml").read_text()
PRESS = (CIRCUITS / "press.yaml").read_text()
for name, text in {
    "centre_unknown": swap(LS, "centre: closed", "centre: tandom"),
    "centre_not_a_word": swap(LS, "centre: closed", "centre: [closed]"),
    "transition_unknown": swap(SEAL, "transition: tanh", "transition: smooth"),
    "transition_not_a_word": swap(SEAL, "transition: tanh", "transition: 1"),
    "control_unknown": swap(LS, "control: load_sensing", "control: load_sense"),
    "ls_pump_without_ls_line": swap(LS, "ls_line.a, pump.load_sense]", "ls_line.a]"),
    "pump_without_speed": swap(PRESS, " speed: 1500 rpm,", ""),
    "rotary_port_on_hydraulic_net": swap(swap(WINCH, "motor.A, load_line.a]", "motor.A]"),
                                         "shaft: [motor.shaft, drum.shaft]", "shaft: [motor.shaft, drum.shaft, load_line.a]"),
    "temperature_out_of_range": swap(PRESS, "fluid: {bulk_modulus: 1.0e9 Pa,",
                                     "fluid: {effects: {temperature: {temperature: 900 degC}}, bulk_modulus: 1.0e9 Pa,"),
    "temperature_no_unit": swap(PRESS, "fluid: {bulk_modulus: 1.0e9 Pa,",
                                "fluid: {effects: {temperature: {temperature: 60}}, bulk_modulus: 1.0e9 Pa,"),
    "flow_control_without_setting": swap(METER, "type: orifice", "type: flow_control_valve"),
}.items():
    case("components", name, ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out"], {"c.yaml": text})

# --- the toolchain commands (issue 16) and the optimiser's start (issue 15) ------------------------
VOLUME = (CIRCUITS / "volume_charge.yaml").read_text()
ROB = METER + ("robustness:\n  tolerances:\n    mass: {distribution: uniform, min: 1000 kg, max: 3000 kg}\n"
               "  limits:\n    v_lower: {min: -0.08 m/s}\n")
for name, args, files in [
    ("linearize_at_outside", ["linearize", "m.yaml", "--at", "99"], {"m.yaml": METER}),
    ("linearize_at_negative", ["linearize", "m.yaml", "--at", "-1"], {"m.yaml": METER}),
    ("linearize_input_unknown", ["linearize", "m.yaml", "--input", "nope", "--output", "v"], {"m.yaml": METER}),
    ("linearize_input_without_output", ["linearize", "m.yaml", "--input", "cv"], {"m.yaml": METER}),
    ("robustness_no_section", ["robustness", "m.yaml", "--samples", "4"], {"m.yaml": METER}),
    ("robustness_no_distribution", ["robustness", "m.yaml", "--samples", "4"],
     {"m.yaml": swap(ROB, "{distribution: uniform, min: 1000 kg", "{min: 1000 kg")}),
    ("robustness_unit_wrong", ["robustness", "m.yaml", "--samples", "4"],
     {"m.yaml": swap(ROB, "min: 1000 kg", "min: 1000 bar")}),
    ("robustness_zero_samples", ["robustness", "m.yaml", "--samples", "0"], {"m.yaml": ROB}),
    ("robustness_limit_not_a_metric", ["robustness", "m.yaml", "--samples", "4"],
     {"m.yaml": swap(ROB, "v_lower: {min", "v_low: {min")}),
    ("export_no_outputs", ["export", "c.yaml", "--fmu", "c.fmu"],
     {"c.yaml": VOLUME.split("\noutputs:")[0] + "\nmetrics:" + VOLUME.split("\nmetrics:")[1]}),
    ("export_not_fmu_suffix", ["export", "m.yaml", "--fmu", "m.zip"], {"m.yaml": METER}),
    ("simulate_format_unknown", ["simulate", "m.yaml", "--format", "xlsx", "--out", "out"], {"m.yaml": METER}),
    ("optimize_start_unknown", ["optimize", "m.yaml", "--start", "sideways", "--out", "out"], {"m.yaml": METER}),
]:
    case("toolchain", name, args, files)

# --- issue 24: no wrong answer without a word (angles, self-wired blocks, formats, the new surfaces) ---
PUMPED = (CIRCUITS / "press.yaml").read_text()
WINCH_N = swap(WINCH, "outputs:\n", "outputs:\n  n: {signal: drum.speed, unit: rpm}\n")
SPEED_PROFILE = swap(swap(PUMPED, " speed: 1500 rpm,", ""), "connections:\n",
                     "  drive: {type: profile, points: [[0 s, 1500 rpm], [1 s, 1500 rpm]]}\nconnections:\n  n: [drive.out, pump.speed]\n")
for name, text, says, code in [
    ("displacement_cc", swap(LS, "displacement: 16 cm^3/rev", "displacement: 16 cc"), "names no angle", 2),
    ("displacement_cm3", swap(LS, "displacement: 16 cm^3/rev", "displacement: 16 cm^3"), "per revolution or radian", 2),
    ("displacement_l_per_rev", swap(LS, "displacement: 16 cm^3/rev", "displacement: 0.016 l/rev"), "", 0),
    ("speed_hz_is_rev_per_s", swap(LS, "speed: 1500 rpm", "speed: 25 Hz"), "", 0),
    ("speed_per_second", swap(LS, "speed: 1500 rpm", "speed: 25 1/s"), "names no angle", 2),
    ("speed_rad_per_s", swap(LS, "speed: 1500 rpm", "speed: 157.08 rad/s"), "", 0),
    ("motor_displacement_bare", swap(WINCH, "displacement: 1000 cm^3/rev", "displacement: 1 l"), "names no angle", 2),
    ("drum_damping_without_angle", swap(WINCH, "drum: {type: winch_drum,", "drum: {type: winch_drum, viscous_friction: 2 N*m*s,"),
     "names no angle", 2),
    ("output_speed_in_hz", swap(WINCH_N, "unit: rpm}", "unit: Hz}"), "Hz is ambiguous", 2),
    ("output_speed_in_rpm", WINCH_N, "", 0),
    ("profile_speed_in_rpm", SPEED_PROFILE, "", 0),
    ("profile_speed_in_hz", SPEED_PROFILE.replace("1500 rpm]", "25 Hz]"), "gives a frequency, but 'pump.speed' takes a shaft speed", 2),
    ("profile_in_bar_on_a_valve", swap(LS, "[0.7 s, 0.6]", "[0.7 s, 60 bar]"), "gives a pressure, but 'valve.command'", 2),
    ("profile_mixing_units", swap(LS, "[0.7 s, 0.6], [2.5 s, 0.6]", "[0.7 s, 6 bar], [2.5 s, 6 mm]"), "mix a pressure and a length", 2),
]:
    case("angles", name, ["simulate", "c.yaml", "--t-end", "0.3", "--out", "out"], {"c.yaml": text}, says=says, expect=code)

LOOP = """name: self_wired
fluid: {{bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}}
components:
  tank: {{type: tank}}
  ref: {{type: step, final: 1.0e-5}}
  block: {block}
  source: {{type: flow_source}}
  hose: {{type: volume, volume: 2 l}}
  restrictor: {{type: orifice, nominal_flow: 10 l/min, nominal_pressure_drop: 10 bar}}
connections:
  node: [source.out, hose.a, restrictor.a]
  drain: [restrictor.b, tank.t]
  u: [block.out, {feedback}, source.value]
  r: [ref.out{other}]
outputs:
  p: {{signal: node.p, unit: bar}}
metrics: {{t_end: 0.5 s}}
"""
for name, block, feedback, other, says, code in [
    ("pid_wired_to_itself", "{type: pid, kp: 1}", "block.measurement", ", block.reference", "driven by 'block' itself", 2),
    ("saturation_wired_to_itself", "{type: saturation}", "block.in", "", "driven by 'block' itself", 2),
    ("sum_wired_to_itself", "{type: sum}", "block.a", ", block.b", "driven by 'block' itself", 2),
    ("integrator_wired_to_itself", "{type: integrator, gain: -1}", "block.in", "", "", 0),   # dx/dt = -x: a state, no loop
    ("pid_lower_above_upper", "{type: pid, kp: 1, lower: 1, upper: -1}", "", ", block.reference", "upper must exceed lower", 2),
]:
    text = LOOP.format(block=block, feedback=feedback, other=other).replace("[block.out, , ", "[block.out, ")
    if "pid_lower" in name:
        text = text.replace("  r: [ref.out, block.reference]", "  r: [ref.out, block.reference]\n  m: [hose.a]").replace(
            "  m: [hose.a]\n", "")
        text = text.replace("[block.out, source.value]", "[block.out, source.value]\n  y: [ref2.out, block.measurement]")
        text = text.replace("  block:", "  ref2: {type: step}\n  block:")
    if "integrator" in name or "saturation" in name:
        text = text.replace("  ref: {type: step, final: 1.0e-5}\n", "").replace("  r: [ref.out]\n", "")
    case("signals", name, ["simulate", "c.yaml", "--out", "out"], {"c.yaml": text}, says=says, expect=code)
for name, text, says in [
    ("output_named_time", swap(METER, "  s: {signal: rod.s, unit: m}", "  time: {signal: rod.s, unit: m}"), "already a column"),
    ("output_named_as_an_input", swap(BENCH, "outputs:\n", "outputs:\n  Q: {signal: load.p, unit: bar}\n"), "already a column"),
]:
    case("signals", name, ["simulate", "c.yaml", "--t-end", "0.3", "--out", "out"], {"c.yaml": text}, says=says, expect=2)

MAT_NAMES = swap(PUMPED, "outputs:\n", "outputs:\n  _hidden: {signal: pressure_line.p, unit: bar}\n"
                 "  units: {signal: ram.s, unit: mm}\n  names: {signal: ram.s, unit: m}\n  platen_position: {signal: ram.s, unit: m}\n"
                 "  a_forty_character_output_name_for_matlab_x: {signal: ram.s, unit: m}\n")
case("formats", "mat_names_it_cannot_hold", ["simulate", "c.yaml", "--t-end", "0.2", "--format", "mat", "--out", "out"],
     {"c.yaml": MAT_NAMES}, says="MATLAB cannot hold every name", expect=0)
case("formats", "h5_names_of_every_kind", ["simulate", "c.yaml", "--t-end", "0.2", "--format", "h5", "--out", "out"],
     {"c.yaml": MAT_NAMES}, expect=0)

TWIN_BENCH = "time [s],Q [l/min],p1 [bar],p3 [bar],p2 [bar]\n" + "".join(
    f"{t / 10:.1f},{1e7 * max(0.0, (t / 10 - 1) * 5):.6g},1,25,{min(180.0, 50 + t):.1f}\n" for t in range(60))
SEAL_DATA = "time [s],s [mm],p [bar],F [N]\n" + "".join(f"{t / 50:.2f},{10 * (t % 50) / 50:.3f},{1 + (t % 5) / 1e3},{40 + t % 7}\n"
                                                        for t in range(200))
MARKUP_DATA = "time [s],p [bar],s [m],[/x] [bar]\n" + "".join(f"{t / 100:.2f},{39.0 + 0.01 * t:.2f},{0.7 - 0.0008 * t:.4f},1\n"
                                                              for t in range(300))
for name, args, files, says, code, extra in [
    ("relief_nominal_drop_zero", ["simulate", "c.yaml", "--out", "out"],
     {"c.yaml": swap(LS, "nominal_pressure_drop: 260 bar", "nominal_pressure_drop: 0 bar")}, "must be above 0", 2, {"errors": 1}),
    ("valve43_rated_drop_zero", ["simulate", "c.yaml", "--out", "out"],
     {"c.yaml": swap(LS, "rated_pressure_drop: 20 bar", "rated_pressure_drop: 0 bar")}, "must be above 0", 2, {"errors": 1}),
    ("motor_ports_on_one_net_held", ["simulate", "c.yaml", "--out", "out"],
     {"c.yaml": swap(swap(WINCH, "motor.A, load_line.a]", "motor.A, motor.B, load_line.a]"), "lower_line.a, motor.B,", "lower_line.a,")},
     "does not hold any mechanism", 2, {}),
    ("linearize_without_states", ["linearize", "f.yaml", "--out", "out"], {"f.yaml": (CIRCUITS / "friction_bench.yaml").read_text()},
     "no states", 0, {}),
    ("linearize_without_states_bode", ["linearize", "f.yaml", "--input", "chamber.pressure", "--output", "F", "--out", "out"],
     {"f.yaml": (CIRCUITS / "friction_bench.yaml").read_text()}, "", 0, {}),
    ("linearize_zero_response", ["linearize", "m.yaml", "--input", "tank2.pressure", "--output", "p", "--out", "out"],
     {"m.yaml": METER}, "is zero at this state", 0, {"absent": ["out/bode.png"]}),
    ("robustness_samples_huge", ["robustness", "m.yaml", "--samples", "1000000000000"], {"m.yaml": ROB}, "--samples must be", 2, {}),
    ("robustness_set_holds_a_tolerance", ["robustness", "m.yaml", "--samples", "4", "--set", "mass=2000kg", "--out", "out"],
     {"m.yaml": swap(ROB, "  limits:", "    load.initial_position: {distribution: uniform, min: 0.6 m, max: 0.7 m}\n  limits:")},
     "is not drawn", 0, {}),
    ("robustness_set_holds_every_tolerance", ["robustness", "m.yaml", "--samples", "4", "--set", "mass=2000kg", "--out", "out"],
     {"m.yaml": ROB}, "nothing is left to draw", 2, {}),
    ("calibrate_data_of_another_circuit", ["calibrate", "c.yaml", "d.csv", "--out", "out"], {"c.yaml": PUMPED, "d.csv": SEAL_DATA},
     "nothing is fitted", 2, {"absent": ["out/press.calibrated.yaml"]}),
    ("compare_driven_a_million_times_too_hard", ["compare", "b.yaml", "d.csv", "--out", "out"], {"b.yaml": BENCH, "d.csv": TWIN_BENCH},
     "times their size", 0, {}),
    ("calibrate_markup_column", ["calibrate", "m.yaml", "d.csv", "--effects", "none", "--fit", "cv=1e-7:4e-7", "--out", "out"],
     {"m.yaml": METER, "d.csv": MARKUP_DATA}, "ignored: [/x]", 0, {}),
    ("simulate_json_is_a_folder", ["simulate", "m.yaml", "--json", ".", "--out", "out"], {"m.yaml": METER}, "--json is a folder", 2,
     {"absent": ["out/results.csv"]}),
    ("simulate_json_in_a_new_folder", ["simulate", "m.yaml", "--json", "new/x.json", "--out", "out"], {"m.yaml": METER},
     "", 0, {}),
    ("simulate_json_on_a_full_disk", ["simulate", "m.yaml", "--json", "/dev/full", "--out", "out"], {"m.yaml": METER},
     "/dev/full: cannot write --json", 2, {}),
    ("export_into_a_missing_folder", ["export", "m.yaml", "--fmu", "missing/dir/x.fmu"], {"m.yaml": METER}, "does not exist", 2,
     {"absent": ["missing"]}),
    ("parameter_nan_as_text", ["simulate", "c.yaml", "--out", "out"],
     {"c.yaml": swap(CRANE, "psi: {value: 3,", "psi: {value: nan,")}, "c.yaml:11:", 2, {"errors": 1}),
    ("component_inf_as_text", ["simulate", "c.yaml", "--out", "out"],
     {"c.yaml": swap(CRANE, "    crack_pressure: 235 bar", "    crack_pressure: inf")}, "components.cbv.crack_pressure: 'inf'", 2,
     {"errors": 1}),
    ("unit_typo_is_one_error", ["simulate", "c.yaml", "--out", "out"],
     {"c.yaml": swap(CRANE, "mass: {value: 5000 kg", "mass: {value: 1000 kgs")}, "cannot read '1000 kgs'", 2, {"errors": 1}),
    ("optimize_leaves_no_lock_or_partial", ["optimize", "m.yaml", "--out", "out"],
     {"m.yaml": swap(METER, "  max_evaluations: 60", "  max_evaluations: 10")}, "", 0,
     {"absent": ["out/.hydro.lock", "out/optimize.partial.json"]}),
    ("overshoot_of_a_velocity_at_rest", ["simulate", "c.yaml", "--t-end", "2", "--out", "out"],
     {"c.yaml": swap(swap(CRANE, "  s: {signal: rod.s, unit: m}\n", "  s: {signal: rod.s, unit: m}\n  v: {signal: rod.v, unit: m/s}\n"),
                     "  t_end: 25 s\n", "  t_end: 25 s\n  v_rest: {kind: overshoot, signal: v, window: [0.1 s, 0.9 s]}\n")},
     "'v' makes no step in its window", 0, {}),
]:
    case("toolchain", name, args, files, says=says, expect=code, **extra)

# --- this stop's inputs: the machine, per-function sizing, the FMU's interfaces -----------------------
MACHINE = (CIRCUITS / "loader_crane.yaml").read_text()
for name, args, files, says, code, extra in [
    ("flow_sharing_without_its_ls_line", ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out"],
     {"c.yaml": swap(MACHINE, "slew_valve.LS, ", "")}, "slew_valve", 2, {"errors": 1}),
    ("ls_port_on_an_inlet_compensated_section", ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out"],
     {"c.yaml": swap(MACHINE, "jib_valve: {type: valve_4_3, compensator: flow_sharing",
                     "jib_valve: {type: valve_4_3, compensator: inlet")}, "compensator 'inlet' senses its own work port",
     2, {"errors": 1}),
    ("sense_passage_unknown", ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out"],
     {"c.yaml": swap(MACHINE, "jib_valve: {type: valve_4_3, compensator: flow_sharing",
                     "jib_valve: {type: valve_4_3, sense_passage: spool, compensator: flow_sharing")}, "with_spool",
     2, {"errors": 1}),
    ("unknown_compensator", ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out"],
     {"c.yaml": swap(MACHINE, "compensator: flow_sharing, centre: closed, rated_flow: 40",
                     "compensator: flowsharing, centre: closed, rated_flow: 40")}, "flow_sharing", 2, {}),
    ("sizing_input_unknown_under_a_component", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "jib_cyl: {max_force: 35 kN,", "jib_cyl: {max_forse: 35 kN,")},
     "unknown sizing input 'max_forse'", 2, {}),
    ("sizing_key_neither_input_nor_component", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "  tele_cyl: {max_force: 5 kN,", "  tele_cylinder: {max_force: 5 kN,")},
     "or a component's name", 2, {}),
    ("sizing_input_bad_unit_under_a_component", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "jib_cyl: {max_force: 35 kN,", "jib_cyl: {max_force: 35 bar,")}, "sizing.jib_cyl.max_force", 2, {}),
    ("export_unknown_fmi_type", ["export", "m.yaml", "--fmu", "x.fmu", "--fmi-type", "co-simulation"], {"m.yaml": METER},
     "--fmi-type is me, cs or both", 2, {"absent": ["x.fmu"]}),
    ("lugre_static_below_coulomb", ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out"],
     {"c.yaml": "name: l\nfluid: {bulk_modulus: 1.0e9 Pa}\ncomponents:\n  seal: {type: lugre_friction, coulomb_force: 60 N, "
                "static_force: 30 N}\n  drive: {type: motion_source, velocity: 0.01 m/s}\nconnections:\n"
                "  rod: [seal.mech, drive.mech]\noutputs:\n  F: {signal: seal.force, unit: N}\n"},
     "below the Coulomb level", 2, {}),
]:
    case("machine", name, args, files, says=says, expect=code, **extra)

# --- the machine's surfaces: structural parameters, outliers, inner nodes, sizing, output paths --
SEGMENTS_BY_NAME = swap(swap(MACHINE, "    segments: 6\n", "    segments: $n_segments\n"), "parameters:\n",
                        "parameters:\n  n_segments: {value: 6, doc: the hose's segments}\n")
ROB_SEGMENTS = swap(MACHINE, "  limits:\n", "    hose.segments: {distribution: uniform, min: 2, max: 8}\n  limits:\n")
OPT_SEGMENTS = swap(SEGMENTS_BY_NAME, "    margin: {min: 12 bar, max: 30 bar}\n",
                    "    margin: {min: 12 bar, max: 30 bar}\n    n_segments: {values: [2, 4, 8]}\n")
SEAL_SPARE = swap(swap(SEAL, "calibration:\n  fit:\n", "calibration:\n  fit:\n    spare: {min: 0, max: 2}\n"),
                  "components:\n", "parameters:\n  spare: {value: 1, doc: declared and never used}\ncomponents:\n")
SEAL_ROWS = "".join(f"{t / 100:.2f},{10 * math.sin(t / 30):.4f},1.000,{49.75 + 4 * math.cos(t / 30):.4f}\n"
                    for t in range(400))
SEAL_HEAD = "time [s],s [mm],p [bar],F [N]\n"

rows = SEAL_ROWS.splitlines()
rows[200] = rows[200].rsplit(",", 1)[0] + ",1e12"
SPIKED = SEAL_HEAD + "\n".join(rows) + "\n"
BLANKS = SEAL_HEAD + "\n" * 60 + "\n".join(r if k != 61 else rows[60] for k, r in enumerate(rows)) + "\n"
LINE = ("name: long_line\nfluid: {bulk_modulus: 1.0e9 Pa}\ncomponents:\n  src: {type: pressure_source, pressure: 100 bar}\n"
        "  tank: {type: tank}\n  line: {type: transmission_line, length: 20 m, inner_diameter: 12 mm, segments: 10}\n"
        "connections:\n  s: [src.out, line.a]\n  e: [line.b, tank.t]\nmetrics: {t_end: 0.3 s}\n")
SIM = ["simulate", "c.yaml", "--t-end", "0.2", "--out", "out"]
for name, args, files, says, code, extra in [
    ("set_segments_not_whole", [*SIM, "--set", "hose.segments=2.5"], {"c.yaml": MACHINE}, "whole number", 2, {"errors": 1}),
    ("set_segments_whole_recompiles", [*SIM, "--set", "hose.segments=2"], {"c.yaml": MACHINE}, "", 0, {}),
    ("set_segments_by_circuit_parameter", [*SIM, "--set", "n_segments=2.5"], {"c.yaml": SEGMENTS_BY_NAME},
     "whole number", 2, {}),
    ("robustness_tolerance_on_segments", ["robustness", "c.yaml", "--samples", "4", "--out", "out"], {"c.yaml": ROB_SEGMENTS},
     "fixes the circuit's structure", 2, {"errors": 1, "absent": ["out/evaluations.csv"]}),
    ("optimize_variable_on_segments", ["optimize", "c.yaml", "--out", "out"], {"c.yaml": OPT_SEGMENTS},
     "fixes the circuit's structure", 2, {"errors": 1, "absent": ["out/evaluations.csv"]}),
    ("optimize_option_on_segments", ["optimize", "c.yaml", "--variable", "n_segments=2:8", "--out", "out"],
     {"c.yaml": SEGMENTS_BY_NAME}, "fixes the circuit's structure", 2, {"errors": 1}),
    ("linearize_input_segments", ["linearize", "c.yaml", "--input", "hose.segments", "--output", "p_pump", "--out", "out"],
     {"c.yaml": MACHINE}, "fixes the circuit's structure", 2, {"errors": 1}),
    ("calibrate_fit_segments", ["calibrate", "c.yaml", "d.csv", "--fit", "hose.segments=2:8", "--out", "out"],
     {"c.yaml": MACHINE, "d.csv": GOOD_DATA}, "fixes the circuit's structure", 2, {"errors": 1}),
    ("calibrate_fit_unused_parameter", ["calibrate", "s.yaml", "d.csv", "--out", "out"],
     {"s.yaml": SEAL_SPARE, "d.csv": SEAL_HEAD + SEAL_ROWS}, "read by no component", 2, {"errors": 1}),
    ("calibrate_outlier_in_a_record", ["calibrate", "s.yaml", "a.csv", "b.csv", "--out", "out"],
     {"s.yaml": SEAL, "a.csv": SEAL_HEAD + SEAL_ROWS, "b.csv": SPIKED}, "b.csv:202: column 'F': 1e+12 N", 2,
     {"errors": 1, "absent": ["out/seal_friction.calibrated.yaml"]}),
    ("compare_outlier_in_a_record", ["compare", "s.yaml", "b.csv", "--out", "out"],
     {"s.yaml": SEAL, "b.csv": SPIKED}, "is an outlier", 2, {"errors": 1}),
    ("duplicate_time_after_blank_lines", ["compare", "s.yaml", "b.csv", "--out", "out"],
     {"s.yaml": SEAL, "b.csv": BLANKS}, "b.csv:123", 2, {"errors": 1}),
    ("inner_node_below_tension", ["simulate", "l.yaml", "--out", "out"], {"l.yaml": LINE},
     "line.p_9 (pressure between segments 8 and 9, 18 m from a) and 6 more", 0, {}),
    ("sizing_simultaneous_twice", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "  efficiency: 0.9\n", "  efficiency: 0.9\n  simultaneous: [lift_cyl, lift_cyl]\n")},
     "named twice", 2, {"errors": 1}),
    ("sizing_simultaneous_unknown", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "  efficiency: 0.9\n", "  efficiency: 0.9\n  simultaneous: [lift_cyl, lift_cylinder]\n")},
     "did you mean 'lift_cyl'", 2, {"errors": 1}),
    ("sizing_duty_unknown_function", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "lift_and_slew: {lift_cyl: 0.6, slew_motor: 0.5}", "lift_and_slew: {lift_cyl: 0.6, slew: 0.5}")},
     "'slew' is not a component", 2, {"errors": 1}),
    ("sizing_duty_share_above_one", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "lift_and_slew: {lift_cyl: 0.6, slew_motor: 0.5}", "lift_and_slew: {lift_cyl: 60 %, slew_motor: 1.5}")},
     "a share of the full speed lies in (0, 1]", 2, {"errors": 1}),
    ("sizing_duty_a_list", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "    lift_and_slew: {lift_cyl: 0.6, slew_motor: 0.5}\n    all_four: {lift_cyl: 1, jib_cyl: 1, tele_cyl: 1, slew_motor: 1}\n",
                     "    - lift_cyl\n")}, "'duty' is {ROW", 2, {"errors": 1}),
    ("sizing_input_no_rule_reads_wrong_unit", ["size", "c.yaml", "--out", "out"],
     {"c.yaml": swap(MACHINE, "  efficiency: 0.9\n", "  efficiency: 0.9\n  accumulator_oil_volume: 35 bar\n")},
     "expected a volume", 2, {"errors": 1}),
    ("rated_flow_negative_at_its_key", SIM,
     {"c.yaml": swap(MACHINE, "jib_valve: {type: valve_4_3, compensator: flow_sharing, centre: closed, rated_flow: 30 l/min",
                     "jib_valve: {type: valve_4_3, compensator: flow_sharing, centre: closed, rated_flow: -30 l/min")},
     "components.jib_valve.rated_flow: 'rated_flow' -30 l/min", 2, {"errors": 1}),
    ("simulate_json_is_the_circuit", [*SIM, "--json", "c.yaml"], {"c.yaml": METER},
     "--json names an input of this run", 2, {"errors": 1, "absent": ["out/results.csv"]}),
    ("export_json_is_the_circuit", ["export", "c.yaml", "--fmu", "c.fmu", "--json", "c.yaml"], {"c.yaml": METER},
     "--json names an input of this run", 2, {"errors": 1, "absent": ["c.fmu"]}),
    ("export_fmu_is_the_circuit", ["export", "c.yaml", "--fmu", "c.yaml"], {"c.yaml": METER},
     "--fmu names an input of this run", 2, {"errors": 1}),
    ("calibrate_json_is_a_record", ["calibrate", "s.yaml", "a.csv", "--json", "a.csv", "--out", "out"],
     {"s.yaml": SEAL, "a.csv": SEAL_HEAD + SEAL_ROWS}, "--json names an input of this run", 2, {"errors": 1}),
]:
    case("surfaces", name, args, files, says=says, expect=code, **extra)

# the cases that are valid input: exit 0 with finite results (a warning at most); all others exit 2
VALID = {"crane_with_bom_runs", "parameter_unused", "description_html", "unit_ok", "bare_si", "component_param",
         "effect_param", "zero_psi", "spaces", "percent", "t_end_short", "out_markup", "resume_empty_folder",
         "blank_lines", "time_in_ms", "shorter_than_dynamics", "constant_signal", "bom_header", "html_in_description",
         "newline_file_name"}
for c in CASES:
    c["expect"] = c.pop("expect_code") if c["expect_code"] is not None else 0 if c["name"] in VALID else 2


if __name__ == "__main__":
    (HERE / "cases.json").write_text(json.dumps(CASES, indent=1, ensure_ascii=False) + "\n")
    groups = {}
    for c in CASES:
        groups[c["group"]] = groups.get(c["group"], 0) + 1
    print(f"{len(CASES)} cases: " + ", ".join(f"{g} {n}" for g, n in groups.items()))
