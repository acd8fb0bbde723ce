"""Storage benchmark for issue 12 ("one engine under the knowledge base: Oxigraph").

One run measures, side by side on the same store files:

* **filling** a KB with ``--tasks`` dialog-trained tasks (the shape of seed 000 fig. 2): the
  KB is created with ``KnowledgeBase.open``, the tasks are encoded by ``kb.codec`` into N-Quads
  (each task in its own named graph, :func:`kb.store.graph_of`), and Oxigraph's bulk loader
  writes them into the closed KB directory (``pyoxigraph.Store(DIR).bulk_load``): public APIs
  only, no hook into the KB;
* **opening** the filled KB, ``KnowledgeBase.open(path)`` in fresh processes (import apart);
* five **queries** (label lookup, a two-hop join, ``rdfs:subClassOf*`` over the TBox, a selective
  and an unselective ``subClassOf*`` join with the ABox), each through ``kb.sparql()`` and on raw
  pyoxigraph -- the same ``pyoxigraph.Store`` object under the KB (``kb.backend.store.query``
  with the union default graph, every solution's values read) -- interleaved call by call, so
  the machine's load falls on both alike and the ratio survives it;
* **writes**: ``kb.save`` of a new task and of a replacement, ``kb.load``, ``kb.delete``; the
  new-task save beside the raw ``store.update`` of the same triples;
* the same queries, opens and writes **through the server backend**: the directory handed to an
  ``oxigraph serve`` process (:class:`kb.store_process.OxigraphServer`) and the KB opened by
  its URL, beside the raw SPARQL Protocol request (httpx, JSON results parsed);
* **WordNet**: an OWL file of the noun hierarchy generated from Debian's ``wordnet-base``
  (every synset of ``data.noun`` a class, ``rdfs:subClassOf`` from its hypernym pointers,
  ``rdfs:label`` its first word), loaded as an extension with
  ``KnowledgeBase.open(path, ontology=file)`` in a fresh process; the consistency check
  (``ontology.consistency``) and HermiT on the same file timed apart, and ``kb.classes()``.

Run: ``python benchmarks/bench_store.py`` (100,000 tasks; ``--quick``: 5,000 tasks and fewer
repetitions, a minute or two; ``--only store,server,wordnet`` picks parts). It prints the
figures and writes ``benchmarks/results/store.json``; docs/performance.md ("The store") reads
them.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for p in (str(ROOT), str(HERE)):
    if p not in sys.path:  # run from a checkout without installing
        sys.path.insert(0, p)

from results_io import machine, write_results  # noqa: E402

PREFIXES = ("PREFIX tk: <http://taskkb.org/ontology#> "
            "PREFIX rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> "
            "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#> ")

#: name -> (query with {label} where a stored task's label goes, description)
QUERIES: dict[str, tuple[str, str]] = {
    "label": ('SELECT ?t WHERE {{ ?t rdfs:label {label} }}',
              "label lookup: the task with one rdfs:label"),
    "two_hop": ('SELECT ?a WHERE {{ ?t rdfs:label {label} ; tk:hasItem ?i . '
                '?i tk:activityLabel ?a }}',
                "two-hop join: task by label -> tk:hasItem -> tk:activityLabel"),
    "path_tbox": ('SELECT ?c WHERE {{ ?c rdfs:subClassOf* tk:Activity }}',
                  "rdfs:subClassOf* over the TBox (all classes below tk:Activity)"),
    "path_join": ('SELECT ?i WHERE {{ ?t rdfs:label {label} ; tk:hasItem ?i . ?i rdf:type ?k . '
                  '?k rdfs:subClassOf* tk:TaskItem }}',
                  "selective subClassOf* join: one task's items whose class is below tk:TaskItem"),
    "path_count": ('SELECT (COUNT(?i) AS ?n) WHERE {{ ?i rdf:type ?k . '
                   '?k rdfs:subClassOf* tk:TaskItem }}',
                   "unselective subClassOf* join: count every item whose class is below "
                   "tk:TaskItem"),
}

PERSONS = ("Kevin", "Hiro", "Ana", "Ravi", "Mei", "Tom")
LOCATIONS = ("door", "lab center", "QRIO table", "AIBO pen", "kitchen", "window")
WORDNET = Path("/usr/share/wordnet/data.noun")
WORDNET_IRI = "http://taskkb.org/bench/wordnet"
CHUNK = 5000  # tasks encoded per N-Quads chunk
_OWL, _RDFS = "http://www.w3.org/2002/07/owl#", "http://www.w3.org/2000/01/rdf-schema#"
#: the query ``kb.classes()`` runs once per TBox version (kb/store.py, ``_class_table``)
CLASS_QUERY = (f"SELECT ?c ?p ?l ?m WHERE {{ ?c a <{_OWL}Class> FILTER(isIRI(?c)) "
               f"OPTIONAL {{ ?c <{_RDFS}subClassOf> ?p FILTER(isIRI(?p) && ?p != <{_OWL}Thing>) "
               f"}} OPTIONAL {{ ?c <{_RDFS}label> ?l }} OPTIONAL {{ ?c <{_RDFS}comment> ?m }} }}")


# ============================================================================ data

def make_task(i: int, label: str | None = None, variant: int = 0):
    """A dialog-trained task (seed 000 fig. 2 shape): an "if" item on a condition, then "say",
    "go to" and (every other task) "ask"/"go to" items with params, linked by success/failure."""
    from kb.structures import Condition, Task, TaskItem
    person = PERSONS[i % len(PERSONS)]
    place = LOCATIONS[(i + variant) % len(LOCATIONS)]
    four = i % 2 == 1
    items = [
        TaskItem("1", "if", condition=Condition("sees", person, i % 3 == 0, f"you see {person}"),
                 on_success="2", on_failure="3"),
        TaskItem("2", "activity", activity="say", params={"text": f"hello {person} ({i})"},
                 on_success="4" if four else None),
        TaskItem("3", "activity", activity="go to", params={"location": place}, on_success="1"),
    ]
    if four:
        items.append(TaskItem("4", "activity", activity="ask" if i % 4 == 1 else "go to",
                              params={"person": person} if i % 4 == 1 else {"location": "door"}))
    return Task(label or f"task {i}", items, "1")


def label_of(k: int) -> str:
    return f"task {k}"


def label_sequence(size: int, count: int, salt: int = 0) -> list[int]:
    """Deterministic, spread-out task numbers."""
    return [(j * 7919 + 13 + salt * 104729) % size for j in range(count)]


def task_nquads(class_iri, numbers) -> bytes:
    """The tasks ``numbers`` as N-Quads, each triple in the named graph the KB keeps it in
    (:func:`kb.store.graph_of`: a task's graph is its root IRI)."""
    from kb.backend import term_text
    from kb.codec import encode
    from kb.store import graph_of
    lines = []
    for i in numbers:
        for s, p, o in encode(make_task(i), class_iri)[1]:
            lines.append(f"<{s}> <{p}> {term_text(o)} <{graph_of(s)}> .\n")
    return "".join(lines).encode()


def fill_directory(path: Path, tasks: int, say=print, before=None) -> dict:
    """Create the KB at ``path`` and bulk-load ``tasks`` generated tasks into it.

    ``KnowledgeBase.open`` makes the directory a KB (format mark, TBox); ``before(kb)`` may
    store more through the API; the tasks, encoded with the KB's class names, go to an N-Quads
    file that Oxigraph's bulk loader writes into the closed directory. Returns the timings."""
    import pyoxigraph as ox

    from kb import KnowledgeBase
    nq = path.parent / (path.name + "-tasks.nq")
    t0 = time.perf_counter()
    with KnowledgeBase.open(path) as kb:
        if before is not None:
            before(kb)
        with open(nq, "wb") as fh:
            for start in range(0, tasks, CHUNK):
                fh.write(task_nquads(kb.class_iri, range(start, min(tasks, start + CHUNK))))
                if tasks > 4 * CHUNK and (start // CHUNK) % 4 == 3:
                    say(f"  encoded {start + CHUNK:,}/{tasks:,} tasks")
    t1 = time.perf_counter()
    store = ox.Store(str(path))
    store.bulk_load(path=str(nq), format=ox.RdfFormat.N_QUADS)
    store.flush()
    quads = len(store)
    del store
    gc.collect()  # RocksDB lets go of the directory with the last reference
    t2 = time.perf_counter()
    out = {"tasks": tasks, "quads": quads, "encode_s": t1 - t0, "bulk_load_s": t2 - t1,
           "fill_s": t2 - t0, "nquads_mb": nq.stat().st_size / 1e6, "kb_mb": du_mb(path)}
    nq.unlink()
    return out


def du_mb(path: Path) -> float:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file()) / 1e6


# ============================================================================ measuring

def stats(times: list[float]) -> dict:
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "n": len(times)}


def side_by_side(calls: dict, labels: list[str], reps: int, budget: float) -> dict:
    """Call every ``calls[name](label)`` once per label in turn, ``reps`` rounds at most
    (stopping after ``budget`` s once 5 are done), after one warm-up round. Returns each one's
    timings and its (sorted) rows from the warm-up."""
    rows = {name: sorted(call(labels[0])) for name, call in calls.items()}
    times: dict[str, list[float]] = {name: [] for name in calls}
    spent = 0.0
    for j in range(reps):
        label = labels[(j + 1) % len(labels)]
        for name, call in calls.items():
            t = time.perf_counter()
            call(label)
            dt = time.perf_counter() - t
            times[name].append(dt)
            spent += dt
        if j >= 4 and spent > budget:
            break
    return {name: {**stats(ts), "rows": len(rows[name])} for name, ts in times.items()}, rows


def query_calls(kb, raw) -> dict:
    """Per query: ``ours`` through ``kb.sparql()`` and ``raw`` (the engine itself), both
    returning rows of lexical values."""
    out = {}
    for name, (template, _d) in QUERIES.items():
        def ours(label, template=template):
            return [tuple(str(v) for v in row)
                    for row in kb.sparql(template.format(label=json.dumps(label)))]

        def bare(label, template=template):
            return raw(PREFIXES + template.format(label=json.dumps(label)))
        out[name] = {"ours": ours, "raw": bare}
    return out


def compare_queries(kb, raw, size: int, reps: int, budget: float, say) -> dict:
    labels = [label_of(k) for k in label_sequence(size, reps + 1)]
    out = {}
    for name, calls in query_calls(kb, raw).items():
        res, rows = side_by_side(calls, labels, reps, budget)
        res["ratio"] = res["ours"]["median_s"] / res["raw"]["median_s"]
        res["same_rows"] = rows["ours"] == rows["raw"]
        out[name] = res
        say(f"  {name:<10} ours {fmt(res['ours']['median_s'])}, raw {fmt(res['raw']['median_s'])}"
            f" ({res['ratio']:.2f}x), rows {res['ours']['rows']}"
            + ("" if res["same_rows"] else "  ROWS DIFFER"))
    return out


def write_steps(kb, size: int, reps: int, raw_update=None) -> dict:
    """save (new / replace), load and delete of one task, ``reps`` times each; with
    ``raw_update``, the same triples as a new task written by the engine directly."""
    from kb.codec import encode
    res: dict = {}
    times = []
    for j in range(reps):
        t = time.perf_counter()
        kb.save(make_task(size + j, label=f"bench new {j}"))
        times.append(time.perf_counter() - t)
    res["save_new"] = stats(times)
    if raw_update is not None:
        from kb.backend import term_text
        times = []
        for j in range(reps):
            root, triples = encode(make_task(size + reps + j, label=f"bench raw {j}"),
                                   kb.class_iri)
            body = "\n".join(f"<{s}> <{p}> {term_text(o)} ." for s, p, o in triples)
            text = f"DROP SILENT GRAPH <{root}> ;\nINSERT DATA {{ GRAPH <{root}> {{\n{body}\n}} }}"
            t = time.perf_counter()
            raw_update(text)
            times.append(time.perf_counter() - t)
        res["raw_update_new"] = stats(times)
        res["save_new_ratio"] = res["save_new"]["median_s"] / res["raw_update_new"]["median_s"]
    times = []
    for j in range(reps):
        t = time.perf_counter()
        kb.save(make_task(j, label=f"bench new {j}", variant=1))
        times.append(time.perf_counter() - t)
    res["save_replace"] = stats(times)
    times = []
    for k in label_sequence(size, reps, salt=2):
        t = time.perf_counter()
        kb.load(label_of(k))
        times.append(time.perf_counter() - t)
    res["load"] = stats(times)
    times = []
    for j in range(reps):
        t = time.perf_counter()
        kb.delete(f"bench new {j}")
        times.append(time.perf_counter() - t)
    res["delete"] = stats(times)
    return res


def fresh_opens(target: str, n: int) -> dict:
    """``KnowledgeBase.open(target)`` in ``n`` fresh processes (the import timed apart)."""
    runs = []
    for _ in range(n):
        p = subprocess.run([sys.executable, __file__, "--worker-open", target],
                           capture_output=True, text=True, timeout=300)
        if p.returncode:
            raise RuntimeError(f"open worker failed: {p.stderr.strip()[-500:]}")
        runs.append(json.loads(p.stdout.strip().splitlines()[-1]))
    out = stats([r["open_s"] for r in runs])
    out["import_median_s"] = statistics.median(r["import_s"] for r in runs)
    out["first_query_median_s"] = statistics.median(r["first_query_s"] for r in runs)
    out["rss_mb"] = max(r["rss_mb"] for r in runs)
    return out


def worker_open(target: str) -> None:
    t0 = time.perf_counter()
    from kb import KnowledgeBase
    t1 = time.perf_counter()
    kb = KnowledgeBase.open(target)
    t2 = time.perf_counter()
    kb.sparql('SELECT ?t WHERE { ?t rdfs:label "task 1" }')
    t3 = time.perf_counter()
    with open("/proc/self/status") as fh:
        rss = next(int(ln.split()[1]) / 1024 for ln in fh if ln.startswith("VmRSS:"))
    kb.close()
    print(json.dumps({"import_s": t1 - t0, "open_s": t2 - t1, "first_query_s": t3 - t2,
                      "rss_mb": rss}))


def fmt(s: float) -> str:
    if s >= 1:
        return f"{s:.2f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.2f} ms"
    return f"{s * 1e6:.0f} us"


# ============================================================================ parts

def part_store(path: Path, args, say) -> dict:
    from kb import KnowledgeBase
    res: dict = {}
    say(f"filling a KB with {args.tasks:,} tasks ...")
    res["fill"] = fill_directory(path, args.tasks, say)
    f = res["fill"]
    say(f"  {f['quads']:,} quads; encode {f['encode_s']:.1f} s, bulk load {f['bulk_load_s']:.1f} s"
        f"; {f['kb_mb']:.0f} MB on disk")
    say("opening it in fresh processes ...")
    res["open"] = fresh_opens(str(path), args.opens)
    say(f"  open {fmt(res['open']['median_s'])} (import {fmt(res['open']['import_median_s'])}, "
        f"first query {fmt(res['open']['first_query_median_s'])})")
    t = time.perf_counter()
    kb = KnowledgeBase.open(path)
    res["open_in_process_s"] = time.perf_counter() - t
    try:
        import pyoxigraph as ox
        store = kb.backend.store  # the very store under the KB

        def raw(q):
            return [tuple(t.value for t in sol)
                    for sol in store.query(q, use_default_graph_as_union=True)]
        say("queries, embedded: kb.sparql() against the same pyoxigraph.Store ...")
        res["queries"] = compare_queries(kb, raw, args.tasks, args.reps, args.budget, say)
        say("writes, embedded ...")
        res["writes"] = write_steps(kb, args.tasks, args.write_reps, raw_update=store.update)
        w = res["writes"]
        say(f"  save new {fmt(w['save_new']['median_s'])} (raw update "
            f"{fmt(w['raw_update_new']['median_s'])}), replace "
            f"{fmt(w['save_replace']['median_s'])}, load {fmt(w['load']['median_s'])}, delete "
            f"{fmt(w['delete']['median_s'])}")
        del ox
    finally:
        kb.close()
    return res


def part_server(path: Path, args, say) -> dict:
    import httpx

    from kb import KnowledgeBase
    from kb.store_process import OxigraphServer
    res: dict = {}
    server = OxigraphServer(location=path, timeout_s=60).start()
    try:
        say(f"server backend: oxigraph serve on the same directory at {server.url}")
        res["open"] = fresh_opens(server.url, args.opens)
        say(f"  open {fmt(res['open']['median_s'])}")
        kb = KnowledgeBase.open(server.url)
        http = httpx.Client(timeout=120)
        try:
            def raw(q):
                r = http.post(server.url + "/query", params={"union-default-graph": "true"},
                              data={"query": q},
                              headers={"Accept": "application/sparql-results+json"})
                r.raise_for_status()
                data = r.json()
                names = data["head"]["vars"]
                return [tuple(b[v]["value"] if v in b else "None" for v in names)
                        for b in data["results"]["bindings"]]

            def raw_update(text):
                http.post(server.url + "/update", content=text.encode(),
                          headers={"Content-Type": "application/sparql-update"}
                          ).raise_for_status()
            say("queries, server: kb.sparql() against the bare SPARQL Protocol request ...")
            res["queries"] = compare_queries(kb, raw, args.tasks, args.reps, args.budget, say)
            res["writes"] = write_steps(kb, args.tasks, args.write_reps, raw_update=raw_update)
            w = res["writes"]
            say(f"  save new {fmt(w['save_new']['median_s'])} (raw update "
                f"{fmt(w['raw_update_new']['median_s'])}), load {fmt(w['load']['median_s'])}")
        finally:
            http.close()
            kb.close()
    finally:
        server.stop()
    return res


def wordnet_owl(out: Path, source: Path = WORDNET) -> dict:
    """Write the WordNet noun hierarchy as an RDF/XML OWL file: a class per synset of
    ``data.noun`` (``wn:n<offset>``), ``rdfs:subClassOf`` its hypernyms (``@``) and instance
    hypernyms (``@i``), ``rdfs:label`` its first word. Returns counts."""
    from xml.sax.saxutils import escape
    classes = edges = 0
    with open(source, encoding="utf-8", errors="replace") as src, open(out, "w") as fh:
        fh.write('<?xml version="1.0" encoding="utf-8"?>\n'
                 '<rdf:RDF xmlns:owl="http://www.w3.org/2002/07/owl#"\n'
                 '         xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"\n'
                 '         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"\n'
                 f'         xml:base="{WORDNET_IRI}">\n'
                 f'  <owl:Ontology rdf:about="{WORDNET_IRI}">\n'
                 '    <rdfs:comment>The WordNet 3.0 noun hierarchy (generated by '
                 'benchmarks/bench_store.py from wordnet-base)</rdfs:comment>\n'
                 '  </owl:Ontology>\n')
        for line in src:
            if line.startswith("  "):
                continue  # the licence header
            fields = line.split(" | ", 1)[0].split()
            offset, w_cnt = fields[0], int(fields[3], 16)
            word = fields[4].replace("_", " ")
            p = 4 + 2 * w_cnt
            p_cnt = int(fields[p])
            parents = [fields[p + 1 + 4 * k + 1] for k in range(p_cnt)
                       if fields[p + 1 + 4 * k] in ("@", "@i")]
            fh.write(f'  <owl:Class rdf:about="#n{offset}">\n'
                     f'    <rdfs:label>{escape(word)}</rdfs:label>\n')
            for parent in parents:
                fh.write(f'    <rdfs:subClassOf rdf:resource="#n{parent}"/>\n')
            fh.write('  </owl:Class>\n')
            classes += 1
            edges += len(parents)
    with open(out, "a") as fh:
        fh.write("</rdf:RDF>\n")
    return {"classes": classes, "subclass_edges": edges, "owl_mb": out.stat().st_size / 1e6}


def worker_wordnet(kb_dir: str, owl: str) -> None:
    """In a fresh process: the consistency check alone, HermiT alone on the same file, then
    ``KnowledgeBase.open(path, ontology=owl)`` end to end and ``kb.classes()``."""
    import shutil as _sh
    out: dict = {}
    t = time.perf_counter()
    from kb import KnowledgeBase
    from ontology import TBOX_PATH, consistency
    from ontology.loader import ontology_document
    out["import_s"] = time.perf_counter() - t
    t = time.perf_counter()
    KnowledgeBase.open(Path(kb_dir) / "cold", ontology=owl).close()  # the number that matters
    out["open_with_extension_s"] = time.perf_counter() - t
    import pyoxigraph as ox
    iri, nt, n = ontology_document(owl)  # cached by now: parsed once per process
    t = time.perf_counter()  # the floor: the same triples in one atomic load, fresh store
    raw = ox.Store(str(Path(kb_dir) / "raw"))
    raw.load(nt, format=ox.RdfFormat.N_TRIPLES, to_graph=ox.NamedNode(iri))
    raw.flush()
    out["raw_atomic_load_s"] = time.perf_counter() - t
    del raw
    t = time.perf_counter()
    raw = ox.Store(str(Path(kb_dir) / "raw-bulk"))
    raw.bulk_load(nt, format=ox.RdfFormat.N_TRIPLES, to_graph=ox.NamedNode(iri))
    raw.flush()
    out["raw_bulk_load_s"] = time.perf_counter() - t
    del raw
    gc.collect()
    tbox_nt = ontology_document(TBOX_PATH)[1]
    out["triples"] = n
    t = time.perf_counter()
    out["reasoner_needed"] = consistency.reasoner_needed(tbox_nt, nt)
    out["screen_s"] = time.perf_counter() - t
    t = time.perf_counter()
    with KnowledgeBase.open(Path(kb_dir) / "cold") as kb:
        out["reopen_same_extension_s"] = time.perf_counter() - t
        t = time.perf_counter()
        classes = kb.classes()
        out["classes_s"] = time.perf_counter() - t
        out["kb_classes"] = len(classes)
        t = time.perf_counter()
        kb.classes()
        out["classes_cached_s"] = time.perf_counter() - t
        t = time.perf_counter()  # the same query as kb.classes() reads, on the raw store
        raw_rows = sum(1 for _ in kb.backend.store.query(CLASS_QUERY,
                                                         use_default_graph_as_union=True))
        out["classes_raw_query_s"] = time.perf_counter() - t
        out["classes_raw_rows"] = raw_rows
        t = time.perf_counter()
        from reasoning import taxonomy, wu_palmer
        tax = taxonomy(kb)
        out["taxonomy_build_s"] = time.perf_counter() - t
        if "n02084071" in tax and "n02121620" in tax:
            out["wu_palmer_dog_cat"] = wu_palmer(kb, "n02084071", "n02121620")
        del tax
    if os.environ.get("BENCH_HERMIT", "1") == "1" and _sh.which("java"):
        t = time.perf_counter()
        try:
            consistency.check_consistent(tbox_nt, Path(owl), iri, nt, force_reasoner=True)
            out["hermit_verdict"] = "consistent"
        except Exception as exc:  # report what HermiT said, do not stop the benchmark
            out["hermit_verdict"] = str(exc)[:200]
        out["hermit_s"] = time.perf_counter() - t
    print(json.dumps(out))


def part_wordnet(work: Path, args, say) -> dict:
    if not WORDNET.exists():
        return {"skipped": f"{WORDNET} is not installed (Debian wordnet-base)"}
    owl = work / "wordnet-nouns.owl"
    t = time.perf_counter()
    res = wordnet_owl(owl)
    res["generate_s"] = time.perf_counter() - t
    say(f"WordNet: {res['classes']:,} classes, {res['subclass_edges']:,} subClassOf edges, "
        f"{res['owl_mb']:.0f} MB RDF/XML ({res['generate_s']:.1f} s)")
    env = dict(os.environ, BENCH_HERMIT="0" if args.no_hermit else "1")
    p = subprocess.run([sys.executable, __file__, "--worker-wordnet", str(work), str(owl)],
                       capture_output=True, text=True, timeout=1800, env=env)
    if p.returncode:
        raise RuntimeError(f"wordnet worker failed: {p.stderr.strip()[-800:]}")
    res.update(json.loads(p.stdout.strip().splitlines()[-1]))
    say(f"  KnowledgeBase.open(path, ontology=wordnet) {fmt(res['open_with_extension_s'])} "
        f"(screen {fmt(res['screen_s'])}: reasoner needed = {res['reasoner_needed']!r}); "
        f"kb.classes() {fmt(res['classes_s'])} for {res['kb_classes']:,} classes (its query on "
        f"raw pyoxigraph {fmt(res['classes_raw_query_s'])}); atomic load of the same triples "
        f"into a fresh store {fmt(res['raw_atomic_load_s'])}, bulk load "
        f"{fmt(res['raw_bulk_load_s'])}; "
        + (f"HermiT alone {fmt(res['hermit_s'])} ({res['hermit_verdict']})"
           if "hermit_s" in res else "HermiT not run"))
    return res


# ============================================================================ main

def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="5,000 tasks and fewer repetitions (a minute or two)")
    ap.add_argument("--tasks", type=int, help="stored tasks (default 100,000; quick 5,000)")
    ap.add_argument("--only", default="store,server,wordnet",
                    help="comma-separated parts: store, server, wordnet")
    ap.add_argument("--no-hermit", action="store_true",
                    help="do not time HermiT alone on the WordNet file")
    ap.add_argument("--worker-open", help=argparse.SUPPRESS)
    ap.add_argument("--worker-wordnet", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    args.tasks = args.tasks or (5000 if args.quick else 100_000)
    args.reps = 30 if args.quick else 100
    args.write_reps = 20 if args.quick else 50
    args.opens = 3 if args.quick else 5
    args.budget = 5.0 if args.quick else 20.0
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.worker_open:
        worker_open(args.worker_open)
        return 0
    if args.worker_wordnet:
        worker_wordnet(*args.worker_wordnet)
        return 0
    parts = set(args.only.split(","))
    if parts - {"store", "server", "wordnet"}:
        raise SystemExit(f"unknown part(s): {', '.join(sorted(parts - {'store', 'server', 'wordnet'}))}")

    def say(msg: str) -> None:
        print(msg, flush=True)

    started = machine()
    res: dict = {"machine": started, "tasks": args.tasks, "quick": args.quick,
                 "queries": {k: v[1] for k, v in QUERIES.items()}}
    work = Path(tempfile.mkdtemp(prefix="taskkb-bench-store-"))
    try:
        path = work / "kb"
        if parts & {"store", "server"}:
            res["embedded"] = part_store(path, args, say)
            res["load_after_embedded"] = os.getloadavg()
        if "server" in parts:
            res["server"] = part_server(path, args, say)
            res["load_after_server"] = os.getloadavg()
        if "wordnet" in parts:
            res["wordnet"] = part_wordnet(work, args, say)
            res["load_after_wordnet"] = os.getloadavg()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    res["machine"]["loadavg_at_end"] = os.getloadavg()
    res["machine"]["git_commit"] = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
        text=True).stdout.strip() or None
    write_results("store", res, merge=args.only != "store,server,wordnet")
    return 0


if __name__ == "__main__":
    sys.exit(main())
