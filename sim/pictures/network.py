"""A behavior network with its link types (seed 002, section 3 and fig. 6).

One box per behavior (its type and target, ``*`` when the teacher marked it salient, and the
interval it was active in the demonstration), one arrow per link from the precondition's
behavior to the one it conditions, coloured and styled by the link's type; a legend names the
three types: a *permanent* precondition must hold all the while the behavior runs, an
*enabling* one only when it starts, an *ordering* one says the first behavior's effect must
have been achieved at some time before (seed 002, section 3.2).

Two readings keep a learned network legible. The *Init* behavior, which every other behavior
precedes (seed 002, fig. 5), is drawn alone with that said in its box, not with an arrow from
each behavior. An ordering link that a chain of other links already implies (A before B, B
before C: A before C) is left out of the drawing, and the legend says how many were; the stored
network keeps them all (``GET /activities/{label}`` lists every link).
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx

from kb.structures import BehaviorNetwork
from sim.pictures import digraph, render_dot, text, write_picture

LINKS = {  # type -> (colour, style, what it means)
    "permanent": ("#c92a2a", "bold", "must hold while the behavior runs"),
    "enabling": ("#2b8a3e", "solid", "must hold when it starts"),
    "ordering": ("#1c5d99", "dashed", "achieved some time before"),
}


def implied_orderings(network: BehaviorNetwork) -> set[tuple[str, str]]:
    """The ordering links a path of other links (of any type) already implies."""
    init = {n.id for n in network.nodes if n.behavior == "Init"}
    g = nx.DiGraph()
    g.add_edges_from((lk.source, lk.target) for lk in network.links if lk.target not in init)
    implied = set()
    for lk in network.links:
        if lk.type != "ordering" or lk.target in init or (lk.source, lk.target) in implied:
            continue
        g.remove_edge(lk.source, lk.target)
        if nx.has_path(g, lk.source, lk.target):
            implied.add((lk.source, lk.target))
        else:
            g.add_edge(lk.source, lk.target)
    return implied


def network_dot(network: BehaviorNetwork):
    """The Graphviz graph of ``network``, with a legend of the link types."""
    g = digraph(network.label, label=f"behavior network \u201c{network.label}\u201d",
                labelloc="t", labeljust="l")
    for n in network.nodes:
        start, end = n.interval
        label = f"{n.behavior}{' *' if n.salient else ''}"
        if n.id in {lk.target for lk in network.links} and n.behavior == "Init":
            label += "\n(every behavior precedes it)"
        if "angle" in n.params or "distance" in n.params:
            label += f"\n{n.params.get('angle', 0):.0f}\u00b0, {n.params.get('distance', 0):.2f} m"
        if end > start:
            label += f"\n{start:.1f}\u2013{end:.1f} s"
        g.node(n.id, text(label, 30), id=f"b-{n.id}", **{"class": "behavior"},
               fillcolor="#fff4e0" if n.salient else "#e8f0f8")
    init = {n.id for n in network.nodes if n.behavior == "Init"}
    implied = implied_orderings(network)
    for lk in network.links:
        colour, style, _ = LINKS.get(lk.type, ("#555555", "solid", ""))
        if lk.target in init or (lk.source, lk.target) in implied:
            continue
        g.edge(lk.source, lk.target, color=colour, style=style, penwidth="1.6",
               **{"class": f"link {lk.type}"})
    with g.subgraph(name="cluster_legend") as leg:
        leg.attr(label="link types" + (f" ({len(implied)} implied ordering links not drawn)"
                                       if implied else ""),
                 fontsize="9", color="#cccccc", style="rounded")
        for i, (kind, (colour, style, meaning)) in enumerate(LINKS.items()):
            a, b = f"legend_{i}a", f"legend_{i}b"
            leg.node(a, "", shape="point", width="0.05", color="#ffffff")
            leg.node(b, "", shape="point", width="0.05", color="#ffffff")
            leg.edge(a, b, label=kind, tooltip=meaning, color=colour, style=style,
                     fontcolor=colour, penwidth="1.6", **{"class": "legend"})
    return g


def network_bytes(network: BehaviorNetwork, fmt: str = "svg") -> bytes:
    """``network`` drawn as SVG or PNG bytes."""
    return render_dot(network_dot(network), fmt)


def network_picture(network: BehaviorNetwork, path: str | Path) -> Path:
    """Write the picture of ``network`` to ``path`` (``.svg`` or ``.png``); returns the path."""
    return write_picture(path, lambda fmt: network_bytes(network, fmt))
