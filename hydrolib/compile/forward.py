"""Exact derivatives, generated with the rhs: each kernel's forward mode, and the Jacobian.

Why: the integrator's Jacobian by column-coloured differences costs one rhs call per colour, and
on a machine whose sections share a pump and an LS line the colours grow with the sections (2, 4
and 8 functions: 16.8, 22.7 and 34.9 rhs calls a step). Differentiating the generated code itself
(forward mode, Griewank & Walther, "Evaluating Derivatives", ch. 3) gives the Jacobian in one
pass whose cost follows its nonzeros, exact where differences have an error of about √eps.

Two generators, one set of rules (`Tangents`, the derivative of each expression form):
- a kernel k(a0, ..., am-1) and a mask of the arguments that carry a state or t where it is
  called give `k__d<mask>(a0, ..., am-1)`, which returns k's outputs and then, output by output,
  the partial derivatives with respect to the marked arguments. Its body is k's, each variable
  with a tangent per marked argument (dense: k may branch and loop);
- the rhs's straight-line body gives `jac_exact(t, y, th, tab, jac, ft)`: each local keeps its
  tangents only for the columns it depends on (sparse), and each dy[i] writes its row of the
  Jacobian (jac, flat and row-major) and of ∂f/∂t (ft).
Both are in the kernels' subset (kernel_subset.py), so numba, plain Python and the C translator
run them as they run the rhs. A kink (min, max, abs, a branch) takes the derivative of the side
the point is on; at the kink itself, the side Python's comparison picks.

Anything outside what these rules know is refused (`NotDifferentiable`): the compiler then keeps
the differences, and says so once.
"""
from __future__ import annotations

import ast
import inspect
import textwrap

from ..read.circuit import _is_number
from .ctranslate import _propagate, arrays_of, is_jacobian, returns_of  # noqa: F401  (is_jacobian: its names)

LN10 = 2.302585092994046
BUILTIN = {"min", "max", "abs", "float", "int", "range"}


class NotDifferentiable(Exception):
    """A construct the derivative rules do not cover (the differences are kept)."""


def _p(s: str) -> str:
    return f"({s})"


def _element(text: str) -> bool:
    """th[12], y[3]: an array read at a constant index."""
    head, _, rest = text.partition("[")
    return head.isidentifier() and rest.endswith("]") and rest[:-1].isdigit()


def _add(a: str | None, b: str | None) -> str | None:
    if a is None:
        return b
    if b is None:
        return a
    return f"{a} + {b}"


def _scale(c: str, t: str | None) -> str | None:
    if t is None:
        return None
    if t == "1.0":
        return _p(c)
    return f"{_p(c)} * {_p(t)}"


def _neg(t: str | None) -> str | None:
    return None if t is None else f"-{_p(t)}"


class Tangents:
    """The tangent of an expression: {key: text}, a missing key a zero. `read(name)` gives a
    name's tangents, `call(node)` those of a kernel call (kernels are called only as whole
    statements, so the generators hoist them first)."""

    def __init__(self, read, index_tangent=None, prefix="td__"):
        self.read, self.index_tangent = read, index_tangent or (lambda node: {})
        self.prefix, self.count, self.pending, self.bound = prefix, 0, [], {}

    def bind(self, text: str) -> str:
        """A primal subexpression the tangents read (once per column) as a local of its own, so
        that each column costs its own product and not the whole subexpression again."""
        bare = text[1:-1] if text.startswith("(") and text.endswith(")") else text
        if bare.isidentifier() or _is_number(bare) or _element(bare):
            return bare
        if text not in self.bound:
            self.count += 1
            self.bound[text] = f"{self.prefix}{self.count}"
            self.pending.append(f"{self.bound[text]} = {bare}")
        return self.bound[text]

    def flush(self) -> list[str]:
        """The locals bound since the last flush (written before the statement's tangents)."""
        out, self.pending, self.bound = self.pending, [], {}
        return out

    def __call__(self, e: ast.expr) -> dict:
        if isinstance(e, ast.Constant):
            return {}
        if isinstance(e, ast.Name):
            return self.read(e.id)
        if isinstance(e, ast.Subscript):
            return self.index_tangent(e)
        if isinstance(e, (ast.Compare, ast.BoolOp, ast.Attribute)):
            return {}
        if isinstance(e, ast.UnaryOp):
            d = self(e.operand)
            if isinstance(e.op, ast.USub):
                return {k: _neg(v) for k, v in d.items()}
            if isinstance(e.op, ast.UAdd):
                return d
            return {}
        if isinstance(e, ast.BinOp):
            return self.binop(e)
        if isinstance(e, ast.IfExp):
            a, b, test = self(e.body), self(e.orelse), ast.unparse(e.test)
            return {k: f"({a.get(k, '0.0')} if {test} else {b.get(k, '0.0')})" for k in {*a, *b}}
        if isinstance(e, ast.Call):
            return self.call(e)
        raise NotDifferentiable(f"a {type(e).__name__} expression")

    def binop(self, e: ast.BinOp) -> dict:
        a, b = self(e.left), self(e.right)
        keys = {*a, *b}
        if not keys:
            return {}
        if isinstance(e.op, ast.Add):
            return {k: _add(a.get(k), b.get(k)) for k in keys}
        if isinstance(e.op, ast.Sub):
            return {k: _add(a.get(k), _neg(b.get(k))) for k in keys}
        A = self.bind(_p(ast.unparse(e.left))) if b or isinstance(e.op, ast.Pow) else ""
        B = self.bind(_p(ast.unparse(e.right)))
        if isinstance(e.op, ast.Mult):
            return {k: _add(_scale(B, a.get(k)), _scale(A, b.get(k))) for k in keys}
        if isinstance(e.op, ast.Div):
            q = self.bind(_p(f"{A} / {B}")) if b else ""
            return {k: f"({_add(a.get(k), _neg(_scale(q, b.get(k))))}) / {B}" for k in keys}
        if isinstance(e.op, ast.Pow):
            # d(a^b) = b a^(b-1) da + a^b ln(a) db, taken as 0 where a <= 0 (a^b is then 0 or
            # outside the reals, and Python's 0.0 ** -1 raises where C gives inf)
            out = {}
            for k in keys:
                da = _scale(f"{B} * {A} ** ({B} - 1.0)", a.get(k))
                db = _scale(f"{A} ** {B} * math.log({A})", b.get(k))
                out[k] = f"({_add(da, db)} if {A} > 0.0 else 0.0)"
            return out
        raise NotDifferentiable(f"the operator {type(e.op).__name__}")

    def call(self, e: ast.Call) -> dict:
        f = e.func
        args = [ast.unparse(a) for a in e.args]
        if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id == "math":
            return self.math(f.attr, e, args)
        if not isinstance(f, ast.Name) or f.id not in BUILTIN:
            raise NotDifferentiable(f"a call of {ast.unparse(f)} inside an expression")
        if f.id == "int":
            return {}
        if f.id == "float":
            return self(e.args[0])
        if f.id == "abs":
            x = _p(args[0])
            return {k: f"({v} if {x} >= 0.0 else -{_p(v)})" for k, v in self(e.args[0]).items()}
        if f.id in ("min", "max") and len(e.args) >= 2:
            # Python's min(a, b): a unless b < a (max: unless b > a); more arguments fold left
            acc, d = args[0], self(e.args[0])
            for node, text in zip(e.args[1:], args[1:]):
                db = self(node)
                op = "<" if f.id == "min" else ">"
                cond = f"{self.bind(_p(text))} {op} {self.bind(_p(acc))}"
                d = {k: f"({db.get(k, '0.0')} if {cond} else {d.get(k, '0.0')})" for k in {*d, *db}}
                acc = f"{f.id}({acc}, {text})"
            return d
        raise NotDifferentiable(f"a call of {f.id}")

    def math(self, name: str, e: ast.Call, args: list[str]) -> dict:
        if name in ("floor", "ceil", "isfinite"):
            return {}
        if not any(self(a) for a in e.args):
            return {}
        value = self.bind(_p(ast.unparse(e)))
        args = [self.bind(_p(a)) for a in args]
        if name in ("atan2", "hypot", "pow"):
            a, b = self(e.args[0]), self(e.args[1])
            A, B = _p(args[0]), _p(args[1])
            keys = {*a, *b}
            if name == "atan2":        # atan2(y, x): (x dy - y dx) / (x² + y²)
                den = f"({A} * {A} + {B} * {B})"
                return {k: f"({_add(_scale(B, a.get(k)), _neg(_scale(A, b.get(k))))}) / {den}" for k in keys}
            if name == "hypot":
                return {k: f"(({_add(_scale(A, a.get(k)), _scale(B, b.get(k)))}) / {value} if {value} > 0.0 else 0.0)"
                        for k in keys}
            return self.binop(ast.BinOp(e.args[0], ast.Pow(), e.args[1]))
        if len(e.args) != 1:
            raise NotDifferentiable(f"math.{name} of {len(e.args)} arguments")
        x = _p(args[0])
        rule = {
            "sqrt": f"(0.5 / {value} if {value} > 0.0 else 0.0)",
            "exp": value,
            "log": f"1.0 / {x}",
            "log10": f"1.0 / ({x} * {LN10!r})",
            "tanh": f"(1.0 - {value} * {value})",
            "sinh": f"math.cosh({x})",
            "cosh": f"math.sinh({x})",
            "sin": f"math.cos({x})",
            "cos": f"-math.sin({x})",
            "tan": f"(1.0 + {value} * {value})",
            "asin": f"1.0 / math.sqrt(1.0 - {x} * {x})",
            "acos": f"-1.0 / math.sqrt(1.0 - {x} * {x})",
            "atan": f"1.0 / (1.0 + {x} * {x})",
            "fabs": f"(1.0 if {x} >= 0.0 else -1.0)",
        }.get(name)
        if rule is None:
            raise NotDifferentiable(f"math.{name}")
        return {k: _scale(rule, v) for k, v in self(e.args[0]).items()}


# --- lowering: kernel calls as whole statements -----------------------------------------------
class _Lower:
    """Rewrites a body so that every kernel call is the whole right side of an assignment (a
    derivative call returns a tuple, which the subset allows only there), AugAssign as Assign,
    and `a, b = x, y` through temporaries. A conditional whose branch calls a kernel becomes an
    if statement, so a branch not taken is still not evaluated."""

    def __init__(self, kernels: set[str], prefix: str):
        self.kernels, self.prefix, self.n = kernels, prefix, 0

    def tmp(self) -> str:
        self.n += 1
        return f"{self.prefix}{self.n}"

    def is_kernel_call(self, e) -> bool:
        return isinstance(e, ast.Call) and isinstance(e.func, ast.Name) and e.func.id in self.kernels

    def has_call(self, e) -> bool:
        return any(self.is_kernel_call(n) for n in ast.walk(e))

    def expr(self, e, pre: list) -> ast.expr:
        """e with its kernel calls replaced by temporaries assigned in `pre`."""
        if self.is_kernel_call(e):
            call = ast.Call(e.func, [self.expr(a, pre) for a in e.args], [])
            name = self.tmp()
            pre.append(ast.Assign([ast.Name(name, ast.Store())], call))
            return ast.Name(name, ast.Load())
        if isinstance(e, ast.IfExp) and (self.has_call(e.body) or self.has_call(e.orelse)):
            name = self.tmp()
            test = self.expr(e.test, pre)
            body, orelse = [], []
            b = self.expr(e.body, body)
            o = self.expr(e.orelse, orelse)
            body.append(ast.Assign([ast.Name(name, ast.Store())], b))
            orelse.append(ast.Assign([ast.Name(name, ast.Store())], o))
            pre.append(ast.If(test, body, orelse))
            return ast.Name(name, ast.Load())
        if isinstance(e, ast.BoolOp) and any(self.has_call(v) for v in e.values[1:]):
            raise NotDifferentiable("a kernel called in the right operand of and/or")
        for field, value in ast.iter_fields(e):
            if isinstance(value, ast.expr):
                setattr(e, field, self.expr(value, pre))
            elif isinstance(value, list):
                setattr(e, field, [self.expr(v, pre) if isinstance(v, ast.expr) else v for v in value])
        return e

    def run(self, stmts) -> list:
        out = self.block(stmts)
        ast.fix_missing_locations(ast.Module(out, []))   # the new nodes, for ast.unparse
        return out

    def block(self, stmts) -> list:
        out = []
        for s in stmts:
            out += self.stmt(s)
        return out

    def stmt(self, s) -> list:
        pre: list = []
        if isinstance(s, ast.AugAssign):
            s = ast.Assign([ast.Name(s.target.id, ast.Store())] if isinstance(s.target, ast.Name) else [s.target],
                           ast.BinOp(ast.Name(s.target.id, ast.Load()) if isinstance(s.target, ast.Name)
                                     else s.target, s.op, s.value))
        if isinstance(s, ast.Assign):
            if len(s.targets) != 1:
                raise NotDifferentiable("a chained assignment")
            target = s.targets[0]
            if isinstance(target, ast.Tuple) and isinstance(s.value, ast.Tuple):
                names = [self.tmp() for _ in target.elts]
                out = []
                for name, v in zip(names, s.value.elts):
                    out += self.stmt(ast.Assign([ast.Name(name, ast.Store())], v))
                for t, name in zip(target.elts, names):
                    out.append(ast.Assign([t], ast.Name(name, ast.Load())))
                return out
            if self.is_kernel_call(s.value):
                s.value.args = [self.expr(a, pre) for a in s.value.args]
            else:
                s.value = self.expr(s.value, pre)
            return pre + [s]
        if isinstance(s, ast.Return):
            if s.value is not None:
                s.value = self.expr(s.value, pre)
            return pre + [s]
        if isinstance(s, ast.If):
            s.test = self.expr(s.test, pre)
            s.body, s.orelse = self.block(s.body), self.block(s.orelse)
            return pre + [s]
        if isinstance(s, ast.While):
            if self.has_call(s.test):
                raise NotDifferentiable("a kernel called in a while loop's test")
            s.body = self.block(s.body)
            return [s]
        if isinstance(s, ast.For):
            s.body = self.block(s.body)
            return [s]
        if isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant):
            return []      # a docstring
        if isinstance(s, (ast.Pass, ast.Break, ast.Continue)):
            return [s]
        raise NotDifferentiable(f"a {type(s).__name__} statement")


def _reads(e) -> set[str]:
    return {n.id for n in ast.walk(e) if isinstance(n, ast.Name)}


def _targets(t) -> list[str]:
    if isinstance(t, ast.Name):
        return [t.id]
    if isinstance(t, ast.Tuple):
        return [x.id for x in t.elts if isinstance(x, ast.Name)]
    return []


# --- a kernel's forward mode ------------------------------------------------------------------
class KernelDerivatives:
    """The derivative functions of a set of kernels, made as the calls ask for them.

    `need(name, mask)` gives the name of k__d<mask> (making it, and what it calls, once) and its
    number of outputs; `source()` the Python text of all that were made."""

    def __init__(self, kernels):
        self.trees = {fn.__name__: ast.parse(textwrap.dedent(inspect.getsource(fn))).body[0] for fn in kernels}
        self.arrays = _propagate(list(self.trees.values()), {n: arrays_of(t) for n, t in self.trees.items()})
        self.arity = {n: returns_of(t) for n, t in self.trees.items()}
        self.made: dict[tuple, str] = {}
        self.texts: list[str] = []

    def params(self, name) -> list[str]:
        return [a.arg for a in self.trees[name].args.args]

    def need(self, name: str, mask: tuple[bool, ...]) -> str:
        key = (name, mask)
        if key not in self.made:
            self.made[key] = f"{name}__d{''.join('1' if m else '0' for m in mask)}"
            self.texts.append(self._make(name, mask, self.made[key]))
        return self.made[key]

    def source(self) -> str:
        return "\n\n".join("@jit\n" + t for t in self.texts)

    def linearised(self, call: ast.Call, tan):
        """For a call of kernel g: (g's derivative function, the positions of the arguments that
        carry a derivative, every argument's tangents), or None where none does."""
        g = call.func.id
        dargs = [tan(a) if p not in self.arrays[g] else {} for a, p in zip(call.args, self.params(g))]
        mask = tuple(bool(d) for d in dargs)
        if not any(mask):
            return None
        return self.need(g, mask), [i for i, on in enumerate(mask) if on], dargs

    def _make(self, name: str, mask, fname: str) -> str:
        tree = self.trees[name]
        params = self.params(name)
        active = [p for p, m in zip(params, mask) if m]
        m = len(active)
        body = _Lower(set(self.trees), "kd__").run(
            [s for s in ast.parse(textwrap.dedent(ast.unparse(tree))).body[0].body])
        live = self._activity(body, set(active))
        tan = Tangents(lambda v: {i: f"{v}__t{i}" for i in range(m)} if v in live else {})
        lines = [f"def {fname}({', '.join(params)}):",
                 f'    """{name} and its partial derivatives by {", ".join(active)} (forward.py)."""']
        for i, p in enumerate(active):
            lines += [f"    {p}__t{k} = {1.0 if k == i else 0.0}" for k in range(m)]
        lines += self._block(body, tan, live, m, 1)
        return "\n".join(lines) + "\n"

    @staticmethod
    def _activity(body, active: set[str]) -> set[str]:
        """The variables that can carry a derivative: assigned from one that does (a fixpoint over
        the whole body, so a loop's or a branch's order does not matter); loop counters never."""
        live = set(active)
        stmts = [s for s in ast.walk(ast.Module(body, [])) if isinstance(s, ast.Assign)]
        while True:
            before = len(live)
            for s in stmts:
                if _reads(s.value) & live:
                    live.update(_targets(s.targets[0]))
            if len(live) == before:
                return live

    def _block(self, stmts, tan, live, m, depth) -> list[str]:
        out = []
        for s in stmts:
            out += self._stmt(s, tan, live, m, depth)
        return out or ["    " * depth + "pass"]

    def _stmt(self, s, tan, live, m, depth) -> list[str]:
        pad = "    " * depth
        if isinstance(s, ast.Assign):
            target = s.targets[0]
            if isinstance(s.value, ast.Call) and isinstance(s.value.func, ast.Name) and s.value.func.id in self.trees:
                return [pad + x for x in self._call(s, tan, live, m)]
            if not isinstance(target, ast.Name):
                raise NotDifferentiable("an assignment to an array element in a kernel")
            out = []
            if target.id in live:
                d = tan(s.value)
                out = [pad + x for x in tan.flush()] + \
                    [f"{pad}{target.id}__t{i} = {d.get(i) or '0.0'}" for i in range(m)]
            return out + [f"{pad}{target.id} = {ast.unparse(s.value)}"]
        if isinstance(s, ast.Return):
            values = s.value.elts if isinstance(s.value, ast.Tuple) else [s.value]
            ds = [tan(v) for v in values]
            parts = [ast.unparse(v) for v in values] + [d.get(i) or "0.0" for d in ds for i in range(m)]
            return [pad + x for x in tan.flush()] + [f"{pad}return {', '.join(parts)}"]
        if isinstance(s, ast.If):
            out = [f"{pad}if {ast.unparse(s.test)}:"] + self._block(s.body, tan, live, m, depth + 1)
            if s.orelse:
                out += [f"{pad}else:"] + self._block(s.orelse, tan, live, m, depth + 1)
            return out
        if isinstance(s, ast.While):
            return [f"{pad}while {ast.unparse(s.test)}:"] + self._block(s.body, tan, live, m, depth + 1)
        if isinstance(s, ast.For):
            return [f"{pad}for {ast.unparse(s.target)} in {ast.unparse(s.iter)}:"] + \
                self._block(s.body, tan, live, m, depth + 1)
        return [pad + ast.unparse(s)]

    def _call(self, s, tan, live, m) -> list[str]:
        """outs = g(args): g's derivative function, then each out's tangent by the chain rule."""
        call, outs = s.value, _targets(s.targets[0])
        lin = self.linearised(call, tan) if set(outs) & live else None
        if lin is None:
            return [ast.unparse(s)]
        gname, used, dargs = lin
        vals = [f"kd__v{j}" for j in range(self.arity[call.func.id])]
        parts = [[f"kd__p{j}_{a}" for a in used] for j in range(len(vals))]
        lines = tan.flush() + [f"{', '.join(vals + [p for row in parts for p in row])} = {gname}({_args(call)})"]
        lines += [f"{out}__t{i} = {_chain(parts[j], used, dargs, i) or '0.0'}"
                  for j, out in enumerate(outs) for i in range(m)]
        lines.append(f"{', '.join(outs)} = {', '.join(vals)}" if len(outs) > 1 else f"{outs[0]} = {vals[0]}")
        return lines


# --- the rhs's Jacobian -----------------------------------------------------------------------
def jacobian_source(body_lines: list[str], n: int, kernels) -> str:
    """Python text of the derivative kernels and of `jac_exact(t, y, th, tab, jac, ft)`, from the
    rhs's straight-line body (the lines of `deriv`, comments and all). jac[i * n + j] = ∂dy[i]/∂y[j]
    and ft[i] = ∂dy[i]/∂t, written only where dy[i] depends on them (the rest stays as it was).
    Raises NotDifferentiable for anything the rules do not cover."""
    derivs = KernelDerivatives(kernels)
    body = _Lower(set(derivs.trees), "jd__").run(ast.parse("\n".join(line.strip() for line in body_lines)).body)
    keys: dict[str, dict] = {"t": {n: "1.0"}}

    def index(e):
        if isinstance(e.value, ast.Name) and e.value.id == "y":
            if not (isinstance(e.slice, ast.Constant) and isinstance(e.slice.value, int)):
                raise NotDifferentiable("a state read at an index that is not a constant")
            return {e.slice.value: "1.0"}
        return {}

    tan = Tangents(lambda v: keys.get(v, {}), index)
    out = _rhs_block(body, tan, keys, derivs, n)
    head = ["def jac_exact(t, y: np.ndarray, th: np.ndarray, tab: np.ndarray, jac: np.ndarray, ft: np.ndarray):",
            '    """The rhs\'s Jacobian and ∂f/∂t at (t, y), exact (forward.py): only the entries the',
            '    rhs depends on are written."""']
    return derivs.source() + "\n\n@jit\n" + "\n".join(head + ["    " + x for x in out] + ["    return 0.0"]) + "\n"


def _rhs_block(body, tan, keys, derivs, n, depth=0) -> list[str]:
    """The Jacobian lines of a block of the rhs; `keys` (a name's columns -> its tangents' names)
    is updated as the block assigns. A branch (a conditional that calls a kernel, lowered) gives
    each name it assigns the columns of either side, zero on the side that has none."""
    pad, out = "    " * depth, []
    for s in body:
        if isinstance(s, ast.If):
            sides, outer = [], tan.read
            for branch in (s.body, s.orelse):
                mine = dict(keys)
                tan.read = lambda v, mine=mine: mine.get(v, {})     # a branch reads what it assigned
                sides.append((_rhs_block(branch, tan, mine, derivs, n, depth + 1), mine))
            tan.read = outer
            merged = {}
            for _, mine in sides:
                for name, cols in mine.items():
                    if cols is not keys.get(name):
                        merged.setdefault(name, {}).update(cols)
            out.append(f"{pad}if {ast.unparse(s.test)}:")
            for k, (lines, mine) in enumerate(sides):
                if k == 1:
                    out.append(f"{pad}else:")
                # a side that leaves a name as it was keeps its tangents from before the branch
                fill = [f"{pad}    {v} = 0.0" for name, cols in merged.items() for c, v in sorted(cols.items())
                        if c not in (keys.get(name, {}) if mine.get(name) is keys.get(name) else mine[name])]
                out += (lines + fill) or [f"{pad}    pass"]
            keys.update(merged)
            continue
        if not isinstance(s, ast.Assign):
            raise NotDifferentiable(f"a {type(s).__name__} statement in the rhs")
        target = s.targets[0]
        if isinstance(s.value, ast.Call) and isinstance(s.value.func, ast.Name) and s.value.func.id in derivs.trees:
            out += [pad + x for x in _rhs_call(s, tan, keys, derivs)]
            continue
        d = {k: v for k, v in tan(s.value).items() if v is not None}
        out += [pad + x for x in tan.flush()]
        if isinstance(target, ast.Subscript) and isinstance(target.value, ast.Name) and target.value.id == "dy":
            i = target.slice.value
            out += [pad + (f"jac[{i * n + c}] = {v}" if c < n else f"ft[{i}] = {v}") for c, v in sorted(d.items())]
            continue
        if not isinstance(target, ast.Name):
            raise NotDifferentiable(f"an assignment to {ast.unparse(target)} in the rhs")
        names = {c: f"{target.id}__d{c}" for c in d}
        out += [f"{pad}{names[c]} = {v}" for c, v in sorted(d.items())]
        out.append(pad + ast.unparse(s))
        keys[target.id] = names
    return out


def _rhs_call(s, tan, keys, derivs) -> list[str]:
    """outs = g(args) in the rhs: g's derivative function, then each out's tangent by the chain
    rule, for the columns its arguments carry."""
    call, outs = s.value, _targets(s.targets[0])
    lin = derivs.linearised(call, tan)
    if lin is None:
        return [ast.unparse(s)]
    gname, used, dargs = lin
    parts = [[f"{o}__p{a}" for a in used] for o in outs]
    lines = tan.flush() + [f"{', '.join(outs + [p for row in parts for p in row])} = {gname}({_args(call)})"]
    cols = sorted({c for a in used for c in dargs[a]})
    for o, row in zip(outs, parts):
        keys[o] = {}
        for c in cols:
            acc = _chain(row, used, dargs, c)
            if acc is not None:
                keys[o][c] = f"{o}__d{c}"
                lines.append(f"{keys[o][c]} = {acc}")
    return lines


def _chain(partials: list[str], used: list[int], dargs: list[dict], key) -> str | None:
    """Σ ∂out/∂arg · (the arg's tangent at key) over the arguments that carry one (None: no term)."""
    acc = None
    for p, a in zip(partials, used):
        acc = _add(acc, _scale(p, dargs[a].get(key)))
    return acc


def _args(call: ast.Call) -> str:
    return ", ".join(map(ast.unparse, call.args))
