"""The two kinds of failure a user can meet: bad input, and a solver that gives up."""
from __future__ import annotations


class HydroError(Exception):
    """A user error: one line naming where it happened (file:line:col, key path). CLI exit code 2."""

    def __init__(self, message: str, where: str = "", path: str = ""):
        self.message, self.where, self.path = message, where, path
        super().__init__(str(self))

    def __str__(self) -> str:
        head = ": ".join(x for x in (self.where, self.path) if x)
        return f"{head}: {self.message}" if head else self.message


class SolverError(HydroError):
    """The integrator failed: says when, and which states blew up."""


class HydroWarning(UserWarning):
    """A result or an input that is legal but probably not what was meant: one line, with where."""

    def __init__(self, message: str, where: str = ""):
        self.message, self.where = message, where
        super().__init__(f"{where}: {message}" if where else message)
