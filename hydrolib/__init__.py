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
    "inventory": "results.inventory",
}


class _Moved(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """hydrolib.<old>[.sub] is hydrolib.<new>[.sub], the same module object."""

    def find_spec(self, name, path=None, target=None):
        parts = name.split(".")
        if len(parts) < 2 or parts[0] != __name__ or parts[1] not in MOVED:
            return None
        return importlib.util.spec_from_loader(name, self)

    def create_module(self, spec):
        parts = spec.name.split(".")
        new = ".".join([__name__, MOVED[parts[1]], *parts[2:]])
        warnings.warn(f"{spec.name} is now {new}", DeprecationWarning, stacklevel=3)
        return importlib.import_module(new)

    def exec_module(self, module):
        pass


sys.meta_path.insert(0, _Moved())   # before the path finder: a submodule of a moved package too
