"""YAML loaded safely, with the file:line:col of every key and value kept beside the data.

Only plain data is built (SafeLoader's scalar rules, no Python objects); duplicate keys are errors.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import HydroError

Path_ = tuple  # a key path such as ("components", "cbv", "pilot_ratio")


class Source:
    """Loaded YAML data plus the position of every path in it."""

    def __init__(self, data: Any, positions: dict[Path_, tuple[int, int]], filename: str):
        self.data, self.positions, self.filename = data, positions, filename

    def where(self, path: Path_) -> str:
        """`file:line:col` of the deepest known prefix of `path`."""
        for k in range(len(path), -1, -1):
            if tuple(path[:k]) in self.positions:
                line, col = self.positions[tuple(path[:k])]
                return f"{self.filename}:{line}:{col}"
        return self.filename

    def error(self, path: Path_, message: str) -> HydroError:
        return HydroError(message, self.where(path), dotted(path))


def dotted(path: Path_) -> str:
    return ".".join(str(p) for p in path)


def load(path: str | Path) -> Source:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise HydroError(f"cannot read the circuit file ({exc.strerror})", str(path)) from None
    return loads(text, str(path))


def loads(text: str, filename: str = "<string>") -> Source:
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{filename}:{mark.line + 1}:{mark.column + 1}" if mark else filename
        raise HydroError(f"YAML syntax error: {exc.problem or exc.context}", where) from None
    positions: dict[Path_, tuple[int, int]] = {}
    if root is None:
        raise HydroError("the file is empty", filename)
    data = _build(root, (), positions, yaml.SafeLoader(""), filename)
    return Source(data, positions, filename)


def _build(node, path, positions, loader, filename):
    positions[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for knode, vnode in node.value:
            key = loader.construct_object(knode)
            if not isinstance(key, (str, int, float)):
                raise HydroError("a key must be a plain name", _at(filename, knode), ".".join(map(str, path)))
            key = str(key)
            if key in out:
                raise HydroError(f"duplicate key '{key}'", _at(filename, knode), ".".join(map(str, path + (key,))))
            out[key] = _build(vnode, path + (key,), positions, loader, filename)
            positions[path + (key,)] = (knode.start_mark.line + 1, knode.start_mark.column + 1)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(v, path + (i,), positions, loader, filename) for i, v in enumerate(node.value)]
    return loader.construct_object(node)


def _at(filename, node) -> str:
    return f"{filename}:{node.start_mark.line + 1}:{node.start_mark.column + 1}"
