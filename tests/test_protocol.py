"""The component protocol (issue 25): the core asks components, it does not name them.

Read from the source with ast, so that a new special case fails here before it spreads:
- nothing outside hydrolib/components/ compares a component's type with a registered type name
  (`comp.type == "valve_4_3"`, `kind in ("supply", ...)`) or imports a component module;
- the module graph of hydrolib, imports inside functions counted, has no cycle.
"""
import ast
import re

import pytest
from pathlib import Path

from hydrolib.component import REGISTRY

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "hydrolib"
OUTSIDE = [p for p in [*LIBRARY.rglob("*.py"), *(ROOT / "cli").rglob("*.py"), *(ROOT / "reports").rglob("*.py")]
           if "components" not in p.relative_to(ROOT).parts]
TYPE_WORDS = ("type", "kind")   # what a type test compares: comp.type, type_, kind


def _names(node) -> list[str]:
    """The string constants of a node: "x", or ("x", "y")."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return [v for e in node.elts for v in _names(e)]
    return []


def _is_type(node) -> bool:
    name = node.attr if isinstance(node, ast.Attribute) else node.id if isinstance(node, ast.Name) else ""
    return any(w in name.lower() for w in TYPE_WORDS)


def type_tests(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if any(_is_type(s) for s in sides) and any(n in REGISTRY for s in sides for n in _names(s)):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
        if isinstance(node, ast.Call) and any(n in REGISTRY for a in node.args for n in _names(a)) and \
                isinstance(node.func, ast.Attribute) and "type" in node.func.attr:
            found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    return found


def test_no_code_outside_the_components_tests_a_type_by_name():
    found = [hit for p in OUTSIDE for hit in type_tests(p)]
    assert found == [], "ask the component (a hook on Component) instead of naming its type: " + ", ".join(found)


def test_the_guard_finds_a_type_test_where_there_is_one(tmp_path):
    """The guard itself can fail: the schematic's old branch and the loader's old DCV test are found."""
    sample = tmp_path / "sample.py"
    sample.write_text('def f(c, kind):\n    if c.type == "valve_4_3":\n        pass\n'
                      '    return kind in ("supply", "pressure_source")\n')
    sample = sample.rename(ROOT / "tests" / "_protocol_sample.py")
    try:
        assert len(type_tests(sample)) == 2
    finally:
        sample.unlink()


def _module(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """Modules of `modules` that a file imports, at the top or inside a function."""
    here = _module(path)
    package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([node.module] if node.module else []))
            for a in node.names:
                out.add(f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return (out & modules) - {here}


def test_no_module_outside_the_components_imports_a_component_module():
    modules = {_module(p) for p in LIBRARY.rglob("*.py")}
    parts = {m for m in modules if m.startswith("hydrolib.components.")}
    found = {f"{p.relative_to(ROOT)} imports {m}" for p in OUTSIDE for m in _imports(p, modules | parts) & parts}
    assert not found, sorted(found)


def test_the_module_graph_has_no_cycle_with_lazy_imports_counted():
    files = {_module(p): p for p in LIBRARY.rglob("*.py")}
    graph = {m: _imports(p, set(files)) for m, p in files.items()}
    cycles, state = [], {}

    def visit(m, stack):
        state[m] = "open"
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                cycles.append(" -> ".join(stack[stack.index(n):] + [n]))
            elif n not in state:
                visit(n, stack + [n])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, cycles


STAGES = ("read", "compile", "solve", "analyses", "results")   # hydrolib/'s folders, in the data's order


def _stage(module: str) -> int | None:
    parts = module.split(".")
    return STAGES.index(parts[1]) if len(parts) > 1 and parts[1] in STAGES else None


def test_the_folders_are_the_stages_and_no_stage_imports_a_later_one():
    """hydrolib/ by the stages data flows through (circuit in, compile, solve, analyses, results
    out): a module imports its own stage, earlier ones and the leaves, never a later stage, so the
    folder names tell a newcomer the architecture and each stage can be read without the next."""
    files = {_module(p): p for p in LIBRARY.rglob("*.py")}
    assert {m.split(".")[1] for m in files if m.count(".") > 1} >= set(STAGES)
    late = [f"{m} imports {n}" for m, p in files.items() if _stage(m) is not None
            for n in _imports(p, set(files)) if _stage(n) is not None and _stage(n) > _stage(m)]
    assert not late, late
    # beside the stages: the entry points, and the leaves every stage and component may use
    entries, leaves = {"api", "loading"}, {"component", "errors", "units", "rules", "smooth_laws", "design_rules",
                                           "jsonio", "figure_canvas", "cache", "folder_lock", "kernel_subset", "expr"}
    top = {m.split(".")[1] for m in files if m.count(".") == 1 and (LIBRARY / f"{m.split('.')[1]}.py").exists()}
    assert top <= entries | leaves, sorted(top - entries - leaves)
    above = [f"{m} imports {n}" for m in files if m.count(".") == 1 and m.split(".")[1] in leaves
             for n in _imports(files[m], set(files)) if _stage(n) is not None or n.split(".")[1] in entries]
    assert not above, above


def test_a_script_written_before_the_stages_still_imports_the_same_modules():
    """`from hydrolib.simulate import simulate` (the README's API before the layout) is the stage's
    module itself, and says where it is now; hydrolib.results still offers write_results and read_data."""
    import importlib
    import sys
    import warnings

    import hydrolib
    for old, new in hydrolib.MOVED.items():
        sys.modules.pop(f"hydrolib.{old}", None)
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            module = importlib.import_module(f"hydrolib.{old}")
        assert module is importlib.import_module(f"hydrolib.{new}"), old
        assert any(f"is now hydrolib.{new}" in str(w.message) for w in said), old
    from hydrolib.analyses.calibrate import run as new_run
    from hydrolib.calibrate import run as old_run   # a submodule of a moved package
    assert old_run is new_run
    from hydrolib.results import read_data, write_results
    assert read_data.__module__ == "hydrolib.read.data" and write_results.__module__ == "hydrolib.results.files"


def test_the_readmes_component_is_one_file_and_charges_a_volume_as_a_laminar_leak(tmp_path):
    """The docs' 'add a component' code, run as the one file it says it is: a supply
    charging a volume through it follows p(t) = p_S (1 - exp(-β G t / V)) (own formula)."""
    import importlib.util
    import math
    import re

    from hydrolib.read.circuit import loads_circuit
    from hydrolib.compile.compiler import compile_circuit
    from hydrolib.solve.simulate import simulate
    page = (ROOT / "docs" / "how-to" / "add-a-component.md").read_text()
    code = re.search(r"```python\n(.*?)```", page, re.S).group(1)
    (tmp_path / "_readme_part.py").write_text(code)   # a file: the compiler reads its kernels' source
    found = importlib.util.spec_from_file_location("hydrolib.components._readme_part", tmp_path / "_readme_part.py")
    try:
        found.loader.exec_module(importlib.util.module_from_spec(found))
        spec = loads_circuit("""
name: leak
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  supply: {type: supply, pressure: 100 bar}
  leak: {type: laminar_leak, conductance: 1.0e-11 m^3/s/Pa}
  hose: {type: volume, volume: 1 l}
connections:
  inlet: [supply.p, leak.a]
  node: [leak.b, hose.a]
outputs:
  p: {signal: node.p, unit: bar}
metrics: {t_end: 0.3 s}
""")
        model = compile_circuit(spec)
        sol = simulate(model, 0.3)
        tau = 1e-3 / (1e9 * 1e-11)   # V / (β G) = 0.1 s
        for t in (0.05, 0.1, 0.2):
            i = int(round(t * 1000))
            assert sol["p"][i] == pytest.approx(100e5 * (1 - math.exp(-sol.t[i] / tau)), rel=1e-4)
    finally:
        REGISTRY.pop("laminar_leak", None)


def test_every_bundled_components_initial_kernels_give_its_initial_state():
    """initial_kernels (what the FMU computes its start state from, in C) and initial() (what
    hydro simulate starts from) agree on every component of every bundled circuit, at the file's
    values and at moved initial values; a kernel is called as the FMU calls it."""
    from hydrolib.api import load_model
    from hydrolib.results.fmu import initial_rules
    from hydrolib.solve.simulate import initial_values
    for path in sorted((ROOT / "circuits").glob("*.yaml")):
        model, values = load_model(path, {})
        th = model.theta(values)
        for comp in model.spec.components.values():
            for moved in (0.0, 0.1):
                value = lambda name, c=comp.name: model.value(th, f"{c}.{name}") + (  # noqa: E731
                    moved if name.startswith("initial") else 0.0)
                start = initial_values(comp, value)
                for state, rule in initial_rules(comp).items():
                    got = rule if isinstance(rule, float) else value(rule) if isinstance(rule, str) \
                        else rule[0](*(value(n) for n in rule[1]))
                    assert got == start[state], f"{path.stem}: {comp.name}.{state}"


def test_every_output_group_has_its_figure_and_every_figure_its_group():
    """The quantities outputs are grouped by (compile/model.py) and the figures drawn for them
    (results/plots.py) are one list: a group without a figure would fall into 'other outputs'."""
    from hydrolib.compile.model import OUTPUT_GROUPS
    from hydrolib.results.plots import GROUPS
    assert set(OUTPUT_GROUPS) == set(GROUPS)


def _class_names(tree: ast.Module, cls: str) -> list[str]:
    """Public names a class body binds (attributes, methods), read from its source."""
    body = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls).body
    names = [b.name for b in body if isinstance(b, (ast.FunctionDef, ast.AsyncFunctionDef))]
    names += [b.target.id for b in body if isinstance(b, ast.AnnAssign) and isinstance(b.target, ast.Name)]
    names += [t.id for b in body if isinstance(b, ast.Assign) for t in b.targets if isinstance(t, ast.Name)]
    return [n for n in names if not n.startswith("_")]


def test_the_component_base_class_is_the_modelling_protocol_only():
    """Component holds what every part declares to be modelled (ports, parameters, tables, states,
    effects, kernels, choices, emit) and at most 20 public names; the hooks of reading, solving,
    sizing, validity, calibration, drawing and the FMU are declared in the stage that reads them
    (component.hook), so a new part implements only what it needs."""
    names = _class_names(ast.parse((LIBRARY / "component.py").read_text()), "Component")
    assert len(names) <= 20, names
    for stage_hook in ("symbol", "sizing_rules", "check", "initial", "initial_kernels", "validate",
                       "bench_estimates", "term_curve", "schematic_source", "assumptions", "energy_role"):
        assert stage_hook not in names, stage_hook


def test_no_component_module_imports_the_solve_or_results_stage():
    """A part is declarations and emit: what it reads of a run comes through its own hooks'
    arguments, never from the solver's or the results' modules."""
    late = []
    for path in sorted((LIBRARY / "components").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                names = [node.module or ""] + [f"{node.module or ''}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            late += [f"{path.name}: {n}" for n in names if {"solve", "results"} & set(n.split("."))]
    assert late == [], late


CODE_IN_TEXT = re.compile(r"(^|\s|\()[-+*/](\s|$|\()|[-+*/]\s*$|\w\(")


def _arithmetic_in_text(tree) -> list[int]:
    """Lines of f-strings inside a function that takes the emitter (`e`) whose text is code: an
    operator between its values, or a call written round one. A name (f"flow_{k}") and a message
    (anything raised or passed to an error) are not."""
    out = []
    for f in ast.walk(tree):
        if not (isinstance(f, ast.FunctionDef) and "e" in [a.arg for a in f.args.args]):
            continue
        said = {id(n) for r in ast.walk(f) if isinstance(r, ast.Raise) for n in ast.walk(r)}
        for n in ast.walk(f):
            if isinstance(n, ast.JoinedStr) and id(n) not in said and \
                    any(isinstance(v, ast.FormattedValue) for v in n.values):
                text = "".join(v.value if isinstance(v, ast.Constant) else " x " for v in n.values)
                if CODE_IN_TEXT.search(text):
                    out.append(n.lineno)
    return out


def test_no_component_writes_arithmetic_into_text():
    """emit builds expressions (hydrolib/expr.py): every backend, the Jacobian's pattern and its
    exact values read one syntax tree, and no text pasted into text changes a meaning."""
    found = [f"{p.name}:{line}" for p in sorted((LIBRARY / "components").glob("*.py"))
             for line in _arithmetic_in_text(ast.parse(p.read_text()))]
    assert found == [], found


def test_the_contract_guards_can_fail():
    """The name count reads every kind of binding (the old base class had 47 public names)."""
    src = ("class Component:\n    type = ''\n    ports: tuple = ()\n    def symbol(self, pen): pass\n"
           "    @classmethod\n    def port(cls, name): pass\n    def _private(self): pass\n")
    assert _class_names(ast.parse(src), "Component") == ["symbol", "port", "ports", "type"]
    emit = ("def emit(self, e):\n    e.flow('a', f'-{q}')\n    e.volume('a', f'{v} * (1.0 - {on})')\n"
            "    e.deriv(f'flow_{k}', q)\n    e.flow('b', f'max({a}, {b})')\n"
            "    raise HydroError(f'net {n} - {m}')\n")
    assert _arithmetic_in_text(ast.parse(emit)) == [2, 3, 5]


def test_a_parts_hooks_read_a_run_through_its_own_interface_not_the_solver():
    """check, term_curve and implausible take a Run (signals by name, times, a port's pressure):
    a run made here from plain arrays, no solver at all, is enough. A cylinder driven 3 mm past
    its stroke from 1 to 2 s is said so, with its time and its overtravel."""
    import numpy as np

    from hydrolib.component import Run, port_pressure
    from hydrolib.read.circuit import load_circuit
    spec = load_circuit(ROOT / "circuits" / "crane.yaml")
    cyl = spec.components["cylinder"]
    t = np.linspace(0.0, 3.0, 301)
    stroke = cyl.values["stroke"]
    s = np.where((t >= 1.0) & (t <= 2.0), stroke + 3e-3, 0.5 * stroke)
    nets = spec.nets
    piston = next(n for n, ports in nets.items() if ("cylinder", "piston") in ports)
    signals = {"cylinder.position": s, f"{piston}.p": np.full_like(t, 100e5)}
    run = Run(t, signals.__getitem__, nets)
    said = cyl.check(run)
    assert len(said) == 1 and "from 1.0 s to 2.0 s" in said[0] and "3.00 mm" in said[0]
    assert np.all(port_pressure(cyl, run, "piston") == 100e5)
    assert cyl.check(Run(t, {"cylinder.position": 0.5 * stroke + 0 * t}.__getitem__, nets)) == []
