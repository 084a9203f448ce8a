"""Expressions as records: what a component's `emit` builds its equations from.

Why: arithmetic written into f-strings is text no linter, test or translator reads until the
whole module is generated, and text pasted into text changes meaning silently ("a + b" put before
"* c"). An `Expr` holds a Python syntax tree: `e.th("volume") * (1.0 - 0.5 * on)` builds the tree
of exactly that, whatever the operands hold, and prints with the parentheses it needs. The
emitter's reads (e.th, e.p, e.state, ...) return Exprs; the generated module is printed from them
(ast.unparse), so every backend, the Jacobian's pattern (sparsity.py) and its exact values
(forward.py) read one record.

Operators: + - * / ** and unary minus, with Python numbers on either side. Functions: `fn.max`,
`fn.min`, `fn.abs`, `fn.math(name, x)` (math.sqrt, math.sin, ...), `fn.where(test, a, b)` (a
conditional) with tests from `fn.greater(a, b)` and `fn.less(a, b)`. Comparisons are functions,
not operators, so that an Expr is never taken for a bool.
"""
from __future__ import annotations

import ast


class Expr:
    """One expression of the generated code (a syntax tree)."""

    __slots__ = ("node",)

    def __init__(self, node: ast.expr):
        self.node = node

    # --- making one -------------------------------------------------------------------------
    @staticmethod
    def name(identifier: str) -> Expr:
        return Expr(ast.Name(identifier, ast.Load()))

    @staticmethod
    def item(array: str, index: int) -> Expr:
        """array[index]: a theta, state or record read at a constant index."""
        return Expr(ast.Subscript(ast.Name(array, ast.Load()), ast.Constant(int(index)), ast.Load()))

    @staticmethod
    def text(source: str) -> Expr:
        """Code written as text elsewhere in the compiler (parsed, so it is an operand as a whole)."""
        return Expr(ast.parse(source.strip(), mode="eval").body)

    def __str__(self) -> str:
        return ast.unparse(ast.fix_missing_locations(self.node))

    def __repr__(self) -> str:
        return f"Expr({self})"

    # --- arithmetic -------------------------------------------------------------------------
    def _bin(self, op, other, reflected=False) -> Expr:
        a, b = (node_of(other), self.node) if reflected else (self.node, node_of(other))
        return Expr(ast.BinOp(a, op, b))

    def __add__(self, other):
        return self._bin(ast.Add(), other)

    def __radd__(self, other):
        return self._bin(ast.Add(), other, True)

    def __sub__(self, other):
        return self._bin(ast.Sub(), other)

    def __rsub__(self, other):
        return self._bin(ast.Sub(), other, True)

    def __mul__(self, other):
        return self._bin(ast.Mult(), other)

    def __rmul__(self, other):
        return self._bin(ast.Mult(), other, True)

    def __truediv__(self, other):
        return self._bin(ast.Div(), other)

    def __rtruediv__(self, other):
        return self._bin(ast.Div(), other, True)

    def __pow__(self, other):
        return self._bin(ast.Pow(), other)

    def __neg__(self):
        return Expr(ast.UnaryOp(ast.USub(), self.node))

    def __bool__(self):
        return True     # an expression is there; what it evaluates to is the generated code's


def node_of(x) -> ast.expr:
    """An operand's tree: an Expr's own, a Python number as a constant, text parsed."""
    if isinstance(x, Expr):
        return x.node
    if isinstance(x, bool):
        raise TypeError("a bool is not an operand of the generated code (use fn.where)")
    if isinstance(x, (int, float)):
        return ast.Constant(x) if x >= 0 else ast.UnaryOp(ast.USub(), ast.Constant(-x))
    if isinstance(x, str):
        return Expr.text(x).node
    raise TypeError(f"not an operand of the generated code: {x!r}")


def expr(x) -> Expr:
    return x if isinstance(x, Expr) else Expr(node_of(x))


class fn:   # a namespace, read as fn.max(...)
    """The functions an emit may call in an expression (kernels are called with e.call)."""

    @staticmethod
    def _call(name: str, *args) -> Expr:
        return Expr(ast.Call(ast.Name(name, ast.Load()), [node_of(a) for a in args], []))

    @staticmethod
    def max(*args) -> Expr:
        return fn._call("max", *args)

    @staticmethod
    def min(*args) -> Expr:
        return fn._call("min", *args)

    @staticmethod
    def abs(x) -> Expr:
        return fn._call("abs", x)

    @staticmethod
    def math(name: str, *args) -> Expr:
        f = ast.Attribute(ast.Name("math", ast.Load()), name, ast.Load())
        return Expr(ast.Call(f, [node_of(a) for a in args], []))

    @staticmethod
    def kernel(name: str, *args) -> Expr:
        """A kernel's value inside an expression (its caller declares it: e.use)."""
        return fn._call(name, *args)

    @staticmethod
    def greater(a, b) -> Expr:
        return Expr(ast.Compare(node_of(a), [ast.Gt()], [node_of(b)]))

    @staticmethod
    def less(a, b) -> Expr:
        return Expr(ast.Compare(node_of(a), [ast.Lt()], [node_of(b)]))

    @staticmethod
    def where(test: Expr, a, b) -> Expr:
        """a if test else b."""
        return Expr(ast.IfExp(node_of(test), node_of(a), node_of(b)))

    @staticmethod
    def total(terms) -> Expr:
        """t0 + t1 + ...: a sum in the order given (0.0 if there are none)."""
        out = None
        for t in terms:
            out = expr(t) if out is None else out + t
        return out if out is not None else expr(0.0)
