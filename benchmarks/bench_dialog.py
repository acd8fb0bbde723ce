"""Dialog benchmark for issue 3 (teach by dialog): how long one utterance takes to handle.

Target (issue 3, "Speed"): an utterance is handled in < 10 ms. Measured for each KB size (number
of stored activities besides the seed tasks):

* ``hear``: :meth:`reasoning.dialog.Session.hear` alone, over the figs. 6, 7, 11, 12, 13
  transcripts (51 utterances; the repertoire lookups and the draft building included);
* ``hear+store``: the same plus applying each turn to the KB (``kb.save``), as the service does;
* ``open``: opening a session right after the KB changed (the session builds the repertoire
  index once; utterances then never rebuild it);
* ``deep``: one utterance appended to a task already holding N items (loops holding an
  if/otherwise, repeated): how the cost grows with task size -- each utterance snapshots the
  session and builds the stored draft, both O(items).

Run: ``python benchmarks/bench_dialog.py [--sizes 0,1000,10000] [--repeat 3]``; prints a table
and writes ``benchmarks/results/dialog.json``.

Issue 13 (the grammar): ``python benchmarks/bench_dialog.py --grammar [--stored 1000]``: parse
and apply (``Session.hear`` + ``apply_turn``, KB write included) of :data:`VARIED` -- teaching
utterances in varied wording -- with 1,000 stored activities; target p50 < 5 ms, p99 < 20 ms.
Measured twice: *cold* (the grammar's per-sentence cache cleared before every utterance: a
sentence never heard before) and *warm* (each sentence heard before, as when a teacher repeats
a phrase or a program replays a dialog). Each round teaches :data:`TAUGHT` anew (deleted before
the round, untimed). Every utterance's wall time and the process's CPU time are recorded (CPU
time leaves out the waiting for cores shared with other processes), with the load average.
The parsers and the table of fixed phrases are built (and each parser used once) per process
before timing, and the heap is then frozen (``gc.freeze``), as ``taskkb serve`` does. Writes
``benchmarks/results/dialog_grammar.json``.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kb import KnowledgeBase  # noqa: E402
from kb.structures import Task, TaskItem  # noqa: E402
from reasoning.dialog import Session  # noqa: E402


def transcripts():
    import importlib
    return importlib.import_module("service.scenarios.05_dialog").TRANSCRIPTS


def filler(kb, n: int) -> None:
    for i in range(n):
        kb.save(Task(f"filler task number {i}", [TaskItem("1", activity="say",
                                                          params={"text": f"hello {i}"})]))


def run_transcripts(kb, locations, store: bool) -> list[float]:
    from reasoning.dialog import apply_turn
    times = []
    for _, _, lines in transcripts():
        s = Session(kb, locations)
        for text, at in lines:
            t0 = time.perf_counter()
            turn = s.hear(text, at)
            if store:
                apply_turn(kb, turn)
            times.append(time.perf_counter() - t0)
        if not store:  # later figures need the earlier tasks
            apply_turn(kb, turn)
            for st in s.stack:
                kb.save(st.builder.build())
    return times


def deep(kb, locations, items: int) -> float:
    s = Session(kb, locations)
    s.hear("When I say deep task")
    for i in range(items):
        s.hear(["While Kevin is not here", "If you see Paul", f"say word {i}", "Otherwise",
                f"say other {i}", "before", f"say then {i}", "After that"][i % 8])
    t0 = time.perf_counter()
    for i in range(20):
        s.hear(f"say more {i}")
    return (time.perf_counter() - t0) / 20


#: one training's utterances in a teacher's own words (issue 13's benchmark)
VARIED = [
    "Let's learn to guard the lab", "First go to the door, next say hello and finally go to "
    "the AIBOs", "If you see Kevin, say 'Hi Kevin'. Otherwise, say 'Where is Kevin?' before "
    "sounding the alert", "until the door is closed, say please close the door",
    "whenever you see someone, sound the alert", "yes", "say hi three times",
    "no, I meant say hello there", "if the bowl is on the sink, say dishes",
    "otherwise say the table is set", "go to the QRIOs then say these are the QRIOs",
    "unless Kevin is here, go to the office", "After that", "come here",
    "could you please go to the lab center", "ask Kevin to talk about the QRIOs",
    "while there are dishes in the sink, say wash up", "after that say done",
    "if you are holding the cup, say careful", "Where was I?", "Thank you",
]


#: the task VARIED teaches
TAUGHT = "guard the lab"


def grammar_bench(stored: int, repeat: int) -> dict:
    from reasoning import grammar
    from reasoning.dialog import apply_turn
    from service.routes.dialog import world_locations
    locations = world_locations("lab")
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        with KnowledgeBase.open(Path(tmp) / "kb.sqlite3") as kb:
            filler(kb, stored)
            from kb import examples
            kb.save(examples.sound_the_alert())
            # built once per process (~1-2 s), not per utterance: the parsers, the pruners of
            # their rules (if this version has them) and the table of fixed phrases
            for start, lenient in (("start", False), ("start", True), ("cond", False)):
                grammar.parser(start, lenient)
                if hasattr(grammar, "pruner"):
                    grammar.pruner(start, lenient)
            grammar.fixed_phrases()
            # one parse with each: a lexer builds its scanner on first use (~0.1 s)
            grammar.readings("say hi then go to the door")
            grammar.readings("if the moon is blue, say hi", lenient=True)
            grammar.readings("the door is open", start="cond")
            # as `taskkb serve` does once its parsers are built (service/app.py, long_lived):
            # a full collection walks the parsers' ~100,000 objects, ~100 ms, in some utterance
            gc.freeze()
            for mode in ("cold", "warm"):
                if mode == "warm":  # every sentence heard once before
                    if kb.exists(TAUGHT):
                        kb.delete(TAUGHT)
                    s = Session(kb, locations)
                    for text in VARIED:
                        apply_turn(kb, s.hear(text, [9.1, 3.0] if text == "come here" else None))
                times, cpu = [], []
                for r in range(repeat):
                    if kb.exists(TAUGHT):  # every round teaches it anew (no "replace it?")
                        kb.delete(TAUGHT)
                    s = Session(kb, locations)
                    for n, text in enumerate(VARIED):
                        if mode == "cold":
                            grammar.parse_sentence.cache_clear()
                        t0, c0 = time.perf_counter(), time.process_time()
                        turn = s.hear(text, [9.1, 3.0] if text == "come here" else None)
                        apply_turn(kb, turn)
                        times.append(time.perf_counter() - t0)
                        cpu.append(time.process_time() - c0)
                out[mode] = {"n": len(times), **_percentiles(times, ""),
                             **_percentiles(cpu, "cpu_")}
    if hasattr(grammar, "pruner"):
        out["parse"] = parse_bench(repeat)
    return {"stored": stored, "load_average": [round(x, 2) for x in os.getloadavg()], **out}


def parse_bench(repeat: int) -> dict:
    """:func:`reasoning.grammar.readings` alone on :data:`VARIED`, cache cleared: the pruned
    parser and the whole grammar (the reference), call by call in the same seconds (CPU ms)."""
    from reasoning import grammar
    cpu = {"pruned": [], "whole_grammar": []}
    for _ in range(repeat):
        for text in VARIED:
            for name, prune in (("pruned", True), ("whole_grammar", False)):
                grammar.parse_sentence.cache_clear()
                c0 = time.process_time()
                grammar.readings(text, prune=prune)
                cpu[name].append(time.process_time() - c0)
    out = {name: _percentiles(t, "cpu_") for name, t in cpu.items()}
    out["ratio_total"] = round(sum(cpu["whole_grammar"]) / sum(cpu["pruned"]), 1)
    return out


def _percentiles(times: list[float], prefix: str) -> dict:
    """p50, p99 and max in ms (p99 of n values: the value at rank 0.99 n)."""
    t = sorted(times)
    return {f"{prefix}p50_ms": round(statistics.median(t) * 1000, 2),
            f"{prefix}p99_ms": round(t[min(len(t) - 1, int(len(t) * 0.99))] * 1000, 2),
            f"{prefix}max_ms": round(t[-1] * 1000, 2)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="0,1000,10000")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--grammar", action="store_true", help="issue 13's benchmark")
    ap.add_argument("--stored", type=int, default=1000)
    args = ap.parse_args()
    if args.grammar:
        row = grammar_bench(args.stored, args.repeat)
        print(json.dumps(row))
        out = ROOT / "benchmarks" / "results" / "dialog_grammar.json"
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(row, indent=1) + "\n")
        return
    from service.routes.dialog import world_locations
    locations = world_locations("lab")
    rows = []
    for size in [int(x) for x in args.sizes.split(",")]:
        with tempfile.TemporaryDirectory() as tmp:
            with KnowledgeBase.open(Path(tmp) / "kb.sqlite3") as kb:
                t0 = time.perf_counter()
                filler(kb, size)
                fill = time.perf_counter() - t0
                hear, both = [], []
                for _ in range(args.repeat):
                    hear += run_transcripts(kb, locations, store=False)
                    both += run_transcripts(kb, locations, store=True)
                kb.save(Task("one more", [TaskItem("1", activity="say",
                                                   params={"text": "x"})]))
                t0 = time.perf_counter()
                Session(kb, locations)
                opened = time.perf_counter() - t0
                row = {"stored": size, "fill_s": round(fill, 1),
                       "open_ms": round(opened * 1000, 1),
                       "hear_median_ms": round(statistics.median(hear) * 1000, 3),
                       "hear_p95_ms": round(sorted(hear)[int(len(hear) * 0.95)] * 1000, 3),
                       "hear_max_ms": round(max(hear) * 1000, 3),
                       "store_median_ms": round(statistics.median(both) * 1000, 3),
                       "store_p95_ms": round(sorted(both)[int(len(both) * 0.95)] * 1000, 3),
                       "deep": {n: round(deep(kb, locations, n) * 1000, 3)
                                for n in (10, 100, 500)}}
                rows.append(row)
                print(json.dumps(row), flush=True)
    out = ROOT / "benchmarks" / "results" / "dialog.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=1) + "\n")
    print("| stored activities | open a session (ms) | hear median / p95 / max (ms) | "
          "hear + kb.save median / p95 (ms) | one more utterance at 10 / 100 / 500 items (ms) |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        d = r["deep"]
        print(f"| {r['stored']} | {r['open_ms']} | {r['hear_median_ms']} / {r['hear_p95_ms']} / "
              f"{r['hear_max_ms']} | {r['store_median_ms']} / {r['store_p95_ms']} | "
              f"{d[10]} / {d[100]} / {d[500]} |")


if __name__ == "__main__":
    main()
