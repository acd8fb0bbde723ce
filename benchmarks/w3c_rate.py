"""Conformance: the share of the W3C SPARQL 1.1 Approved query and update evaluation tests each
surface passes, on each backend (issue 12: >= 97% through kb and http on the embedded store and on
an Oxigraph server; Virtuoso's rate reported).

    python benchmarks/w3c_rate.py                 # every surface it can open, a table on stdout
    python benchmarks/w3c_rate.py --write         # and the table into docs/performance.md
    python benchmarks/w3c_rate.py --surfaces pyoxigraph,kb-embedded --failures

The harness is the pytest module's (tests/w3c/): the same runner, comparison and surfaces, so a
rate here is the rate CI sees. Surfaces: ``pyoxigraph`` and ``oxigraph-serve`` (references),
``kb-<backend>`` and ``http-<backend>`` with backend ``embedded`` (a KB directory),
``oxigraph`` (an ``oxigraph serve`` this script starts and stops) or ``virtuoso`` (``--virtuoso URL``,
a running server the caller provides).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tests.w3c.backends import (BACKENDS, REFERENCES, SERVER_REFERENCES,  # noqa: E402
                                SURFACE_KINDS, open_surface, store_api_merged)
from tests.w3c.manifest import SUITE, approved_tests  # noqa: E402
from tests.w3c.surfaces import run_test  # noqa: E402
from tests.w3c.test_w3c_sparql import KNOWN_FAILURES  # noqa: E402

PERFORMANCE = REPO / "docs" / "performance.md"
START, END = "<!-- w3c-rate:start -->", "<!-- w3c-rate:end -->"
ALL = (list(REFERENCES) + list(SERVER_REFERENCES)
       + [f"{k}-{b}" for k in SURFACE_KINDS for b in BACKENDS])


def measure(name: str, location, tests) -> dict:
    counts = {"query": [0, 0], "update": [0, 0]}
    failures = []
    t0 = time.perf_counter()
    with open_surface(name, location) as surface:
        for test in tests:
            why = run_test(surface, test)
            cell = counts["update" if test.kind == "update" else "query"]
            cell[0] += why is None
            cell[1] += 1
            if why is not None:
                failures.append((test.id, why.split("\n", 1)[0]))
    return {"surface": name, "counts": counts, "failures": failures,
            "seconds": time.perf_counter() - t0}


def _rate(cell) -> str:
    passed, total = cell
    return f"{passed}/{total} ({100 * passed / total:.1f}%)" if total else "-"


def table(results: list[dict]) -> str:
    lines = ["| surface | backend | query tests | update tests | unexpected failures | seconds |",
             "| --- | --- | --- | --- | --- | --- |"]
    for r in results:
        surface, _, backend = r["surface"].partition("-")
        if r["surface"] in REFERENCES or r["surface"] in SERVER_REFERENCES:
            surface, backend = r["surface"], "(reference)"
        unexpected = [i for i, _ in r["failures"] if i not in KNOWN_FAILURES]
        lines.append(f"| {surface} | {backend} | {_rate(r['counts']['query'])} | "
                     f"{_rate(r['counts']['update'])} | {len(unexpected)} | {r['seconds']:.1f} |")
    return "\n".join(lines)


def write_docs(results: list[dict], when: str) -> None:
    known = "\n".join(f"- `{i}`: {why}" for i, why in KNOWN_FAILURES.items())
    section = (f"{START}\n_Measured {when} by `python benchmarks/w3c_rate.py --write` "
               f"(suite: {len(approved_tests())} Approved tests, 178 query and 93 update)._\n\n"
               f"{table(results)}\n\n\"Unexpected\" failures are those outside the known list; the "
               f"known ones fail on every Oxigraph surface, for Oxigraph's reasons:\n\n"
               f"{known}\n{END}")
    text = PERFORMANCE.read_text()
    if START in text:
        text = re.sub(re.escape(START) + r".*?" + re.escape(END), lambda _: section, text,
                      flags=re.S)
    else:
        text = text.rstrip("\n") + (
            "\n\n## Conformance: the W3C SPARQL 1.1 evaluation tests (issue 12) -- "
            "`benchmarks/w3c_rate.py`\n\nThe Approved query and update evaluation tests of "
            "`../shared/w3c-sparql11/`, run by the harness of `tests/w3c/` (how answers are "
            "compared: `docs/conformance.md`). Target: >= 97% of each through `kb` and `http` on "
            "the embedded store and on an Oxigraph server.\n\n" + section + "\n")
    PERFORMANCE.write_text(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--surfaces", default=",".join(ALL), help="comma-separated, default: all")
    ap.add_argument("--virtuoso", metavar="URL", help="a running Virtuoso for *-virtuoso")
    ap.add_argument("--write", action="store_true", help="update docs/performance.md")
    ap.add_argument("--failures", action="store_true", help="list every failing test")
    args = ap.parse_args(argv)
    if not SUITE.is_dir():
        print(f"no W3C suite at {SUITE} (set TASKKB_W3C_SUITE)", file=sys.stderr)
        return 2
    tests = approved_tests()
    results = []
    with ExitStack() as stack:
        oxigraph_url = None
        for name in args.surfaces.split(","):
            location = None
            if name in SERVER_REFERENCES:
                if not args.virtuoso:
                    print(f"{name}: skipped, no --virtuoso URL")
                    continue
                location = args.virtuoso
            elif name not in REFERENCES:
                if not store_api_merged():
                    print(f"{name}: skipped, the store API (KnowledgeBase.graph_put) is not merged yet")
                    continue
                backend = name.split("-", 1)[1]
                if backend == "embedded":
                    location = Path(stack.enter_context(tempfile.TemporaryDirectory())) / "kb"
                elif backend == "oxigraph":
                    from service.oxigraph_server import OxigraphServer
                    if oxigraph_url is None:
                        oxigraph_url = stack.enter_context(OxigraphServer()).url
                    location = oxigraph_url
                elif backend == "virtuoso":
                    if not args.virtuoso:
                        print(f"{name}: skipped, no --virtuoso URL")
                        continue
                    location = args.virtuoso
            r = measure(name, location, tests)
            results.append(r)
            print(f"{name}: queries {_rate(r['counts']['query'])}, updates "
                  f"{_rate(r['counts']['update'])} in {r['seconds']:.1f} s", flush=True)
            if args.failures:
                for test_id, why in r["failures"]:
                    mark = "known" if test_id in KNOWN_FAILURES else "NEW"
                    print(f"    {mark} {test_id}: {why[:160]}")
    print()
    print(table(results))
    if args.write and results:
        write_docs(results, time.strftime("%Y-%m-%d"))
        print(f"\nwritten to {PERFORMANCE.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
