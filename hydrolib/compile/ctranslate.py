"""The generated right-hand side and its kernels as C (the simulation library, the FMU), and the
integrator of solve/rodas.py (translate_integrator).

The kernels are a small subset of Python (float arithmetic, math functions, if/while/for over a
range, tuple returns, 1-D arrays and the 2-D input table), so a direct translation of their syntax
tree is enough; anything outside the subset is refused with the kernel's name, never guessed.
Every scalar is a double; array indices are cast to long where they are used.
The integrator is written in a typed subset of that (Translator.typed): `int`, `int[]` and
`byte[]` annotations give long, long * and unsigned char *, loop counters and integer constants
are integers, `/` divides doubles as Python's does, `a[k:]` passes an array's tail as a pointer,
and a call may stand as a statement.
"""
from __future__ import annotations

import ast
from functools import lru_cache

from ..errors import HydroError
from ..kernel_subset import BOOL_VALUE, CHAINED, FLOOR_DIV, MOD

MATH = {"sqrt", "exp", "log", "log10", "tanh", "sinh", "cosh", "sin", "cos", "tan", "asin", "acos", "atan",
        "atan2", "floor", "ceil", "hypot", "fabs", "pow", "isfinite"}
TABLE = "tab"          # the 2-D input table: (time row + one row per input) × samples
# Python's (and numba's) min and max: the first argument unless the second is below (above) it.
# C's fmin/fmax differ where a NaN comes in, and gcc calls them in libm (2 % of the crane's rhs).
MINMAX = """#ifndef HYDRO_PY_MINMAX
#define HYDRO_PY_MINMAX
static inline double py_min(double a, double b) { return b < a ? b : a; }
static inline double py_max(double a, double b) { return b > a ? b : a; }
#endif
"""


def is_jacobian(name: str) -> bool:
    """Whether a generated function is the Jacobian's code (compile/forward.py names it): jac_exact,
    or a kernel's derivative k__d<mask> (a mask of 0 and 1)."""
    return name == "jac_exact" or ("__d" in name and name.rpartition("__d")[2].strip("01") == "")


class Refused(HydroError):
    pass


class _Facts:
    """What the translator asks of one function's syntax tree, found in one walk and kept on the
    tree: the crane's rhs and Jacobian are 50 000 nodes, and seven walks of each (one per question,
    for the kernels and again for the integrator) were most of a new circuit's translation."""

    def __init__(self, tree: ast.FunctionDef):
        self.return_sizes, self.valued = set(), False
        self.subscripted, self.stored, self.shaped, self.sliced = set(), set(), set(), set()
        self.targets, self.calls = set(), []
        for n in ast.walk(tree):
            if isinstance(n, ast.Return) and n.value is not None:
                self.valued = True
                self.return_sizes.add(len(n.value.elts) if isinstance(n.value, ast.Tuple) else 1)
            elif isinstance(n, ast.Subscript) and isinstance(n.value, ast.Name):
                self.subscripted.add(n.value.id)
                if isinstance(n.ctx, ast.Store):
                    self.stored.add(n.value.id)
            elif isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.attr == "shape":
                self.shaped.add(n.value.id)
            elif isinstance(n, ast.Call) and isinstance(n.func, ast.Name):
                self.calls.append(n)
            if isinstance(n, ast.Assign) and isinstance(n.value, ast.Subscript) and \
                    isinstance(n.value.slice, ast.Slice) and isinstance(n.value.value, ast.Name):
                self.sliced.add(n.value.value.id)
            self.targets.update(_targets(n))


def facts(tree: ast.FunctionDef) -> _Facts:
    """The tree's _Facts, found on first use (a tree is never changed once parsed)."""
    found = getattr(tree, "_hydro_facts", None)
    if found is None:
        found = tree._hydro_facts = _Facts(tree)
    return found


@lru_cache(maxsize=1)
def parse(source: str) -> ast.Module:
    """A generated module's syntax tree, parsed once for the kernels' and the integrator's
    translation (and their facts kept on it); only the last is kept (the crane's is 6 MB)."""
    return ast.parse(source)


def returns_of(tree: ast.FunctionDef) -> int:
    """How many values the function returns (1, or the length of its returned tuples)."""
    sizes = set(facts(tree).return_sizes)
    if len(sizes) > 1:
        raise Refused(f"kernel '{tree.name}' returns tuples of different lengths")
    return sizes.pop() if sizes else 1


def arrays_of(tree: ast.FunctionDef) -> set[str]:
    """Parameters used as arrays (subscripted, annotated `np.ndarray`, or passed on where an array
    goes)."""
    params = {a.arg for a in tree.args.args}
    typed = {a.arg for a in tree.args.args if isinstance(a.annotation, ast.Attribute) and a.annotation.attr == "ndarray"}
    return (params & (facts(tree).subscripted | facts(tree).shaped)) | typed


class Translator:
    """One Python function (a kernel, or rhs) into one C function."""

    def __init__(self, tree: ast.FunctionDef, arities: dict[str, int], arrays: dict[str, set[str]],
                 table_inputs: bool = False, written: set[str] | None = None, typed: bool = False):
        self.tree, self.arities, self.arrays, self.table_inputs = tree, arities, arrays, table_inputs
        self.name = tree.name
        self.mine = arrays[tree.name]
        self.n_out = arities[tree.name]
        # arrays the function writes (rhs's dy and rec, the L U's lu): the rest are const
        self.written = _stored(tree) if written is None else written
        # typed (the integrator): `int` and `int[]` annotations are long and long *, loop counters
        # are long, a local assigned a slice is a pointer, and / always divides doubles
        self.typed = typed
        self.ints, self.pointers = (_int_locals(tree), _pointer_locals(tree)) if typed else (set(), {})

    def refuse(self, node, what):
        raise Refused(f"cannot export kernel '{self.name}' to C: {what} (line {getattr(node, 'lineno', '?')})")

    # --- the function ------------------------------------------------------------------------
    def signature(self) -> str:
        if self.typed:
            return self.typed_signature()
        args = []
        for a in self.tree.args.args:
            if a.arg == TABLE and a.arg in self.mine:
                args += ["const double *tab", "long tab_cols"]
            elif a.arg in self.mine:
                args.append(f"{'' if a.arg in self.written else 'const '}double *{a.arg}")
            else:
                args.append(f"double {a.arg}")
        if self.n_out > 1:
            args += [f"double *out_{i}" for i in range(self.n_out)]
        ret = "double" if self.n_out == 1 and self.name not in ("rhs", "deriv", "outputs") else "void"
        return f"static {ret} k_{self.name}({', '.join(args) or 'void'})"

    def typed_signature(self) -> str:
        args = []
        for a in self.tree.args.args:
            kind = _annotation(a.annotation)
            const = "" if a.arg in self.written else "const "
            if a.arg == TABLE and a.arg in self.mine:
                args += ["const double *tab", "long tab_cols"]
            elif kind in ("int[]", "byte[]"):
                args.append(f"{const}{'long' if kind == 'int[]' else 'unsigned char'} *{a.arg}")
            elif a.arg in self.mine:
                args.append(f"{const}double *{a.arg}")
            else:
                args.append(f"{'long' if kind == 'int' else 'double'} {a.arg}")
        valued = facts(self.tree).valued
        ret = {"int": "long"}.get(_annotation(self.tree.returns), "double") if valued else "void"
        return f"static {ret} k_{self.name}({', '.join(args) or 'void'})"

    def function(self) -> str:
        params = {a.arg for a in self.tree.args.args}
        local = sorted(facts(self.tree).targets - params)
        body = [s for s in self.tree.body if not _is_docstring(s)]
        lines = [self.signature() + " {"]
        if self.typed:
            for kind, star, names in (("long", "", [v for v in local if v in self.ints]),
                                      ("double", "*", [v for v in local if self.pointers.get(v) == "double"]),
                                      ("long", "*", [v for v in local if self.pointers.get(v) == "long"]),
                                      ("unsigned char", "*",
                                       [v for v in local if self.pointers.get(v) == "unsigned char"])):
                if names:
                    lines.append(f"    {kind} " + ", ".join(star + v for v in names) + ";")
            local = [v for v in local if v not in self.ints and v not in self.pointers]
        if local:
            lines.append("    double " + ", ".join(local) + ";")
        lines += self.block(body, 1)
        lines.append("}")
        return "\n".join(lines)

    # --- statements --------------------------------------------------------------------------
    def block(self, stmts, depth) -> list[str]:
        out = []
        for s in stmts:
            out += self.stmt(s, depth)
        return out

    def stmt(self, s, depth) -> list[str]:
        pad = "    " * depth
        if isinstance(s, ast.Assign):
            if len(s.targets) != 1:
                self.refuse(s, "chained assignment")
            target = s.targets[0]
            if isinstance(target, ast.Tuple) and isinstance(s.value, ast.Tuple) and \
                    len(target.elts) == len(s.value.elts):   # a, b = x, y: both sides read first
                tmp = ", ".join(f"_t{i} = {self.expr(v)}" for i, v in enumerate(s.value.elts))
                sets = " ".join(f"{self.lvalue(t)} = _t{i};" for i, t in enumerate(target.elts))
                return [f"{pad}{{ double {tmp}; {sets} }}"]
            if isinstance(target, ast.Tuple):
                call = s.value
                if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)
                        and self.arities.get(call.func.id, 1) == len(target.elts)):
                    self.refuse(s, "a tuple assigned from something other than a kernel returning as many")
                outs = ", ".join(f"&{self.lvalue(t)}" for t in target.elts)
                return [f"{pad}k_{call.func.id}({self.call_args(call)}, {outs});"]
            return [f"{pad}{self.lvalue(target)} = {self.expr(s.value)};"]
        if isinstance(s, ast.AnnAssign) and self.typed and s.value is not None:
            return [f"{pad}{self.lvalue(s.target)} = {self.expr(s.value)};"]
        if isinstance(s, ast.Expr) and isinstance(s.value, ast.Call) and self.typed:
            return [f"{pad}{self.expr(s.value)};"]
        if isinstance(s, ast.Continue) and self.typed:
            return [f"{pad}continue;"]
        if isinstance(s, ast.AugAssign):
            op = self.binop(s.op, self.lvalue(s.target), self.expr(s.value))
            return [f"{pad}{self.lvalue(s.target)} = {op};"]
        if isinstance(s, ast.Return):
            if self.n_out > 1:
                vals = s.value.elts
                return [f"{pad}*out_{i} = {self.expr(v)};" for i, v in enumerate(vals)] + [f"{pad}return;"]
            return [f"{pad}return {self.expr(s.value)};"] if s.value is not None else [f"{pad}return;"]
        if isinstance(s, ast.If):
            out = [f"{pad}if ({self.test(s.test)}) {{"] + self.block(s.body, depth + 1)
            if s.orelse:
                out += [f"{pad}}} else {{"] + self.block(s.orelse, depth + 1)
            return out + [f"{pad}}}"]
        if isinstance(s, ast.While):
            return [f"{pad}while ({self.test(s.test)}) {{"] + self.block(s.body, depth + 1) + [f"{pad}}}"]
        if isinstance(s, ast.For):
            it = s.iter
            if not (isinstance(it, ast.Call) and isinstance(it.func, ast.Name) and it.func.id in ("range", "prange")
                    and isinstance(s.target, ast.Name) and not s.orelse):
                self.refuse(s, "a loop that is not over range()")
            a = [self.expr(x) for x in it.args]
            lo, hi, step = ("0", a[0], "1") if len(a) == 1 else (a[0], a[1], a[2] if len(a) > 2 else "1")
            v = s.target.id
            return [f"{pad}for ({v} = {lo}; ({step}) > 0 ? {v} < {hi} : {v} > {hi}; {v} += {step}) {{"] + \
                self.block(s.body, depth + 1) + [f"{pad}}}"]
        if isinstance(s, ast.Pass):
            return []
        if isinstance(s, ast.Expr) and _is_docstring(s):
            return []
        if isinstance(s, ast.Break):
            return [f"{pad}break;"]
        self.refuse(s, f"a {type(s).__name__} statement")

    def lvalue(self, t) -> str:
        if isinstance(t, ast.Name):
            return t.id
        if isinstance(t, ast.Subscript):
            return self.subscript(t)
        self.refuse(t, "an assignment target that is not a name or an array element")

    # --- expressions -------------------------------------------------------------------------
    def expr(self, e) -> str:
        if isinstance(e, ast.Constant):
            if isinstance(e.value, bool):
                return "1.0" if e.value else "0.0"
            if isinstance(e.value, int) and self.typed:   # an integer (loop bounds and steps, indices)
                return str(e.value)
            if isinstance(e.value, (int, float)):
                return repr(float(e.value))
            self.refuse(e, f"the constant {e.value!r}")
        if isinstance(e, ast.Name):
            return e.id
        if isinstance(e, ast.BinOp):
            return self.binop(e.op, self.expr(e.left), self.expr(e.right))
        if isinstance(e, ast.UnaryOp):
            v = self.expr(e.operand)
            return {ast.USub: f"(-{v})", ast.UAdd: v, ast.Not: f"(!({v}))"}.get(type(e.op)) or self.refuse(e, "operator")
        if isinstance(e, ast.BoolOp):     # only as a test (self.test): as a value C gives 0 or 1
            self.refuse(e, BOOL_VALUE)
        if isinstance(e, ast.Compare):
            if len(e.ops) > 1:
                self.refuse(e, CHAINED)
            ops = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!="}
            parts, left = [], e.left
            for op, right in zip(e.ops, e.comparators):
                if type(op) not in ops:
                    self.refuse(e, "a comparison other than < <= > >= == !=")
                parts.append(f"({self.expr(left)} {ops[type(op)]} {self.expr(right)})")
                left = right
            return "(" + " && ".join(parts) + ")"
        if isinstance(e, ast.IfExp):
            return f"(({self.test(e.test)}) ? ({self.expr(e.body)}) : ({self.expr(e.orelse)}))"
        if isinstance(e, ast.Subscript):
            return self.subscript(e)
        if isinstance(e, ast.Attribute):
            if isinstance(e.value, ast.Name) and e.value.id == "math" and e.attr == "pi":
                return "3.141592653589793"
            self.refuse(e, f"the attribute {ast.unparse(e)}")
        if isinstance(e, ast.Call):
            return self.call(e)
        self.refuse(e, f"a {type(e).__name__} expression")

    def test(self, e) -> str:
        """A truth test (an if's, a while's, a conditional's): `and`, `or` and `not` mean in C what
        they mean in Python here, and nowhere else (kernel_subset.py)."""
        if isinstance(e, ast.BoolOp):
            op = " && " if isinstance(e.op, ast.And) else " || "
            return "(" + op.join(self.test(v) for v in e.values) + ")"
        if isinstance(e, ast.UnaryOp) and isinstance(e.op, ast.Not):
            return f"(!({self.test(e.operand)}))"
        return self.expr(e)

    def binop(self, op, a, b) -> str:
        simple = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/"}
        if isinstance(op, ast.Div) and self.typed:   # Python's /: a double's quotient even of two ints
            return f"((double)({a}) / {b})"
        if type(op) in simple:
            return f"({a} {simple[type(op)]} {b})"
        if isinstance(op, ast.Pow):
            return f"pow({a}, {b})"
        if isinstance(op, (ast.Mod, ast.FloorDiv)):
            self.refuse(op, MOD if isinstance(op, ast.Mod) else FLOOR_DIV)
        self.refuse(op, "an operator")

    def subscript(self, e) -> str:
        if isinstance(e.value, ast.Attribute) and e.value.attr == "shape":   # tab.shape[1]
            if ast.unparse(e) == f"{TABLE}.shape[1]":
                return "(double)tab_cols"
            self.refuse(e, "an array shape other than tab.shape[1]")
        if not isinstance(e.value, ast.Name):
            self.refuse(e, "a subscript of an expression")
        name, index = e.value.id, e.slice
        if isinstance(index, ast.Slice) and self.typed:   # a[k:]: the tail, passed on as a pointer
            if index.upper is not None or index.step is not None or index.lower is None:
                self.refuse(e, "a slice other than a[k:]")
            return f"({name} + (long)({self.expr(index.lower)}))"
        if name == TABLE:
            if not (isinstance(index, ast.Tuple) and len(index.elts) == 2):
                self.refuse(e, "the input table indexed other than tab[row, column]")
            r, c = (self.expr(x) for x in index.elts)
            return f"tab[(long)({r}) * tab_cols + (long)({c})]"
        return f"{name}[(long)({self.expr(index)})]"

    def call_args(self, call) -> str:
        out = []
        for a in call.args:
            if isinstance(a, ast.Name) and a.id == TABLE:
                out += ["tab", "tab_cols"]
            else:
                out.append(self.expr(a))
        return ", ".join(out)

    def call(self, e) -> str:
        f = e.func
        if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id == "math" and f.attr in MATH:
            return f"{f.attr}({', '.join(self.expr(a) for a in e.args)})"
        if not isinstance(f, ast.Name):
            self.refuse(e, f"a call of {ast.unparse(f)}")
        args = [self.expr(a) for a in e.args]
        if f.id == "abs":
            return f"fabs({args[0]})"
        if f.id in ("min", "max") and len(args) >= 2:
            out = args[0]
            for a in args[1:]:
                out = f"py_{f.id}({out}, {a})"
            return out
        if f.id == "float":
            return f"((double)({args[0]}))"
        if f.id == "int":
            return f"((double)(long)({args[0]}))"
        if f.id == "table_lerp" and self.table_inputs:   # in the FMU an input is the host's value
            return f"u[(long)({args[1]}) - 2]"   # rows 0 and 1: time and its lookup index
        if f.id in self.arities:
            if self.arities[f.id] != 1:
                self.refuse(e, f"kernel '{f.id}' returns a tuple inside an expression")
            return f"k_{f.id}({self.call_args(e)})"
        self.refuse(e, f"a call of '{f.id}'")


def _propagate(trees, arrays) -> dict[str, set[str]]:
    """A parameter passed on where a callee takes an array is an array too (v in delayed_edge)."""
    return _spread(trees, {t.name: [a.arg for a in t.args.args] for t in trees}, arrays)


def _spread(callers, params: dict[str, list[str]], marked: dict[str, set[str]], tails: bool = False) -> dict:
    """The fixpoint over calls: a caller's parameter passed (by name, or with `tails` as a[k:]) where
    a callee's parameter is marked is marked too (an array; a written array)."""
    # each caller's calls found once: walking the trees again on every pass cost 0.5 s of a new
    # circuit's 2 s of translation (the rhs and the Jacobian are long straight lines)
    calls = [facts(t).calls for t in callers]
    changed = True
    while changed:
        changed = False
        for t, mine in zip(callers, calls):
            for call in mine:
                for name, a in zip(params.get(call.func.id, []), call.args):
                    base = a.value if tails and isinstance(a, ast.Subscript) and isinstance(a.slice, ast.Slice) else a
                    if name in marked[call.func.id] and isinstance(base, ast.Name) and base.id in params[t.name] \
                            and base.id not in marked[t.name]:
                        marked[t.name].add(base.id)
                        changed = True
    return marked


def _annotation(a) -> str | None:
    return a.value if isinstance(a, ast.Constant) and isinstance(a.value, str) else getattr(a, "id", None)


def _stored(tree) -> set[str]:
    return set(facts(tree).stored)


def _int_locals(tree) -> set[str]:
    """Loop counters and names annotated `int` where first assigned."""
    loops = {n.target.id for n in ast.walk(tree) if isinstance(n, ast.For) and isinstance(n.target, ast.Name)}
    return loops | {n.target.id for n in ast.walk(tree) if isinstance(n, ast.AnnAssign)
                    and isinstance(n.target, ast.Name) and _annotation(n.annotation) == "int"}


def _pointer_locals(tree) -> dict[str, str]:
    """Locals assigned a slice of an array (work[k:]), with the element type of that array."""
    kinds = {a.arg: {"int[]": "long", "byte[]": "unsigned char"}.get(_annotation(a.annotation), "double")
             for a in tree.args.args}
    out = {}
    for n in ast.walk(tree):
        if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name) and isinstance(n.value, ast.Subscript) \
                and isinstance(n.value.slice, ast.Slice) and isinstance(n.value.value, ast.Name):
            out[n.targets[0].id] = kinds.get(n.value.value.id, "double")
    return out


def _targets(node) -> list[str]:
    if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
        return [node.target.id]
    if isinstance(node, (ast.Assign, ast.AugAssign, ast.For)):
        ts = node.targets if isinstance(node, ast.Assign) else [node.target]
        out = []
        for t in ts:
            out += [x.id for x in ([t] if isinstance(t, ast.Name) else getattr(t, "elts", [])) if isinstance(x, ast.Name)]
        return out
    return []


def _is_docstring(s) -> bool:
    return isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant) and isinstance(s.value.value, str)


def translate(source: str, host_inputs: bool = True) -> str:
    """C source of every kernel of a generated module and of its rhs, prototypes first (`source` is
    CompiledModel.source: the kernels, rhs and deriv).

    host_inputs (the FMU): rhs(t, y, th, tab, tab_cols, dy, rec, u) takes each input's value from
    the host's u. Otherwise (the simulation library, csolver.py) inputs come from the table as in
    Python, and deriv(t, y, th, tab, tab_cols, dy), rhs without the records, is translated too.
    """
    tree = parse(source)
    defs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    # the FMU's host integrates and observes: the Jacobian's code (forward.py) and the outputs'
    # observer are the simulation library's only
    tops = [next(n for n in defs if n.name == "rhs")] + \
        ([] if host_inputs else [n for n in defs if n.name in ("deriv", "outputs")])
    trees = [n for n in defs if n.name not in ("rhs", "deriv", "outputs") and not (host_inputs and is_jacobian(n.name))]
    arities = {t.name: returns_of(t) for t in trees}
    arities.update({t.name: 1 for t in tops})
    arrays = _propagate(trees, {t.name: arrays_of(t) for t in trees})
    arrays.update(rhs={"y", "th", "tab", "dy", "rec"}, deriv={"y", "th", "tab", "dy"},
                  outputs={"y", "th", "tab", "dy", "rec"})
    consts = [f"static const double {n.targets[0].id} = {float(n.value.value)!r};" for n in tree.body
              if isinstance(n, ast.Assign) and len(n.targets) == 1 and isinstance(n.targets[0], ast.Name)
              and isinstance(n.value, ast.Constant) and isinstance(n.value.value, (int, float))]
    units = [Translator(t, arities, arrays) for t in trees] + \
        [Translator(t, arities, arrays, table_inputs=host_inputs) for t in tops]
    if not host_inputs:
        return MINMAX + "\n".join(consts + [u.signature() + ";" for u in units]) + "\n\n" + \
            "\n\n".join(u.function() for u in units) + "\n"
    rhs_unit = units[-1]
    rhs_sig = rhs_unit.signature()[:-1] + ", const double *u)"   # the host's input values
    protos = [u.signature() + ";" for u in units[:-1]] + [rhs_sig + ";"]
    bodies = [u.function() for u in units[:-1]]
    body = rhs_unit.function().split("\n", 1)[1]
    return MINMAX + "\n".join(consts + protos) + "\n\n" + "\n\n".join(bodies) + "\n\n" + rhs_sig + " {\n" + body + "\n"


def translate_functions(fns, known: str = "") -> str:
    """C of kernels outside a generated module (a component's initial_kernels, for the FMU's start
    state): each as k_<name>, prototypes first; those already defined in `known` (C text holding
    the module's kernels) are left out, so one kernel is never defined twice."""
    import inspect
    import textwrap
    trees = [ast.parse(textwrap.dedent(inspect.getsource(fn))).body[0] for fn in fns]
    trees = [t for t in {t.name: t for t in trees}.values() if f" k_{t.name}(" not in known]
    arities = {t.name: returns_of(t) for t in trees}
    arrays = _propagate(trees, {t.name: arrays_of(t) for t in trees})
    units = [Translator(t, arities, arrays) for t in trees]
    return MINMAX + "\n".join(u.signature() + ";" for u in units) + "\n\n" + "\n\n".join(u.function() for u in units) + "\n"


def translate_integrator(template: str, source: str) -> str:
    """C of the integrator (solve/rodas.py, the part above `# --- Python only ---`) for the
    generated module `source`, whose kernels, deriv and L U it calls: each function as k_<name>,
    in the typed subset (Translator.typed). The template's scalar constants come with it; its
    arrays and the module's are the caller's (csolver.c_source)."""
    text = template.split("# --- template begins ---", 1)[1].split("# --- Python only ---", 1)[0]
    tree, module = ast.parse(text), parse(source)
    own = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    others = [n for n in module.body if isinstance(n, ast.FunctionDef)]
    clash = {t.name for t in own} & {t.name for t in others}
    if clash:
        raise Refused(f"a kernel has the name of an integrator function: {', '.join(sorted(clash))}")
    arities = {t.name: returns_of(t) for t in own + others}
    arrays = {t.name: arrays_of(t) for t in others}
    arrays.update(rhs={"y", "th", "tab", "dy", "rec"}, deriv={"y", "th", "tab", "dy"})
    arrays.update({t.name: arrays_of(t) | {a.arg for a in t.args.args
                                           if _annotation(a.annotation) in ("int[]", "byte[]")} for t in own})
    arrays = _propagate(own + others, arrays)
    written = _written(own, others)
    consts = [f"static const double {n.targets[0].id} = {float(n.value.value)!r};" for n in tree.body
              if isinstance(n, ast.Assign) and len(n.targets) == 1 and isinstance(n.targets[0], ast.Name)
              and isinstance(n.value, ast.Constant) and isinstance(n.value.value, (int, float))]
    units = [Translator(t, arities, arrays, written=written[t.name], typed=True) for t in own]
    return "\n".join(consts + [u.signature() + ";" for u in units]) + "\n\n" + \
        "\n\n".join(u.function() for u in units) + "\n"


def _written(own, others) -> dict[str, set[str]]:
    """Each function's parameters it writes: stored into, sliced into a local, or passed (whole or
    as a[k:]) where a callee writes, so that the rest can be const."""
    params = {t.name: [a.arg for a in t.args.args] for t in own + others}
    out = {t.name: (_stored(t) | facts(t).sliced) & set(params[t.name]) for t in own + others}
    return _spread(own, params, out, tails=True)
