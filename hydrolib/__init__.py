"""hydro's library, laid out by the stages data flows through: read/ (circuit in), compile/,
solve/, analyses/, results/ (out); components/ are the parts; api.py the calls behind each command."""
import importlib
import importlib.abc
import importlib.util
import sys
import warnings

# where each module lived before the stages (a script's `from hydrolib.simulate import simulate`
# still runs, and says where the module is now; hydrolib.results is the results/ package, which
# offers what the module did)
MOVED = {
    "yamlsrc": "read.yamlsrc", "circuit": "read.circuit", "catalogue": "read.catalogue",
    "compiler": "compile.compiler", "codegen": "compile.codegen", "ctranslate": "compile.ctranslate",
    "sparsity": "compile.sparsity", "model": "compile.model", "csolver": "compile.csolver",
    "simulate": "solve.simulate", "cluster": "analyses.cluster", "sizing": "analyses.sizing",
    "linearize": "analyses.linearize", "robustness": "analyses.robustness", "validity": "analyses.validity",
    "metrics": "analyses.metrics", "filters": "analyses.filters", "optimize": "analyses.optimize",
    "calibrate": "analyses.calibrate", "plots": "results.plots",
    "schematic": "results.schematic", "schematic_route": "results.schematic_route", "fmu": "results.fmu",
    "inventory": "results.provenance",
    # renamed to say what they hold
    "regularize": "smooth_laws", "canvas": "figure_canvas", "results.inventory": "results.provenance",
    "analyses.calibrate.sparse_stage": "analyses.calibrate.sparse_terms",
    "analyses.calibrate.evidence": "analyses.calibrate.residual_tests",
}


def _moved(name: str):
    """(old key, the rest) of a module name that MOVED renames, or None."""
    parts = name.split(".")
    if len(parts) < 2 or parts[0] != __name__:
        return None
    for k in range(len(parts) - 1, 0, -1):
        key = ".".join(parts[1:k + 1])
        if key in MOVED:
            return key, parts[k + 1:]
    return None


class _Moved(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """hydrolib.<old>[.sub] is hydrolib.<new>[.sub], the same module object."""

    def find_spec(self, name, path=None, target=None):
        return importlib.util.spec_from_loader(name, self) if _moved(name) else None

    def create_module(self, spec):
        key, rest = _moved(spec.name)
        new = ".".join([__name__, MOVED[key], *rest])
        warnings.warn(f"{spec.name} is now {new}", DeprecationWarning, stacklevel=3)
        return importlib.import_module(new)

    def exec_module(self, module):
        pass


sys.meta_path.insert(0, _Moved())   # before the path finder: a submodule of a moved package too
