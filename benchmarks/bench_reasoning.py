"""Benchmarks for the reasoning layer (issue: reasoning over the ontology, seed 003).

Measured side by side in one run, medians of repeated timings:

* Wu-Palmer on synthetic taxonomies of 1k / 10k (/ 100k) classes: ours (precomputed ancestor
  distances) vs a networkx lowest-common-ancestor baseline vs a plain parent walk; and one class
  against all vertices of a 1,000-vertex graph (target < 5 ms), ours vs the LCA baseline;
* task-graph learning: demonstrations per second into the stored graph (target >= 1,000/s),
  batched in one transaction and one by one (one commit each);
* task inference p50 on a graph learned from 10,000 demonstrations over 1,000 activities
  (target < 20 ms);
* task-graph growth (issue 7): learning and inference as the graph grows from 1,000 to
  100,000 demonstrations over 1,000 activities -- per-demonstration cost at each size, the
  total time to learn that many, inference p50; medians over independent runs;
* repertoire lookup p50 with 100,000 stored activities (target < 1 ms), exact and near miss.

    python benchmarks/bench_reasoning.py            # full run (about 12 minutes)
    python benchmarks/bench_reasoning.py --quick    # small sizes, seconds
    python benchmarks/bench_reasoning.py --only growth   # one part (kept with the others)
Writes ``benchmarks/results/reasoning.json``; ``--only`` replaces just the parts it ran.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import networkx as nx  # noqa: E402

from kb import KnowledgeBase  # noqa: E402
from reasoning.repertoire import Repertoire  # noqa: E402
from reasoning.similarity import similarity_in, similarity_values  # noqa: E402
from reasoning.task_graph import learn_demonstrations  # noqa: E402
from reasoning.task_inference import GraphIndex, infer  # noqa: E402
from reasoning.taxonomy import build_taxonomy, taxonomy  # noqa: E402


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def random_tree(n: int, rng: random.Random, branching: int = 6) -> dict[str, tuple[str, ...]]:
    """A taxonomy of n classes: each class below a random earlier one (bounded fan-out)."""
    parents = {"C0": ()}
    names = ["C0"]
    for i in range(1, n):
        p = names[rng.randrange(max(1, (i - 1) // branching), i)] if i > branching else "C0"
        name = f"C{i}"
        parents[name] = (p,)
        names.append(name)
    return parents


def wu_palmer_lca(g: nx.DiGraph, depth: dict, a: str, b: str) -> float:
    """Baseline: networkx's lowest common ancestor, then eq. 1."""
    c = nx.lowest_common_ancestor(g, a, b)
    dc = depth[c]
    da = nx.shortest_path_length(g, c, a)
    db = nx.shortest_path_length(g, c, b)
    return 2 * dc / (da + db + 2 * dc) if dc else 0.0


def wu_palmer_walk(parents: dict, a: str, b: str) -> float:
    """Baseline: walk a's parents into a dict, then walk b's up until it meets one."""
    dist_a, node, d = {}, a, 0
    while True:
        dist_a[node] = d
        if not parents[node]:
            break
        node, d = parents[node][0], d + 1
    node, d = b, 0
    while node not in dist_a:
        node, d = parents[node][0], d + 1
    depth, x = 0, node
    while parents[x]:
        x, depth = parents[x][0], depth + 1
    return 2 * depth / (dist_a[node] + d + 2 * depth) if depth else 0.0


def bench_similarity(sizes: list[int], rng: random.Random) -> list[dict]:
    out = []
    for n in sizes:
        parents = random_tree(n, rng)
        t0 = time.perf_counter()
        tax = build_taxonomy(parents)
        build = time.perf_counter() - t0
        names = list(parents)
        pairs = [(rng.choice(names), rng.choice(names)) for _ in range(2000)]
        g = nx.DiGraph([(p[0], c) for c, p in parents.items() if p])
        per_ours = median_time(lambda: [similarity_in(tax, a, b) for a, b in pairs], 5) / len(pairs)
        per_walk = median_time(lambda: [wu_palmer_walk(parents, a, b) for a, b in pairs], 5) \
            / len(pairs)
        lca_pairs = pairs[:30]
        per_lca = median_time(lambda: [wu_palmer_lca(g, tax.depth, a, b) for a, b in lca_pairs],
                              3) / len(lca_pairs)
        for a, b in lca_pairs[:10]:  # same answers
            assert abs(similarity_in(tax, a, b).value - wu_palmer_lca(g, tax.depth, a, b)) < 1e-9
        vertices = rng.sample(names, min(1000, n))
        q = rng.choice(names)
        one_vs_all = median_time(lambda: similarity_values(tax, q, vertices), 7)
        one_vs_all_lca = median_time(lambda: [wu_palmer_lca(g, tax.depth, q, v)
                                              for v in vertices[:20]], 3) * len(vertices) / 20
        row = {"classes": n, "build_s": build, "ours_us": per_ours * 1e6,
               "walk_us": per_walk * 1e6, "networkx_lca_us": per_lca * 1e6,
               "lca_over_ours": per_lca / per_ours, "walk_over_ours": per_walk / per_ours,
               "one_vs_1000_ms": one_vs_all * 1e3, "one_vs_1000_lca_ms": one_vs_all_lca * 1e3}
        out.append(row)
        print(f"Wu-Palmer {n:>7} classes: ours {row['ours_us']:.2f} us, parent walk "
              f"{row['walk_us']:.2f} us ({row['walk_over_ours']:.1f}x), networkx LCA "
              f"{row['networkx_lca_us']:.0f} us ({row['lca_over_ours']:.0f}x); one vs "
              f"{len(vertices)} vertices {row['one_vs_1000_ms']:.2f} ms (LCA "
              f"{row['one_vs_1000_lca_ms']:.0f} ms); tables built in {build:.2f} s", flush=True)
    return out


def activity_kb(kb, n_activities: int) -> list[str]:
    """Add n activity classes below tk:Activity (in a 2-level tree) through SPARQL."""
    groups = max(1, n_activities // 20)
    triples = []
    names = []
    for gi in range(groups):
        triples.append(f"tk:Group{gi} a owl:Class ; rdfs:subClassOf tk:Activity .")
    for i in range(n_activities):
        names.append(f"Act{i}")
        triples.append(f"tk:Act{i} a owl:Class ; rdfs:subClassOf tk:Group{i % groups} .")
    kb.sparql("INSERT DATA { " + " ".join(triples) + " }")
    return names


def demos_over(names: list[str], n: int, rng: random.Random, length: int = 6) -> list[list]:
    out = []
    hubs = names[: max(5, len(names) // 10)]
    for _ in range(n):
        seq = [rng.choice(hubs)]
        for _ in range(length - 1):
            seq.append(rng.choice(hubs) if rng.random() < 0.5 else rng.choice(names))
        out.append([{"activity": a, "properties": {"IsInHand": i % 2 == 0}}
                    for i, a in enumerate(seq)])
    return out


def bench_learning_and_inference(n_acts: int, n_demos: int, rng: random.Random) -> dict:
    with tempfile.TemporaryDirectory() as tmp, KnowledgeBase.open(Path(tmp) / "kb") as kb:
        names = activity_kb(kb, n_acts)
        demos = demos_over(names, n_demos, rng)
        t = time.perf_counter()
        batch = 500
        for i in range(0, len(demos), batch):
            learn_demonstrations(kb, "big", demos[i:i + batch])
        batched = len(demos) / (time.perf_counter() - t)
        extra = demos_over(names, 200, rng)
        t = time.perf_counter()
        for d in extra:
            learn_demonstrations(kb, "big", [d])
        single = len(extra) / (time.perf_counter() - t)
        graph = kb.load("big", kind="graph")
        tax = taxonomy(kb)
        idx = GraphIndex(graph)
        timings = []
        for _ in range(50):
            key, stop = rng.choice(names), rng.choice(names)
            t = time.perf_counter()
            try:
                infer(tax, graph, key, stop, index=idx)
            except Exception:  # no path between two random rare activities is fine
                pass
            timings.append(time.perf_counter() - t)
        row = {"activities": n_acts, "demonstrations": n_demos + len(extra),
               "vertices": len(graph.vertices), "transitions": len(graph.transitions),
               "learn_batched_per_s": batched, "learn_one_by_one_per_s": single,
               "infer_p50_ms": statistics.median(timings) * 1e3,
               "infer_p95_ms": sorted(timings)[int(0.95 * len(timings))] * 1e3}
        print(f"Task graph {n_acts} activities / {row['demonstrations']} demonstrations: learn "
              f"{batched:.0f}/s batched, {single:.0f}/s one commit each; graph "
              f"{row['vertices']} vertices, {row['transitions']} transitions; inference p50 "
              f"{row['infer_p50_ms']:.2f} ms, p95 {row['infer_p95_ms']:.2f} ms", flush=True)
        return row


def bench_task_graph_growth(sizes: list[int], n_acts: int, runs: int, batch: int = 500,
                            inferences: int = 50, repeat_upto: int | None = None) -> list[dict]:
    """Cost against graph size: ``runs`` independent runs, each learning one stream of
    ``max(sizes)`` demonstrations in batches of ``batch`` (as ``POST .../demonstrations``
    with many does) and stopping at every size to time inference on the graph so far.
    With ``repeat_upto`` only the first run goes past that size (the largest sizes cost the
    most; each row says how many runs its medians are over).

    Per size: ``learn_total_s`` (from an empty graph to that many demonstrations),
    ``learn_per_demo_us`` (the batches just before that size, so the cost *at* that size),
    ``infer_p50_ms`` (random key/stop pairs; an unreachable pair counts, it does the whole
    search). Each figure is the median over the runs."""
    per_run: list[list[dict]] = []
    for run in range(runs):
        rng = random.Random(100 + run)
        rows = []
        with tempfile.TemporaryDirectory() as tmp, \
                KnowledgeBase.open(Path(tmp) / "kb") as kb:
            names = activity_kb(kb, n_acts)
            mine = [n for n in sizes if run == 0 or repeat_upto is None or n <= repeat_upto]
            demos = demos_over(names, max(mine), rng)
            tax = taxonomy(kb)
            total, batch_times, done = 0.0, [], 0
            for size in mine:
                while done < size:
                    chunk = demos[done:min(size, done + batch)]
                    t = time.perf_counter()
                    graph = learn_demonstrations(kb, "growth", chunk)
                    dt = time.perf_counter() - t
                    total += dt
                    batch_times.append(dt / len(chunk))
                    done += len(chunk)
                recent = batch_times[-4:]
                t = time.perf_counter()
                idx = GraphIndex(graph)
                index_s = time.perf_counter() - t
                timings, unreachable = [], 0
                for _ in range(inferences):
                    key, stop = rng.choice(names), rng.choice(names)
                    t = time.perf_counter()
                    try:
                        infer(tax, graph, key, stop, index=idx)
                    except Exception:  # no path between two rare activities: still timed
                        unreachable += 1
                    timings.append(time.perf_counter() - t)
                timings.sort()
                rows.append({"demonstrations": size, "vertices": len(graph.vertices),
                             "transitions": len(graph.transitions), "learn_total_s": total,
                             "learn_per_demo_us": statistics.median(recent) * 1e6,
                             "index_build_ms": index_s * 1e3,
                             "infer_p50_ms": statistics.median(timings) * 1e3,
                             "infer_p95_ms": timings[int(0.95 * len(timings))] * 1e3,
                             "unreachable": unreachable})
                print(f"  run {run + 1}/{runs}: {size:>7} demonstrations, "
                      f"{len(graph.transitions)} transitions: learned in {total:.1f} s "
                      f"({rows[-1]['learn_per_demo_us']:.0f} us/demonstration now), inference "
                      f"p50 {rows[-1]['infer_p50_ms']:.2f} ms", flush=True)
        per_run.append(rows)
    out = []
    for i, size in enumerate(sizes):
        at = [rows[i] for rows in per_run if i < len(rows)]
        row = {"demonstrations": size, "activities": n_acts, "runs": len(at)}
        for k in at[0]:
            if k != "demonstrations":
                row[k] = statistics.median(r[k] for r in at)
        out.append(row)
        print(f"Task graph growth {size:>7} demonstrations ({row['transitions']:.0f} "
              f"transitions): learn {row['learn_total_s']:.2f} s total, "
              f"{row['learn_per_demo_us']:.0f} us per demonstration; inference p50 "
              f"{row['infer_p50_ms']:.2f} ms, p95 {row['infer_p95_ms']:.2f} ms "
              f"(medians of {len(at)} runs)", flush=True)
    return out


def bench_sandwich_learning(copies: int) -> dict:
    """Learning rate on realistic data: the seed-003 sandwich demonstrations repeated (mostly
    weight updates of existing transitions, as a growing data set of one domain gives)."""
    from kb import examples
    demos = examples.sandwich_demonstrations() * copies
    with tempfile.TemporaryDirectory() as tmp, KnowledgeBase.open(Path(tmp) / "kb") as kb:
        t = time.perf_counter()
        for i in range(0, len(demos), 500):
            learn_demonstrations(kb, "sandwich", demos[i:i + 500])
        rate = len(demos) / (time.perf_counter() - t)
    print(f"Sandwich demonstrations x{copies} ({len(demos)}): learn {rate:.0f}/s batched",
          flush=True)
    return {"demonstrations": len(demos), "learn_batched_per_s": rate}


def bench_repertoire(n: int, rng: random.Random) -> dict:
    words = ["patrol", "lab", "give", "tour", "set", "table", "clear", "sort", "orange", "wipe",
             "plate", "deliver", "box", "visit", "targets", "sound", "alert", "fetch", "cup",
             "water", "plants", "open", "door", "kitchen", "clean", "floor", "robot", "talk"]
    labels = {" ".join(rng.choice(words) for _ in range(rng.randint(2, 5))) + f" {i}"
              for i in range(n)}
    entries = [(lb, "task") for lb in labels]
    t = time.perf_counter()
    rep = Repertoire(entries)
    build = time.perf_counter() - t
    sample = rng.sample(sorted(labels), 200)
    exact = [median_time(lambda q=q: rep.lookup(q), 3) for q in sample]
    typos = [q[:3] + q[4:] for q in sample]
    near = [median_time(lambda q=q: rep.lookup(q), 3) for q in typos]
    found = sum(1 for q, t in zip(sample, typos) if (rep.lookup(t) or [None])[0] is not None
                and rep.lookup(t)[0].label == q) / len(sample)
    row = {"activities": n, "build_s": build, "exact_p50_ms": statistics.median(exact) * 1e3,
           "near_miss_top1": found,
           "near_miss_p50_ms": statistics.median(near) * 1e3,
           "near_miss_p95_ms": sorted(near)[int(0.95 * len(near))] * 1e3}
    print(f"Repertoire {n} activities: exact lookup p50 {row['exact_p50_ms']:.3f} ms, near miss "
          f"p50 {row['near_miss_p50_ms']:.3f} ms (p95 {row['near_miss_p95_ms']:.3f}, right label "
          f"first for {found:.0%} of one-letter typos); index "
          f"built in {build:.2f} s", flush=True)
    return row


PARTS = ("similarity", "task_graph", "growth", "sandwich", "repertoire")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", help=f"comma-separated parts to run: {', '.join(PARTS)}")
    args = ap.parse_args(argv)
    only = set(args.only.split(",")) if args.only else set(PARTS)
    if only - set(PARTS):
        ap.error(f"unknown part(s) {', '.join(sorted(only - set(PARTS)))}; one of {PARTS}")
    rng = random.Random(7)
    sizes = [1000, 2000] if args.quick else [1000, 10000, 100000]
    results: dict = {"machine": {"python": platform.python_version(),
                                 "platform": platform.platform(), "cpu": _cpu(),
                                 "nproc": os.cpu_count()}}
    if "similarity" in only:
        results["similarity"] = bench_similarity(sizes, rng)
    if "task_graph" in only:
        results["task_graph"] = bench_learning_and_inference(100 if args.quick else 1000,
                                                             500 if args.quick else 10000, rng)
    if "growth" in only:
        results["task_graph_growth"] = bench_task_graph_growth(
            [300, 1000, 3000] if args.quick else [1000, 3000, 10000, 30000, 100000],
            100 if args.quick else 1000, 2 if args.quick else 3,
            batch=100 if args.quick else 500, repeat_upto=None if args.quick else 10000)
    if "sandwich" in only:
        results["sandwich_learning"] = bench_sandwich_learning(20 if args.quick else 1000)
    if "repertoire" in only:
        results["repertoire"] = bench_repertoire(2000 if args.quick else 100000, rng)
    out = ROOT / "benchmarks" / "results" / "reasoning.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.only and out.exists():  # keep the parts this run did not measure
        try:
            results = {**json.loads(out.read_text()), **results}
        except ValueError:
            pass
    out.write_text(json.dumps(results, indent=1))
    print(f"wrote {out}")
    return 0


def _cpu() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


if __name__ == "__main__":
    sys.exit(main())
