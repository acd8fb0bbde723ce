"""Shapes benchmark (issue 12 item 9): what checking stored structures against their SHACL shapes
costs, and what it adds to the paths that use it.

Measured (medians over ``--repeat`` runs):

* ``violations``: :func:`kb.validation.violations` on each seed structure as ``kb.codec`` encodes
  it, and on a task of ``--items`` items (how it grows with size); pure, no KB;
* ``check_kb``: ``taskkb validate``'s work on a KB holding every seed structure (reading each
  structure's triples through ``kb.sparql`` included);
* ``GET path``: :func:`kb.validation.load` (``kb.load`` plus the ``from_dict`` round trip the
  service does before answering) against ``kb.load`` alone, on a sound structure;
* ``update guard``: :func:`kb.validation.refuse_breaking_update` (the dry run and the check
  ``POST /sparql`` does before an update) for an update outside every structure and for one
  that edits an item's text, against running the update itself.

Run: ``python benchmarks/bench_validation.py [--repeat 5] [--items 200]``; prints a table and
writes ``benchmarks/results/validation.json``. ``--quick``: one repeat, 50 items.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from rdflib import Graph  # noqa: E402

from results_io import machine, median_of, write_results  # noqa: E402
from kb import KnowledgeBase, codec, examples, validation  # noqa: E402
from kb.structures import Task, TaskItem  # noqa: E402
from ontology import TBOX_PATH  # noqa: E402
from ontology.vocab import NAMESPACE  # noqa: E402


def long_task(n: int) -> Task:
    return Task(f"long task {n}", [TaskItem(str(k), activity="say", params={"text": str(k)},
                                            on_success=str(k + 1) if k + 1 < n else None)
                                   for k in range(n)], first="0")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--items", type=int, default=200)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    if args.quick:
        args.repeat, args.items = 1, 50
    tbox = Graph().parse(TBOX_PATH, format="xml")
    rows: list[tuple[str, float, float | None]] = []  # (what, ms, baseline ms)

    validation.violations(Graph(), tbox)  # pyshacl's imports, the shapes parsed
    cases = {**{k: f for k, f in examples.ALL.items()},
             f"task of {args.items} items": lambda: long_task(args.items)}
    for name, make in cases.items():
        _root, triples = codec.encode(make(), lambda c: NAMESPACE + c)
        g = validation.triples_graph(triples)
        t, _ = median_of(lambda: validation.violations(g, tbox), args.repeat)
        rows.append((f"violations: {name} ({len(g)} triples)", t * 1e3, None))

    with KnowledgeBase.open() as kb:
        for make in examples.ALL.values():
            kb.save(make())
        t, _ = median_of(lambda: validation.check_kb(kb), max(1, args.repeat // 2))
        rows.append((f"check_kb: {len(examples.ALL)} seed structures", t * 1e3, None))
        t, _ = median_of(lambda: validation.load(kb, "patrol the lab"), args.repeat)
        base, _ = median_of(lambda: kb.load("patrol the lab"), args.repeat)
        rows.append(("GET path: validation.load (vs kb.load)", t * 1e3, base * 1e3))
        item = codec.root_iri("task", "sound the alert") + "/item/2"
        outside = "INSERT DATA { kb:paul a tk:Person }"
        edit = (f"DELETE {{ <{item}> tk:text ?t }} INSERT {{ <{item}> tk:text 'say hi' }} "
                f"WHERE {{ <{item}> tk:text ?t }}")
        for what, update in (("outside every structure", outside), ("an item's text", edit)):
            t, _ = median_of(lambda: validation.refuse_breaking_update(kb, update),
                             args.repeat)
            base, _ = median_of(lambda: kb.sparql(update), args.repeat)
            rows.append((f"update guard: {what} (vs the update)", t * 1e3, base * 1e3))

    width = max(len(r[0]) for r in rows)
    print(f"{'what':<{width}}  {'ms':>9}  {'baseline ms':>11}")
    for what, ms, base in rows:
        print(f"{what:<{width}}  {ms:9.1f}  {'' if base is None else f'{base:11.1f}'}")
    write_results("validation", {"machine": machine(), "repeat": args.repeat,
                                 "rows": [{"what": w, "ms": m, "baseline_ms": b}
                                          for w, m, b in rows]})
    return 0


if __name__ == "__main__":
    sys.exit(main())
