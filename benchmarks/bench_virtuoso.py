"""What writing to OpenLink Virtuoso 7.2 costs, the figures behind docs/service.md, "Virtuoso".

Starts a private ``virtuoso-t`` on loopback (``tests/virtuoso.py``; stopped however the run
ends) and times, each as raw SPARQL 1.1 Protocol / Graph Store requests from this process:

* the start of a fresh database (exec to the first answer of ``/sparql``);
* one ``INSERT DATA`` of 250 ... 2,000 triples, as the endpoint compiles it by default
  (``define sql:big-data-const 0``, which it puts in front of every request) and with
  ``define sql:big-data-const 1`` in front (medians; "refused" when Virtuoso answers 400);
* a request shaped like a save of the remote backend (drop the structure's graph, insert its
  169 triples, replace the change mark in the meta graph), both ways;
* 8 clients sending 10 such writes each at once (all must answer 200; one change mark left);
* a Graph Store ``PUT`` of 20,000 N-Triples.

With ``--kb`` it also opens the KB through the remote backend of the day on Virtuoso
(``RemoteKnowledgeBase.open(url, query_url=.../sparql, update_url=.../sparql,
store_url=.../sparql-graph-crud)``) and on an Oxigraph server, and times open, save and load of
the seed cases on both.

Run: ``python benchmarks/bench_virtuoso.py [--kb] [--quick]`` (about 1-2 minutes on 2 busy
cores, half of it Virtuoso starting); writes ``benchmarks/results/virtuoso.json`` and prints a
Markdown table. Needs Debian's ``virtuoso-opensource-7-bin``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import httpx  # noqa: E402
from results_io import machine, write_results  # noqa: E402

from tests.virtuoso import VirtuosoServer, virtuoso_binaries  # noqa: E402

EX = "http://example.org/"
META = "http://taskkb.org/kb/meta"
DEFINE = "define sql:big-data-const 1 "


def triples(n: int, start: int = 0) -> str:
    return "\n".join(f"<{EX}n{i}> <{EX}next> <{EX}n{i + 1}> ." for i in range(start, start + n))


def save_shaped(graph: str, mark: str, n: int = 169, start: int = 0) -> str:
    """One write of the remote backend's shape: a structure's graph replaced, a new change mark."""
    return (f"DROP SILENT GRAPH <{graph}> ;\nINSERT DATA {{ GRAPH <{graph}> {{\n"
            f"{triples(n, start)}\n}} }} ;\n"
            f"DELETE WHERE {{ GRAPH <{META}> {{ <{META}> <{META}#change> ?o }} }} ;\n"
            f'INSERT DATA {{ GRAPH <{META}> {{ <{META}> <{META}#change> "{mark}" }} }}')


def timed_update(client: httpx.Client, url: str, text: str) -> tuple[float, int]:
    t = time.perf_counter()
    r = client.post(url, data={"update": text}, timeout=120)
    return time.perf_counter() - t, r.status_code


def insert_data(v: VirtuosoServer, client: httpx.Client, repeat: int) -> dict:
    out = {}
    for n in (250, 500, 1000, 2000):
        for name, prefix in (("default", ""), ("big_data_const", DEFINE)):
            times, status = [], 200
            for _ in range(repeat):
                body = f"DROP SILENT GRAPH <{EX}ins> ;\nINSERT DATA {{ GRAPH <{EX}ins> {{\n" \
                       f"{triples(n)}\n}} }}"
                dt, status = timed_update(client, v.update_url, prefix + body)
                if status != 200:
                    break
                times.append(dt)
            out[f"{n}_{name}"] = (statistics.median(times) if status == 200
                                  else f"refused ({status})")
    return out


def saves(v: VirtuosoServer, client: httpx.Client, repeat: int) -> dict:
    out = {}
    for name, prefix in (("default", ""), ("big_data_const", DEFINE)):
        times = []
        for k in range(repeat):
            dt, status = timed_update(client, v.update_url,
                                      prefix + save_shaped(f"{EX}s{k % 3}", f"{name}{k}"))
            assert status == 200, status
            times.append(dt)
        out[name] = statistics.median(times)
    return out


def concurrent(v: VirtuosoServer, writers: int, each: int) -> dict:
    out = {}
    for name, prefix in (("default", ""), ("big_data_const", DEFINE)):
        lat: list[float] = []
        codes: list[int] = []

        def work(w: int) -> None:
            with httpx.Client() as c:
                for k in range(each):
                    body = save_shaped(f"{EX}w{w}-{k % 3}", f"{w}-{k}", 150, w * 1000)
                    dt, status = timed_update(c, v.update_url, prefix + body)
                    lat.append(dt)
                    codes.append(status)
        threads = [threading.Thread(target=work, args=(w,)) for w in range(writers)]
        t = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        wall = time.perf_counter() - t
        r = httpx.post(v.query_url, headers={"Accept": "application/sparql-results+json"}, data={
            "query": f"SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH <{META}> {{ <{META}> "
                     f"<{META}#change> ?o }} }}"})
        marks = int(r.json()["results"]["bindings"][0]["n"]["value"])
        out[name] = {"wall_s": wall, "median_s": statistics.median(lat), "max_s": max(lat),
                     "ok": codes.count(200), "sent": len(codes), "change_marks_left": marks}
    return out


def gsp_put(v: VirtuosoServer, n: int = 20000) -> float:
    t = time.perf_counter()
    r = httpx.put(v.store_url, params={"graph": f"{EX}gsp"}, content=triples(n).encode(),
                  headers={"Content-Type": "application/n-triples"}, timeout=120)
    assert r.status_code in (200, 201), r.status_code
    return time.perf_counter() - t


def kb_side_by_side(v: VirtuosoServer) -> dict:
    """Open, save and load of the seed cases through the remote backend, Virtuoso and Oxigraph."""
    from kb import examples
    from kb.remote import RemoteKnowledgeBase
    from tests.oxigraph import OxigraphServer
    cases = [f() for _, f in sorted(examples.ALL.items())]
    out = {}
    v.clear()
    with OxigraphServer() as ox:
        for name, url, kw in (("virtuoso", v.url, v.endpoints), ("oxigraph", ox.url, {})):
            t = time.perf_counter()
            kb = RemoteKnowledgeBase.open(url, **kw)
            first = time.perf_counter() - t
            t = time.perf_counter()
            RemoteKnowledgeBase.open(url, **kw).close()
            second = time.perf_counter() - t
            save, load = [], []
            for case in cases:
                t = time.perf_counter()
                kb.save(case)
                save.append(time.perf_counter() - t)
            for case in cases:
                t = time.perf_counter()
                kb.load(case.label, kind="graph" if case.kind == "graph" else None)
                load.append(time.perf_counter() - t)
            kb.close()
            out[name] = {"first_open_s": first, "second_open_s": second,
                         "save_median_s": statistics.median(save),
                         "load_median_s": statistics.median(load)}
    return out


def ms(x) -> str:
    return f"{x * 1000:.0f} ms" if isinstance(x, float) else str(x)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kb", action="store_true", help="also time the remote backend on both")
    ap.add_argument("--quick", action="store_true", help="fewer repeats (a smoke run)")
    args = ap.parse_args(argv)
    if virtuoso_binaries() is None:
        print("Virtuoso is not installed (apt-get install virtuoso-opensource-7-bin)")
        return 1
    repeat = 1 if args.quick else 3
    results: dict = {"machine": machine()}
    with VirtuosoServer() as v, httpx.Client() as client:
        results["startup_s"] = v.startup_time
        results["insert_data"] = insert_data(v, client, repeat)
        results["save_shaped_169"] = saves(v, client, 3 if args.quick else 10)
        results["concurrent_8x10"] = concurrent(v, 8, 3 if args.quick else 10)
        results["gsp_put_20000_s"] = gsp_put(v)
        if args.kb:
            results["kb"] = kb_side_by_side(v)
    write_results("virtuoso", results)
    print(f"\nVirtuoso started in {results['startup_s']:.1f} s "
          f"(load {results['machine']['load_1min_at_start']})\n")
    print("| request | as the endpoint compiles it | with `define sql:big-data-const 1` |")
    print("| --- | --- | --- |")
    ins = results["insert_data"]
    for n in (250, 500, 1000, 2000):
        print(f"| INSERT DATA of {n:,} triples | {ms(ins[f'{n}_default'])} | "
              f"{ms(ins[f'{n}_big_data_const'])} |")
    s = results["save_shaped_169"]
    print(f"| a save of 169 triples (median) | {ms(s['default'])} | {ms(s['big_data_const'])} |")
    c = results["concurrent_8x10"]
    print("| 8 writers x 10 saves at once: wall, median, slowest, answered | " + " | ".join(
        f"{c[k]['wall_s']:.1f} s, {ms(c[k]['median_s'])}, {ms(c[k]['max_s'])}, "
        f"{c[k]['ok']}/{c[k]['sent']} ({c[k]['change_marks_left']} mark left)"
        for k in ("default", "big_data_const")) + " |")
    print(f"\nGraph Store PUT of 20,000 N-Triples: {results['gsp_put_20000_s']:.2f} s")
    if "kb" in results:
        print("\n| remote backend | first open | second open | save (median) | load (median) |")
        print("| --- | --- | --- | --- | --- |")
        for name, k in results["kb"].items():
            print(f"| {name} | {ms(k['first_open_s'])} | {ms(k['second_open_s'])} | "
                  f"{ms(k['save_median_s'])} | {ms(k['load_median_s'])} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
