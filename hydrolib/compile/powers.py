"""The energy audit's records (analyses/energy.py reads them): per component and port, the power it
draws from the net there, and per net with a volume the power its oil stores."""
from __future__ import annotations

from ..component import HYDRAULIC, MOTION_DOMAINS


def power_records(e) -> None:
    """Per component and port, the power it draws from the net there (−what it delivers), the
    power an owner of a pressure or a motion takes from the others, and per net with a volume
    the power its oil stores: records only (the integrator never reads them), and they sum to
    zero at every instant."""
    lay, owned = e.layout, {}
    for net in e.nets.values():
        if net.owner is not None and net.domain in (HYDRAULIC, *MOTION_DOMAINS):
            port = next(p for c, p in net.ports if c == net.owner)
            others = [x for (c, pt), xs in e.delivered.items() if c != net.owner
                      and e.port_net.get((c, pt)) is net for x in xs]
            owned[(net.owner, port)] = others
    ports = dict.fromkeys([*e.delivered, *owned])
    for comp, port in ports:
        if owned.get((comp, port)) is not None:     # what the others give it (its own forces are internal)
            expr = " + ".join(owned[(comp, port)]) or "0.0"
        else:
            expr = f"-({' + '.join(e.delivered[(comp, port)])})"
        k = lay.add_record(f"{comp}.power_{port}", "power")
        e.lines.append(f"rec[{k}] = {expr}")
    for net in e.nets.values():
        if net.domain == HYDRAULIC and net.owner is None and e.flows.get(net.name):
            k = lay.add_record(f"{net.name}.stored_power", "power")
            e.lines.append(f"rec[{k}] = p_{e.ids[net.name]} * ({' + '.join(e.flows[net.name])})")
