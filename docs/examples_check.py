"""Run every example of ``docs/ontology.md`` against a real KB and compare with what the doc shows.

The KB is a fresh embedded one (``KnowledgeBase.open()``) holding one structure of each kind,
built from the seed examples below. The doc's examples are marked up like this:

* a fenced ``sparql`` block followed by a fenced ``text`` block: the query and its output;
* ``<!-- kb: extended -->`` on the line before a ``sparql`` fence: run that query against a KB
  opened with the Turtle example of "Extending the TBox" (the ``turtle`` block after
  ``<!-- file: ext.ttl -->``) as its extra ontology;
* ``<!-- shape: LABEL -->`` before a ``turtle`` fence: that block is the stored triples of the
  structure with that label (or graph name), as a CONSTRUCT over the store returns them.

Outputs are printed as ``taskkb sparql --format tsv`` prints them (one row a line, unbound
values empty), with columns aligned and IRIs shortened to the predeclared prefixes.

    python docs/examples_check.py           # check; exit 1 when an output in the doc differs
    python docs/examples_check.py --write   # rewrite the output blocks in docs/ontology.md
    python docs/examples_check.py --cli     # also run each query through `taskkb sparql`

Every SELECT is also run on rdflib's engine over the same store, and the check fails when the
two engines disagree (``kb.sparql`` runs Oxigraph; rdflib runs over a snapshot of the KB).
"""

from __future__ import annotations

import argparse
import datetime
import difflib
import re
import shutil
import subprocess
import sys
import tempfile
from contextlib import ExitStack
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from rdflib import Graph, Literal, URIRef  # noqa: E402
from rdflib.plugins.sparql import prepareQuery  # noqa: E402

from kb import (BehaviorNetwork, Condition, KnowledgeBase, NetworkLink, NetworkNode,  # noqa: E402
                ObjectState, Step, Task, TaskGraph, TaskItem, TaskMap, Todolist, TodoItem,
                Transition, TransitionProperty, ZoneState)
from kb.codec import IRI, slug  # noqa: E402
from kb.sparql import query_form  # noqa: E402
from ontology.vocab import KB_NAMESPACE, PREFIXES  # noqa: E402

DOC = HERE / "ontology.md"


# --------------------------------------------------------------------------- the example KB

def seed_structures() -> list:
    """One structure of each kind, from the seeds (trimmed so the listings stay short)."""
    # seed 000 fig. 6
    alert = Task("sound the alert", [
        TaskItem("1", "if", condition=Condition("sees", "Kevin", text="you see Kevin"),
                 on_success="2", on_failure="3", text="if you see Kevin"),
        TaskItem("2", activity="say", params={"text": "hi Kevin"}, text="say hi Kevin"),
        TaskItem("3", activity="say", params={"text": "intruder alert"},
                 text="say intruder alert"),
    ], first="1")
    # seed 000 fig. 12
    robots = Todolist("talk about the robots",
                      [TodoItem("give the QRIO tour"), TodoItem("give the AIBO tour")],
                      max_num_tries=2)
    # seed 001 section V-A (zone-frame positions of the saved sequence; each Place puts the
    # object where the final state has it)
    bowl_sink, glass_sink = (-0.1326, 0.0051, 0.0100), (-0.0512, 0.0123, -0.0256)
    bowl_table, glass_table = (-0.0432, 0.0075, -0.0212), (-0.2226, 0.0148, -0.0164)
    table = TaskMap("set the table", steps=[
        Step("pick", "bowl", "sink", bowl_sink), Step("place", "bowl", "table", bowl_table),
        Step("pick", "glass", "sink", glass_sink), Step("place", "glass", "table", glass_table),
    ], final={
        "table": ZoneState([ObjectState("bowl", "bowl", bowl_table),
                            ObjectState("glass", "glass", glass_table)]),
        "sink": ZoneState([]),
    }, initial={
        "table": ZoneState([]),
        "sink": ZoneState([ObjectState("bowl", "bowl", bowl_sink),
                           ObjectState("glass", "glass", glass_sink)]),
    })
    # seed 002 fig. 4: carry the box from the source to the green target and drop it there
    box = BehaviorNetwork("deliver the box", [
        NetworkNode("pickup", "PickUp(box)", {}, (4.0, 41.0), True),
        NetworkNode("track", "Track(green)", {"angle": 0.0, "distance": 0.4}, (12.0, 39.0)),
        NetworkNode("drop", "Drop(box)", {}, (40.0, 44.0), True),
    ], [
        NetworkLink("pickup", "track", "permanent"),
        NetworkLink("track", "drop", "enabling"),
        NetworkLink("pickup", "drop", "ordering"),
    ])
    # seed 003 fig. 3: pick and place, the destination a variable
    cooking = TaskGraph("cooking", ["Reach", "Take", "PutSomethingSomewhere", "Release"], [
        Transition("Reach", "Take", 2, [TransitionProperty("IsInHand", False, True)], ["Fruit"]),
        Transition("Take", "PutSomethingSomewhere", 2,
                   [TransitionProperty("HasDestination", None, None, variable=True)], ["Fruit"]),
        Transition("PutSomethingSomewhere", "Release", 2,
                   [TransitionProperty("IsInHand", True, False)], ["Fruit"]),
    ], properties=["HasDestination", "IsInHand"], demonstrations=2)
    return [alert, robots, table, box, cooking]


def open_example_kb(path: Path | None = None, ontology: Path | None = None) -> KnowledgeBase:
    kb = KnowledgeBase.open(path, ontology=ontology)
    # an earlier version of the todolist, replaced below: the history example has one to show
    kb.save(Todolist("talk about the robots", [TodoItem("give the QRIO tour")]))
    for s in seed_structures():
        kb.save(s)
        back = kb.load(s.label, s.kind)
        assert back == s, f"{s.label}: stored and loaded structures differ:\n{s}\n{back}"
    return kb


# --------------------------------------------------------------------------- formatting

_SHORT = sorted(((iri, p) for p, iri in PREFIXES.items()), key=lambda x: -len(x[0]))


def short(value) -> str:
    if value is None:
        return ""
    if isinstance(value, Literal):  # shown as its value, as people read it
        value = value.toPython()
    if isinstance(value, (IRI, URIRef)):
        text = str(value)
        for iri, prefix in _SHORT:
            if text.startswith(iri):
                return f"{prefix}:{text[len(iri):]}"
        return text
    if isinstance(value, datetime.datetime):
        return "<createdAt timestamp>"  # differs on every run
    return str(value)


def table(names: list[str], rows: list[list]) -> str:
    cells = [names] + [[short(v) for v in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(names))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in cells]
    if not rows:
        lines.append("(no rows)")
    return "\n".join(lines)


def select_names(query: str) -> list[str]:
    return [str(v) for v in prepareQuery(query, initNs=PREFIXES).algebra["PV"]]


def _plain(v):
    """A value as both engines should agree on it."""
    if v is None:
        return None
    if isinstance(v, Literal):
        v = v.toPython()
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)):
        return round(float(v), 9)
    return str(v)


def run_query(kb: KnowledgeBase, query: str, problems: list[str]) -> str:
    form = query_form(query)
    result = kb.sparql(query)
    if form == "ASK":
        return "true" if result else "false"
    if form in ("CONSTRUCT", "DESCRIBE"):
        return turtle(result)
    names = select_names(query)
    rdflib_rows = [[_plain(v) for v in r]
                   for r in kb.rdflib_graph().query(query, initNs=PREFIXES)]
    native_rows = [[_plain(v) for v in r] for r in result]
    ordered = re.search(r"\bORDER\s+BY\b", query, re.I) is not None
    key = (lambda rows: rows) if ordered else (lambda rows: sorted(rows, key=repr))
    if key(native_rows) != key(rdflib_rows):
        problems.append(f"engines disagree on:\n{query}\n  kb.sparql: {native_rows}\n"
                        f"  rdflib:    {rdflib_rows}")
    return table(names, result)


def turtle(graph: Graph, base: str | None = None) -> str:
    out = Graph()
    for prefix in ("tk", "rdf", "rdfs", "owl", "xsd"):
        out.bind(prefix, PREFIXES[prefix])
    for t in graph:
        out.add(t)
    text = out.serialize(format="turtle", base=base)
    text = "\n".join(line for line in text.splitlines() if not line.startswith("@prefix"))
    if base:  # rdflib writes @base but not relative IRIs; "<item/1>" reads better
        text = text.replace(f"<{base}", "<").replace("@base <>", f"@base <{base}>")
    # "x"^^xsd:string and "x" are the same literal in RDF 1.1
    return text.replace('"^^xsd:string', '"').strip()


def shape(kb: KnowledgeBase, label: str) -> str:
    """The stored triples of one structure, as Turtle relative to its root IRI."""
    space = "graph" if kb.exists(label, "graph") else "activity"
    root = f"{KB_NAMESPACE}{space}/{slug(label)}"
    # timestamps differ on every run: left out of the listing
    g = kb.sparql(f"""CONSTRUCT {{ ?s ?p ?o }} WHERE {{ ?s ?p ?o .
        FILTER(?s = <{root}> || STRSTARTS(STR(?s), '{root}/'))
        FILTER(?p != tk:createdAt && ?p != prov:generatedAtTime) }}""")
    return turtle(g, base=root + "/")


# --------------------------------------------------------------------------- the doc's blocks

FENCE = re.compile(r"^```(\w+)[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)


def blocks(doc: str) -> list[dict]:
    out = []
    for m in FENCE.finditer(doc):
        before = doc[:m.start()].rstrip("\n").rsplit("\n", 1)[-1].strip()
        out.append({"lang": m.group(1), "body": m.group(2), "start": m.start(2),
                    "end": m.end(2), "directive": before})
    return out


def expected_outputs(doc: str, kbs: dict) -> tuple[list[tuple[dict, str]], list[str]]:
    """Each output block with the text it should hold."""
    problems: list[str] = []
    found = blocks(doc)
    pairs = []
    for i, b in enumerate(found):
        if b["lang"] == "sparql":
            nxt = found[i + 1] if i + 1 < len(found) else None
            between = doc[b["end"]:nxt["start"]] if nxt else ""
            if nxt is None or nxt["lang"] != "text" or between.count("```") != 2 \
                    or between.replace("```text", "").replace("```", "").strip():
                problems.append(f"no ```text output block right after query:\n{b['body']}")
                continue
            which = "extended" if b["directive"] == "<!-- kb: extended -->" else "plain"
            pairs.append((nxt, run_query(kbs[which](), b["body"], problems)))
        m = re.fullmatch(r"<!-- shape: (.+?) -->", b["directive"])
        if b["lang"] == "turtle" and m:
            pairs.append((b, shape(kbs["plain"](), m.group(1))))
    return pairs, problems


def ext_turtle(doc: str) -> str | None:
    for b in blocks(doc):
        if b["lang"] == "turtle" and b["directive"] == "<!-- file: ext.ttl -->":
            return b["body"]
    return None


def other_facts(kb: KnowledgeBase, ext: Path | None, problems: list[str]) -> None:
    """Claims of the prose that no example block shows."""
    for label, want in (("Patrol the lab.", r"patrol-the-lab"),
                        ("Kevin's tour", r"kevin-s-tour-[0-9a-f]{8}")):
        if not re.fullmatch(want, slug(label)):
            problems.append(f"slug({label!r}) is {slug(label)!r}, the doc says {want}")
    from ontology.errors import ConflictError  # one label space for activities ...
    try:
        kb.save(Todolist("sound the alert", [TodoItem("say")]))
        problems.append("a todolist could take the label of a stored task")
    except ConflictError:
        pass
    kb.save(TaskGraph("sound the alert"))  # ... and another for task graphs
    kb.delete("sound the alert", "graph")
    try:
        from reasoning import wu_palmer
    except ImportError:
        wu_palmer = None
    if wu_palmer is not None:
        for a, b, want in (("Sweep", "Wipe", 0.67), ("Unwrap", "Wipe", 0.4)):
            got = wu_palmer(kb, a, b)
            if round(got, 2) != want:
                problems.append(f"wu_palmer({a}, {b}) = {got}, the doc says {want}")
    if ext is None:
        return
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "kb.sqlite3"
        KnowledgeBase.open(path, ontology=ext).close()
        with KnowledgeBase.open(path) as again:  # the KB keeps its extension
            if not again.sparql("ASK { <http://example.org/kitchen#Mop> rdfs:subClassOf tk:Clean }"):
                problems.append("a KB reopened without its extension lost the extension's classes")
            if wu_palmer is not None and round(wu_palmer(again, "Mop", "Wipe"), 2) != 0.67:
                problems.append("wu_palmer(Mop, Wipe) is not 0.67 with the extension")
        if shutil.which("java"):  # HermiT refuses an unsatisfiable class
            bad = Path(tmp) / "bad.ttl"
            bad.write_text("@prefix tk: <http://taskkb.org/ontology#> .\n"
                           "<http://example.org/bad#Weird> a <http://www.w3.org/2002/07/owl#Class> ;"
                           " <http://www.w3.org/2000/01/rdf-schema#subClassOf> tk:Activity, "
                           "tk:Property .\n", encoding="utf-8")
            try:
                KnowledgeBase.open(path, ontology=bad).close()
                problems.append("an extension below both tk:Activity and tk:Property was accepted")
            except Exception as exc:  # OntologyError
                if "unsatisfiable" not in str(exc):
                    problems.append(f"unexpected error for an unsatisfiable extension: {exc}")


# --------------------------------------------------------------------------- the CLI cross-check

def cli_check(doc: str, ext: Path | None, problems: list[str]) -> None:
    """Run each SELECT through ``taskkb sparql --format tsv``; compare with ``kb.sparql``."""
    exe = shutil.which("taskkb") or str(Path(sys.executable).with_name("taskkb"))
    if not Path(exe).exists():
        problems.append("--cli: no taskkb executable found")
        return
    with tempfile.TemporaryDirectory() as tmp:
        for b in blocks(doc):
            if b["lang"] != "sparql" or query_form(b["body"]) != "SELECT":
                continue
            onto = ext if b["directive"] == "<!-- kb: extended -->" else None
            path = Path(tmp) / ("extended.sqlite3" if onto else "plain.sqlite3")
            if not path.exists():
                open_example_kb(path, onto).close()
            with KnowledgeBase.open(path, ontology=onto) as kb:
                rows = kb.sparql(b["body"])
            want = "\n".join(["\t".join(select_names(b["body"]))]
                             + ["\t".join("" if v is None else str(v) for v in r) for r in rows])
            cmd = [exe, "sparql", b["body"], "--kb", str(path), "--format", "tsv"]
            if onto:
                cmd += ["--ontology", str(onto)]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            if proc.returncode != 0:
                problems.append(f"taskkb sparql exited {proc.returncode}: {proc.stderr.strip()}"
                                f"\n{b['body']}")
            elif proc.stdout.rstrip("\n") != want:
                problems.append(f"taskkb sparql printed something else for:\n{b['body']}\n"
                                f"{proc.stdout}\nkb.sparql gave:\n{want}")
            else:
                print(f"taskkb sparql agrees: {b['body'].splitlines()[0][:60]}")


# --------------------------------------------------------------------------- main

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--doc", type=Path, default=DOC)
    ap.add_argument("--write", action="store_true", help="rewrite the output blocks")
    ap.add_argument("--cli", action="store_true", help="also run the queries via taskkb sparql")
    args = ap.parse_args(argv)
    doc = args.doc.read_text(encoding="utf-8")

    with ExitStack() as stack, tempfile.TemporaryDirectory() as tmp:
        ext_path = None
        ext_text = ext_turtle(doc)
        if ext_text is not None:
            ext_path = Path(tmp) / "ext.ttl"
            ext_path.write_text(ext_text, encoding="utf-8")
        opened: dict = {}

        def lazy(which: str):
            def get() -> KnowledgeBase:
                if which not in opened:
                    onto = ext_path if which == "extended" else None
                    if which == "extended" and onto is None:
                        raise SystemExit("a query needs the extended KB, but the doc has no "
                                         "<!-- file: ext.ttl --> turtle block")
                    opened[which] = stack.enter_context(open_example_kb(ontology=onto))
                return opened[which]
            return get

        kbs = {"plain": lazy("plain"), "extended": lazy("extended")}
        pairs, problems = expected_outputs(doc, kbs)
        other_facts(kbs["plain"](), ext_path, problems)
        stale = []
        new_doc = doc
        for block, want in sorted(pairs, key=lambda p: -p[0]["start"]):
            have = block["body"].rstrip("\n")
            if have != want:
                stale.append((have, want))
                new_doc = new_doc[:block["start"]] + want + "\n" + new_doc[block["end"]:]
        if args.cli:
            cli_check(doc, ext_path, problems)

    print(f"{len(pairs)} example outputs checked, {len(stale)} differ from {args.doc.name}")
    if stale and args.write:
        args.doc.write_text(new_doc, encoding="utf-8")
        print(f"rewrote {len(stale)} output blocks in {args.doc}")
    elif stale:
        for have, want in stale:
            sys.stdout.writelines(difflib.unified_diff(
                have.splitlines(True), (want + "\n").splitlines(True), "doc", "kb"))
            print()
    for p in problems:
        print("PROBLEM:", p)
    return 1 if problems or (stale and not args.write) else 0


if __name__ == "__main__":
    sys.exit(main())
