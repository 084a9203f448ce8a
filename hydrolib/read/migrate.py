"""`hydro migrate FILE`: a circuit written for an older release rewritten into today's format,
exactly (the same physics, the same numbers), keeping its comments and layout (ruamel.yaml's
round trip). Each retired form has one rule here; the file then says the format it is in
(`format: 2`), which a newer format refuses to guess at.

Format 1 → 2, the retired `directional_valve` (the paper's DCV, u > 0 fed its port B):
- `type: valve_4_3` with `compensator: inlet`, and its old default bandwidth (30 rad/s) written
  out where the file left it to the default (valve_4_3's is 50 rad/s);
- ISO ports (u > 0 feeds A): A and B exchanged in the connections, the edges PA↔PB and AT↔BT, the
  edge terms' names (gain_pa↔gain_pb, ...), and `flow_coefficient_bt` is now `flow_coefficient_at`
  (the same return edge, named from its ISO port), wherever the file names them;
- a datasheet point `rated_flow` was taken at the compensator's p_0: `rated_pressure_drop` says so.
"""
from __future__ import annotations

import io
import re
from pathlib import Path

FORMAT = 2                 # the circuit format this release reads and writes
OLD_BANDWIDTH = "30 rad/s"  # directional_valve's default (valve_4_3's is 50 rad/s)
SWAP = {"A": "B", "B": "A"}
EDGE_SWAP = {"PA": "PB", "PB": "PA", "AT": "BT", "BT": "AT"}


def _rt():
    from ruamel.yaml import YAML
    rt = YAML()
    rt.preserve_quotes = True
    rt.width = 4096
    return rt


def _rename(mapping, old: str, new: str) -> None:
    """Rename a key in place, keeping its position, value and comment."""
    keys = list(mapping.keys())
    if old not in keys:
        return
    pos = keys.index(old)
    value = mapping.pop(old)
    comment = mapping.ca.items.pop(old, None)
    mapping.insert(pos, new, value)
    if comment is not None:
        mapping.ca.items[new] = comment


def _swap_keys(mapping, pairs: dict[str, str]) -> None:
    """Exchange keys pairwise (PA↔PB) in place, each keeping its position and comment."""
    temp = {k: f"__swap_{k}" for k in pairs if k in mapping}
    for k, t in temp.items():
        _rename(mapping, k, t)
    for k, t in temp.items():
        _rename(mapping, t, pairs[k])


def _edge_term(name: str) -> str:
    """gain_pa -> gain_pb: an edge term's name with its edge exchanged."""
    head, _, edge = name.rpartition("_")
    return f"{head}_{EDGE_SWAP[edge.upper()].lower()}" if edge.upper() in EDGE_SWAP else name


def _retired_valves(data) -> list[str]:
    comps = data.get("components") or {}
    return [n for n, b in comps.items() if isinstance(b, dict) and b.get("type") == "directional_valve"]


def _valve(body, changes, name) -> None:
    body["type"] = "valve_4_3"
    keys = list(body.keys())
    body.insert(keys.index("type") + 1, "compensator", "inlet")
    changes.append(f"{name}: directional_valve -> valve_4_3 with compensator: inlet")
    if "bandwidth" not in body:
        body.insert(keys.index("type") + 2, "bandwidth", OLD_BANDWIDTH)
        changes.append(f"{name}: bandwidth {OLD_BANDWIDTH} written out (the old default; valve_4_3's is 50 rad/s)")
    if "flow_coefficient_bt" in body:
        _rename(body, "flow_coefficient_bt", "flow_coefficient_at")
        changes.append(f"{name}: flow_coefficient_bt -> flow_coefficient_at (the same return edge, ISO's A→T)")
    if "rated_flow" in body and "rated_pressure_drop" not in body:
        keys = list(body.keys())
        body.insert(keys.index("rated_flow") + 1, "rated_pressure_drop", body.get("compensator_pressure", "7 bar"))
        changes.append(f"{name}: rated_pressure_drop = its compensator pressure (where the old valve took rated_flow)")
    if isinstance(body.get("edges"), dict):
        _swap_keys(body["edges"], EDGE_SWAP)
        changes.append(f"{name}: edges PA↔PB, AT↔BT (ISO: u > 0 opens P→A)")
    terms = (body.get("effects") or {}).get("edge_terms") if isinstance(body.get("effects"), dict) else None
    if isinstance(terms, dict):
        for k in list(terms):
            _rename(terms, k, f"__swap_{k}")
        for k in list(terms):
            _rename(terms, k, _edge_term(k[len("__swap_"):]))
        changes.append(f"{name}: edge_terms' edges exchanged")


def _names_in_text(text: str, valves: list[str]) -> str:
    """A qualified name in another section (calibration.fit, robustness, outputs): the renamed
    parameters and the exchanged edges of a migrated valve."""
    for v in valves:
        text = re.sub(rf"\b{v}\.flow_coefficient_bt\b", f"{v}.flow_coefficient_at", text)
        text = re.sub(rf"\b{v}\.edge_terms\.(\w+)\b", lambda m, v=v: f"{v}.edge_terms.{_edge_term(m.group(1))}", text)
        text = re.sub(rf"\b{v}\.flow_(pa|pb|at|bt)\b", lambda m, v=v: f"{v}.flow_{EDGE_SWAP[m.group(1).upper()].lower()}", text)
    return text


def _walk(node, valves, changes, path=()):
    """Every other section's keys and strings that name a migrated valve's parameters."""
    if hasattr(node, "keys"):
        for k in list(node.keys()):
            new = _names_in_text(k, valves) if isinstance(k, str) else k
            if new != k:
                _rename(node, k, new)
                changes.append(f"{'.'.join(path)}: {k} -> {new}")
            _walk(node[new], valves, changes, path + (str(new),))
    elif isinstance(node, list):
        for i, x in enumerate(node):
            if isinstance(x, str) and _names_in_text(x, valves) != x:
                node[i] = _names_in_text(x, valves)
                changes.append(f"{'.'.join(path)}: {x} -> {node[i]}")
            else:
                _walk(x, valves, changes, path + (str(i),))
    elif isinstance(node, str):
        pass


def migrate_text(text: str) -> tuple[str, list[str]]:
    """(today's text, the changes made, one line each); the text unchanged (and no changes) where the
    file is already in today's format."""
    rt = _rt()
    data = rt.load(text)
    if not hasattr(data, "keys"):
        return text, []
    changes: list[str] = []
    valves = _retired_valves(data)
    for name in valves:
        _valve(data["components"][name], changes, name)
    for net, ports in (data.get("connections") or {}).items():
        if isinstance(ports, list):
            for i, ref in enumerate(ports):
                comp, _, port = str(ref).partition(".")
                if comp in valves and port in SWAP:
                    ports[i] = f"{comp}.{SWAP[port]}"
                    changes.append(f"connections.{net}: {ref} -> {ports[i]}")
    for key in [k for k in data.keys() if k not in ("components", "connections")]:
        _walk(data[key], valves, changes, (str(key),))
    if data.get("format") != FORMAT and (changes or "format" not in data):
        keys = list(data.keys())
        data.insert(keys.index("name") + 1 if "name" in keys else 0, "format", FORMAT)
        changes.append(f"format: {FORMAT} (the format this file is now written in)")
    if not changes:
        return text, []
    buf = io.StringIO()
    rt.dump(data, buf)
    return buf.getvalue(), changes


def migrate_file(path: Path, out: Path | None = None) -> tuple[Path, list[str], Path | None]:
    """Migrate a circuit file: to `out`, or in place with the original kept beside it as
    FILE.format1.yaml (nothing is lost). Returns (written file, changes, kept original or None)."""
    text = path.read_text(encoding="utf-8-sig")
    new, changes = migrate_text(text)
    if not changes:
        return path, [], None
    target, kept = out or path, None
    if out is None:
        kept = path.with_name(f"{path.stem}.format1{path.suffix}")
        kept.write_text(text, encoding="utf-8")
    tmp = target.with_name(target.name + ".tmp")
    tmp.write_text(new, encoding="utf-8")
    tmp.replace(target)
    return target, changes, kept
