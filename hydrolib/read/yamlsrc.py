"""YAML loaded safely, with the file:line:col of every key and value kept beside the data.

Only plain data is built (SafeLoader's scalar rules, no Python objects); duplicate keys are errors.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..errors import HydroError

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
    """a.b.c; a key with control characters or spaces shown quoted (it must not break the line)."""
    return ".".join(str(p) if str(p).isprintable() and " " not in str(p) else repr(str(p)) for p in path)


MAX_BYTES = 2_000_000   # a circuit is a page or two of text; more is not a circuit file
MAX_DEPTH = 32          # sections nest 4-6 deep; deeper is a mistake (or an attack on the parser)
STANDARD = {"tag:yaml.org,2002:map", "tag:yaml.org,2002:seq", "tag:yaml.org,2002:str", "tag:yaml.org,2002:int",
            "tag:yaml.org,2002:float", "tag:yaml.org,2002:bool", "tag:yaml.org,2002:null"}


def load(path: str | Path) -> Source:
    path = Path(path)
    try:
        if path.is_dir():
            raise HydroError("is a folder, not a circuit file", str(path))
        raw = path.read_bytes()
    except OSError as exc:
        raise HydroError(f"cannot read the circuit file ({exc.strerror})", str(path)) from None
    return loads(decode(raw, str(path)), str(path))


def decode(raw: bytes, filename: str, limit: int | None = MAX_BYTES) -> str:
    """UTF-8 text, with or without a byte-order mark; anything else is named, with where. `limit`:
    the most bytes a circuit file may have (None: a data file, whose caller sets its own)."""
    if limit is not None and len(raw) > limit:
        raise HydroError(f"is {len(raw) / 1e6:.1f} MB; a circuit file is text of at most {limit / 1e6:g} MB",
                         filename)
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise HydroError("is UTF-16 text; save it as UTF-8", filename)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise HydroError(f"is not UTF-8 text (byte 0x{raw[exc.start]:02x}); save it as UTF-8",
                         f"{filename}:{line}") from None
    if "\x00" in text:
        raise HydroError("contains a NUL byte: not a text file", f"{filename}:{text[:text.index(chr(0))].count(chr(10)) + 1}")
    return text


# libyaml's parser where PyYAML has it (5x faster; a tenth of a second on the crane); a file it
# refuses is read again by the pure-Python parser, whose messages and marks the errors quote
FAST = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _screen(text: str, filename: str) -> None:
    """Refuse, before building anything, what safe loading would still expand or recurse on:
    anchors and aliases (a self-reference recurses, an alias bomb grows to gigabytes), merge keys,
    and nesting deeper than MAX_DEPTH. The parser's events come one by one, without recursion."""
    try:
        _scan(text, filename, FAST)
    except yaml.YAMLError:
        _scan(text, filename, yaml.SafeLoader)


def _scan(text: str, filename: str, loader) -> None:
    depth = 0
    try:
        for ev in yaml.parse(text, Loader=loader):
            where = f"{filename}:{ev.start_mark.line + 1}:{ev.start_mark.column + 1}"
            if isinstance(ev, yaml.AliasEvent) or getattr(ev, "anchor", None):
                raise HydroError("YAML anchors and aliases (&name, *name, <<: *name) are not supported: "
                                 "write the values out", where)
            if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    raise HydroError(f"nested more than {MAX_DEPTH} levels deep", where)
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
            elif isinstance(ev, yaml.ScalarEvent) and ev.value == "<<" and ev.style is None:
                raise HydroError("YAML merge keys (<<) are not supported: write the values out", where)
    except yaml.MarkedYAMLError as exc:
        if loader is not yaml.SafeLoader:
            raise
        raise _syntax(exc, filename) from None


def _syntax(exc, filename) -> HydroError:
    mark = exc.problem_mark or exc.context_mark
    where = f"{filename}:{mark.line + 1}:{mark.column + 1}" if mark else filename
    return HydroError(f"YAML syntax error: {exc.problem or exc.context}", where)


def loads(text: str, filename: str = "<string>") -> Source:
    _screen(text, filename)
    try:
        try:
            root = yaml.compose(text, Loader=FAST)
        except yaml.YAMLError:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        raise _syntax(exc, filename) from None
    positions: dict[Path_, tuple[int, int]] = {}
    if root is None:
        raise HydroError("the file is empty", filename)
    data = _build(root, (), positions, yaml.SafeLoader(""), filename)
    return Source(data, positions, filename)


def _build(node, path, positions, loader, filename):
    positions[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if node.tag not in STANDARD:   # !!python/object, !!binary, custom tags: plain data only
        raise HydroError(f"YAML tag '{node.tag}' is not allowed: a circuit holds plain data only",
                         _at(filename, node), ".".join(map(str, path)))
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
    try:
        value = loader.construct_object(node)
    except (yaml.YAMLError, ValueError, TypeError) as exc:    # e.g. !!int abc
        raise HydroError(f"cannot read {node.value!r} as {node.tag.split(':')[-1]}: "
                         f"{getattr(exc, 'problem', None) or exc}", _at(filename, node),
                         ".".join(map(str, path))) from None
    if isinstance(value, float) and value != value:
        raise HydroError("'.nan' is not a value: give a number", _at(filename, node), ".".join(map(str, path)))
    return value


def _at(filename, node) -> str:
    return f"{filename}:{node.start_mark.line + 1}:{node.start_mark.column + 1}"
