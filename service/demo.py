"""``taskkb demo``: the main job, headless.

Builds a fresh embedded KB, stores the seed scenarios' structures, reads them back through the
Python API and SPARQL, shows the seed-003 similarity figures, exports the KB and writes a report.
Each capability adds its scenario as a module in ``service/scenarios/`` (teaching by dialog and
running on the robot, one-shot task maps, behavior networks, task-graph inference).
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Callable

from kb import KnowledgeBase
from kb import examples
from reasoning import similarity, taxonomy

QUERIES = [
    ("Stored activities by kind",
     "SELECT ?label ?kind WHERE { ?a rdfs:label ?label ; a ?kind . "
     "?kind rdfs:subClassOf tk:Activity . FILTER(STRSTARTS(STR(?a), STR(kb:))) } ORDER BY ?label"),
    ("What 'patrol the lab' runs, item by item",
     "SELECT ?id ?activity WHERE { ?t rdfs:label \"patrol the lab\" ; tk:hasItem ?i . "
     "?i tk:itemId ?id . OPTIONAL { ?i tk:activityLabel ?activity } } ORDER BY ?id"),
    ("Contingencies (meanwhile if ...)",
     "SELECT ?task ?subject ?activity ?resume WHERE { ?t rdfs:label ?task ; tk:hasContingency ?c . "
     "?c tk:event ?e ; tk:activityLabel ?activity ; tk:resume ?resume . ?e tk:subject ?subject }"),
    ("Final state of the table in 'set the table'",
     "SELECT ?object ?x ?y WHERE { ?m rdfs:label \"set the table\" ; tk:hasFinalState ?z . "
     "?z tk:zone \"table\" ; tk:hasPlacement ?p . ?p tk:objectId ?object ; tk:x ?x ; tk:y ?y }"),
    ("Links of the behavior network 'deliver the box'",
     "SELECT ?from ?type ?to WHERE { ?n rdfs:label \"deliver the box\" ; tk:hasLink ?l . "
     "?l a ?type ; tk:linkFrom ?a ; tk:linkTo ?b . ?a tk:itemId ?from . ?b tk:itemId ?to . "
     "?type rdfs:subClassOf tk:NetworkLink }"),
    ("Transitions of the task graph 'cooking' with weights",
     "SELECT ?from ?to ?weight WHERE { ?g rdfs:label \"cooking\" ; tk:hasTransition ?t . "
     "?t tk:fromVertex ?a ; tk:toVertex ?b ; tk:weight ?weight . ?a tk:activityClass ?ca . "
     "?b tk:activityClass ?cb . ?ca rdfs:label ?from . ?cb rdfs:label ?to } ORDER BY DESC(?weight)"),
    ("Every kind of cleaning in the TBox (a subClassOf* path)",
     "SELECT ?c ?label WHERE { ?c rdfs:subClassOf* tk:RemoveSomething ; rdfs:label ?label }"),
]


def _short(v) -> str:
    if v is None:
        return "-"
    s = str(v)
    for prefix, ns in (("tk:", "http://taskkb.org/ontology#"), ("kb:", "http://taskkb.org/kb/")):
        if s.startswith(ns):
            return prefix + s[len(ns):]
    return s


def scenario_modules() -> list:
    """Every ``service/scenarios/*.py`` (a module with ``TITLE`` and ``run(kb, say, output)``),
    in name order: each capability adds its seed scenario to the demo by adding a module."""
    from service import scenarios
    from service.discovery import modules_with
    return modules_with(scenarios, "run")


def scenario_name(module) -> str:
    """A scenario's short name: its module's name without the ordering prefix (``10_lab``:
    ``lab``)."""
    return module.__name__.rsplit(".", 1)[1].split("_", 1)[-1]


def select_scenarios(only: str | None) -> list:
    """The scenario modules ``--only`` names (comma-separated short names; ``none`` for no
    scenario; None for all), in their usual order. ValidationError names an unknown one."""
    import pkgutil

    from ontology.errors import ValidationError
    from service import scenarios
    if only is None:
        return scenario_modules()
    wanted = [w.strip() for w in only.split(",") if w.strip()]
    if wanted == ["none"]:
        return []
    # the names are checked before any scenario is imported (importing one loads pybullet,
    # which prints a banner: a refused option must stay one line)
    names = [info.name.split("_", 1)[-1] for info in
             sorted(pkgutil.iter_modules(scenarios.__path__), key=lambda m: m.name)]
    unknown = [w for w in wanted if w not in names]
    if unknown or not wanted:
        raise ValidationError(f"--only: {unknown[0] if unknown else only!r} is not a scenario "
                              f"(scenarios: {', '.join(names)}, or none)")
    return [m for m in scenario_modules() if scenario_name(m) in wanted]


def run_demo(output: Path, echo: Callable[[str], None] = print,
             step: Callable[[int, int, str], None] | None = None,
             scenarios: list | None = None) -> Path:
    """Run the demo, writing ``output/report.html`` (every transcript and picture; the same
    text as ``report.md``) and the KB and ``kb.ttl`` there; returns the HTML page's path.
    ``scenarios`` (default: every one) are the scenario modules to run.

    ``step(done, total, what)`` is told as each part begins (the progress bar of
    ``taskkb demo``)."""
    scenarios = scenario_modules() if scenarios is None else scenarios
    total = len(scenarios) + 2

    def begin(done: int, what: str) -> None:
        if step is not None:
            step(done, total, what)

    output.mkdir(parents=True, exist_ok=True)
    kb_file = output / "kb"
    for stale in (kb_file, output / "kb.ttl", output / "kb.sqlite3"):  # an earlier run's
        if stale.is_dir():
            shutil.rmtree(stale)
        else:
            stale.unlink(missing_ok=True)
    lines: list[str] = ["# taskkb demo report", ""]

    def say(text: str = "") -> None:
        echo(text)
        lines.append(text)

    t0 = time.perf_counter()
    begin(0, "the seed structures, read back by SPARQL")
    with KnowledgeBase.open(kb_file) as kb:
        classes = kb.classes()
        say(f"## A fresh knowledge base: {kb_file}")
        say(f"TBox: {len(classes)} classes; {kb.triple_count()} triples.")
        say("")
        say("## Semantic similarity over the TBox (seed 003, eq. 1)")
        for a, b in (("Sweep", "Wipe"), ("Unwrap", "Wipe"), ("Take", "Take"), ("Orange", "Box")):
            s = similarity(kb, a, b)
            say(f"- Sim({a}, {b}) = {s.value:.2f} (least common class: {s.common})")
        tax = taxonomy(kb)
        say(f"- siblings of Wipe: {', '.join(tax.siblings('Wipe'))}; climbing from Wipe: "
            f"Wipe -> {' -> '.join(sorted(tax.ancestors['Wipe'], key=tax.ancestors['Wipe'].get)[1:])}")
        say("")
        say("## The seed scenarios, stored as OWL individuals and read back")
        for name, make in examples.ALL.items():
            structure = make()
            iri = kb.save(structure)
            back = kb.load(structure.label, kind="graph" if structure.kind == "graph" else None)
            status = "round trip identical" if back == structure else "ROUND TRIP DIFFERS"
            say(f"- {structure.kind} '{structure.label}' -> {_short(iri)} ({status})")
        say("")
        say("## SPARQL over what was stored")
        for title, query in QUERIES:
            names, rows = kb.sparql_select(query)
            say(f"### {title}")
            say("```")
            say("  ".join(names))
            for row in rows:
                say("  ".join(_short(v) for v in row))
            say("```")
        ask = kb.sparql("ASK { ?t a tk:Todolist ; tk:maxNumTries 2 }")
        say(f"ASK: is there a todolist with two tries per item? {str(ask).lower()}")
        # the scenarios teach these structures themselves: start them from a KB without them
        for name, make in examples.ALL.items():
            structure = make()
            kb.delete(structure.label, kind="graph" if structure.kind == "graph" else None)
        say("(the hand-written structures are removed again: the scenarios below teach their "
            "own)")
        say("")
        for n, scenario in enumerate(scenarios, 1):
            begin(n, scenario.TITLE.split(":")[0])
            started = time.perf_counter()
            say(f"## {scenario.TITLE}")
            scenario.run(kb, say, output)
            say(f"({scenario_name(scenario)}: {time.perf_counter() - started:.1f} s)")
            say("")
        begin(total - 1, "the export and the report")
        say("## Everything the robot learned, in one knowledge base")
        for a in kb.structures():
            say(f"- {a.kind} '{a.label}'")
        export = output / "kb.ttl"
        export.write_bytes(kb.export("turtle"))
        say(f"Export: the whole KB as Turtle: {export} ({export.stat().st_size} bytes)")
        say("")
    say(f"Finished in {time.perf_counter() - t0:.1f} s.")
    (output / "report.md").write_text("\n".join(lines) + "\n")
    from service.report import write_html
    page = write_html(lines, output)
    begin(total, "done")
    return page
