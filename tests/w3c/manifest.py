"""The W3C SPARQL 1.1 evaluation tests, read from their manifests.

The suite is a copy of ``w3c/rdf-tests`` ``sparql/sparql11/`` beside the repository
(``../shared/w3c-sparql11``). Each directory's ``manifest.ttl`` lists its tests in ``mf:entries``;
only ``dawgt:Approved`` query tests (``mf:QueryEvaluationTest``, ``mf:CSVResultFormatTest``) and update
tests (``mf:UpdateEvaluationTest``) are kept. The manifests are read with rdflib under the suite's
public address, so the IRIs the tests see (graph names, ``FROM <data.ttl>``) do not depend on where the
copy lives on disk.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field
from pathlib import Path

from rdflib import RDF, RDFS, Graph, Namespace, URIRef
from rdflib.collection import Collection

REPO = Path(__file__).resolve().parents[2]


def _find_suite() -> Path:
    """``$TASKKB_W3C_SUITE``, else ``../shared/w3c-sparql11`` beside the repository (a git worktree
    one level deeper also finds it)."""
    if os.environ.get("TASKKB_W3C_SUITE"):
        return Path(os.environ["TASKKB_W3C_SUITE"])
    candidates = [REPO.parent / "shared" / "w3c-sparql11", REPO.parent.parent / "shared" / "w3c-sparql11"]
    return next((c for c in candidates if c.is_dir()), candidates[0])


SUITE = _find_suite()
PUBLIC_BASE = "https://w3c.github.io/rdf-tests/sparql/sparql11/"

MF = Namespace("http://www.w3.org/2001/sw/DataAccess/tests/test-manifest#")
QT = Namespace("http://www.w3.org/2001/sw/DataAccess/tests/test-query#")
UT = Namespace("http://www.w3.org/2009/sparql/tests/test-update#")
DAWGT = Namespace("http://www.w3.org/2001/sw/DataAccess/tests/test-dawg#")

KINDS = {MF.QueryEvaluationTest: "query", MF.CSVResultFormatTest: "csv",
         MF.UpdateEvaluationTest: "update"}


@dataclass(frozen=True)
class Source:
    """One file of the suite: where it is on disk and the IRI the tests give it."""
    path: Path
    iri: str

    def read(self) -> bytes:
        return self.path.read_bytes()


@dataclass(frozen=True)
class W3CTest:
    """One Approved evaluation test. ``graphs`` are (graph IRI, file) pairs: a query test names a
    named graph by its file's IRI, an update test by the ``rdfs:label`` beside it."""
    id: str  # "<directory>/<local name>", e.g. "aggregates/agg01"
    kind: str  # "query", "csv" or "update"
    name: str
    action: Source  # the .rq or .ru file
    data: tuple[Source, ...] = ()
    graphs: tuple[tuple[str, Source], ...] = ()
    result: Source | None = None  # query tests: the expected results file
    result_data: tuple[Source, ...] = ()  # update tests: the expected default graph
    result_graphs: tuple[tuple[str, Source], ...] = field(default=())  # and named graphs


def _source(iri: URIRef) -> Source:
    text = str(iri)
    if not text.startswith(PUBLIC_BASE):
        raise ValueError(f"{text} is outside the suite")
    return Source(SUITE / text[len(PUBLIC_BASE):], text)


def _update_side(g: Graph, node) -> tuple[tuple[Source, ...], tuple[tuple[str, Source], ...]]:
    data = tuple(_source(d) for d in g.objects(node, UT.data))
    graphs = tuple(sorted(((str(g.value(gd, RDFS.label)), _source(g.value(gd, UT.graph)))
                           for gd in g.objects(node, UT.graphData)), key=lambda p: p[0]))
    return data, graphs


def read_manifest(path: Path) -> list[W3CTest]:
    directory = path.parent.name
    g = Graph().parse(path, format="turtle", publicID=f"{PUBLIC_BASE}{directory}/manifest.ttl")
    tests: list[W3CTest] = []
    for entries in g.objects(None, MF.entries):
        for node in Collection(g, entries):
            kind = KINDS.get(g.value(node, RDF.type))
            if kind is None or g.value(node, DAWGT.approval) != DAWGT.Approved:
                continue
            test_id = f"{directory}/{str(node).rsplit('#', 1)[-1]}"
            name = str(g.value(node, MF.name) or test_id)
            action, result = g.value(node, MF.action), g.value(node, MF.result)
            if kind == "update":
                data, graphs = _update_side(g, action)
                rdata, rgraphs = _update_side(g, result)
                tests.append(W3CTest(test_id, kind, name, _source(g.value(action, UT.request)),
                                     data, graphs, None, rdata, rgraphs))
            else:
                data = tuple(sorted((_source(d) for d in g.objects(action, QT.data)),
                                    key=lambda s: s.iri))
                graphs = tuple(sorted(((str(d), _source(d)) for d in g.objects(action, QT.graphData)),
                                      key=lambda p: p[0]))
                tests.append(W3CTest(test_id, kind, name, _source(g.value(action, QT.query)),
                                     data, graphs, _source(result)))
    return tests


@functools.cache
def approved_tests(suite: Path = SUITE) -> tuple[W3CTest, ...]:
    """Every Approved query and update evaluation test, manifest by manifest."""
    tests: list[W3CTest] = []
    for manifest in sorted(suite.glob("*/manifest.ttl")):
        tests.extend(read_manifest(manifest))
    return tuple(tests)
