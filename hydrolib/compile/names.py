"""The generated code read by name: every y[i], th[i], dy[i], rec[i] a line touches, named in a
comment on that line (`th[66] cbv.pilot_ratio`)."""
from __future__ import annotations

import re

from .model import Layout


INDEX = re.compile(r"\b(th|y|dy|rec)\[(\d+)\]")


def index_names(layout: Layout) -> dict[str, list[str]]:
    return {"th": layout.theta_names, "y": layout.states, "dy": [f"d/dt {s}" for s in layout.states],
            "rec": layout.records}


def annotate(line: str, names: dict[str, list[str]]) -> str:
    """The line with a trailing comment naming every index it reads or writes (th[66] cbv.pilot_ratio)."""
    found = dict.fromkeys(f"{v}[{i}] {names[v][int(i)]}" for v, i in INDEX.findall(line)
                          if int(i) < len(names[v]))
    return f"{line}  # {', '.join(found)}" if found and not line.lstrip().startswith("#") else line
