"""The kernels' language, as a contract every backend keeps: the Python constructs whose meaning in C
differs from Python's are refused where a kernel is registered, with its name and line, so no
translation can change what a kernel means.

Refused, each with the reason:
- `a % b`: Python's result takes the divisor's sign, C's fmod the dividend's ((-1) % 3 is 2.0, fmod -1.0);
- `a // b`: Python floors the exact quotient, C's floor(a / b) the rounded one;
- `and` / `or` as a value: Python gives one of the operands (0.5 or 2.0 is 0.5), C gives 0 or 1;
  as the test of an `if`, a `while` or a conditional expression both mean the same and are kept;
- a chained comparison (`a < b < c`): kept out so a reader never has to ask; write two joined by `and`.
"""
from __future__ import annotations

import ast
import inspect
import textwrap

from .errors import HydroError


class KernelRefused(HydroError):
    pass


# why each construct is refused (the C translator says the same: compile/ctranslate.py)
MOD = "a % b (Python's takes the divisor's sign, C's fmod the dividend's)"
FLOOR_DIV = "a // b (Python floors the exact quotient, C the rounded one); write math.floor(a / b)"
BOOL_VALUE = ("`and`/`or` as a value (Python gives an operand, C 0 or 1); use it only as a test: "
              "x = 1.0 if a or b else 0.0")
CHAINED = "a chained comparison; write two joined by `and`"


def _tests(tree) -> set[int]:
    """ids of the `and`/`or` nodes that stand as a truth test (an if, a while, a conditional's test),
    directly or inside `not` and other `and`/`or`."""
    out, todo = set(), [n.test for n in ast.walk(tree) if isinstance(n, (ast.If, ast.While, ast.IfExp))]
    while todo:
        n = todo.pop()
        if isinstance(n, ast.BoolOp):
            out.add(id(n))
            todo += n.values
        elif isinstance(n, ast.UnaryOp) and isinstance(n.op, ast.Not):
            todo.append(n.operand)
    return out


def violations(tree) -> list[tuple[int, str]]:
    """(line, why) of every construct in a kernel's syntax tree whose C meaning differs."""
    out, tests = [], _tests(tree)
    for n in ast.walk(tree):
        if isinstance(n, ast.BinOp) and isinstance(n.op, ast.Mod):
            out.append((n.lineno, MOD))
        elif isinstance(n, ast.BinOp) and isinstance(n.op, ast.FloorDiv):
            out.append((n.lineno, FLOOR_DIV))
        elif isinstance(n, ast.BoolOp) and id(n) not in tests:
            out.append((n.lineno, BOOL_VALUE))
        elif isinstance(n, ast.Compare) and len(n.ops) > 1:
            out.append((n.lineno, CHAINED))
    return out


def check(fn) -> None:
    """Refuse a kernel that holds a construct whose C meaning differs (its name, file and line)."""
    lines, first = inspect.getsourcelines(fn)
    found = violations(ast.parse(textwrap.dedent("".join(lines))))
    if found:
        line, why = found[0]
        path = inspect.getsourcefile(fn)
        raise KernelRefused(f"kernel '{fn.__name__}' ({path}:{first + line - 1}): {why}")
