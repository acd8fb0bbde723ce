"""The W3C harness itself: it compares answers as the suite's runners do, and it notices the
wrong answers issue 12 lists (decimal sums as doubles, a misordered ORDER BY, an update that does
nothing, a graph the update should not have made). A harness that passed everything would be worth
nothing, so each check runs a real test of the suite on pyoxigraph with one fault put in."""

from __future__ import annotations

import pytest
from rdflib import BNode, Graph, Literal, URIRef

from tests.w3c.manifest import SUITE, approved_tests
from tests.w3c.results import (Solutions, _order_keys, compare, literal, parse_srx, parse_tsv)
from tests.w3c.surfaces import PyoxigraphSurface, has_dataset_clause, run_test

pytestmark = pytest.mark.w3c

XSD_ = "http://www.w3.org/2001/XMLSchema#"  # strings: rdflib's XSD namespace warns when pytest inspects it
DECIMAL, DOUBLE, INTEGER = XSD_ + "decimal", XSD_ + "double", XSD_ + "integer"
A, B = URIRef("http://example.org/a"), URIRef("http://example.org/b")


def sols(*rows, names=("x", "y")) -> Solutions:
    return Solutions(list(names), [dict(zip(names, r)) for r in rows])


def test_numeric_literals_compare_by_value_within_one_datatype():
    dec = lambda lex: literal(lex, datatype=DECIMAL)  # noqa: E731
    assert compare(sols((A, dec("1.0"))), sols((A, dec("1")))) is None
    assert compare(sols((A, dec("2"))), sols((A, literal("2", datatype=INTEGER)))) is not None
    assert compare(sols((A, dec("2.0"))), sols((A, literal("2.0E0", datatype=DOUBLE)))) \
        is not None
    # a simple literal is an xsd:string; a language tag is not
    assert compare(sols((A, literal("x", datatype=XSD_ + "string"))), sols((A, Literal("x")))) is None
    assert compare(sols((A, Literal("x", lang="en"))), sols((A, Literal("x")))) is not None


def test_lexical_forms_are_kept():
    assert str(literal("01", datatype=INTEGER)) == "01"
    assert str(literal("2002-10-10T17:00:00Z", datatype=XSD_ + "dateTime")) == "2002-10-10T17:00:00Z"


def test_solutions_are_a_multiset_with_blank_nodes_matched_by_a_bijection():
    assert compare(sols((A, B), (A, B)), sols((A, B))) is not None  # duplicates count
    x, y, p, q = BNode("x"), BNode("y"), BNode("p"), BNode("q")
    assert compare(sols((x, x), (y, A)), sols((q, A), (p, p))) is None
    assert compare(sols((x, x)), sols((p, q))) is not None  # one node cannot become two
    assert compare(sols((x, A), (x, B)), sols((p, A), (q, B))) is not None  # nor two one


def test_order_is_checked_on_the_outermost_order_by_only():
    assert _order_keys("SELECT * { { SELECT ?x { ?x ?p ?o } ORDER BY ?x } }") is None
    assert _order_keys("SELECT ?x ?y { ?x ?p ?y } ORDER BY DESC(?y) ?x LIMIT 2") == ["y", "x"]
    assert _order_keys('SELECT * { ?x ?p "ORDER BY ?z" }') is None
    ordered = "SELECT ?x ?y { } ORDER BY ?x"
    one, two = (A, Literal("1")), (B, Literal("2"))
    assert compare(sols(two, one), sols(one, two), ordered) is not None
    assert compare(sols(two, one), sols(one, two), "SELECT ?x ?y { }") is None
    # rows that tie on the keys may come in any order
    tie1, tie2 = (A, Literal("1")), (A, Literal("2"))
    assert compare(sols(tie2, tie1), sols(tie1, tie2), ordered) is None


def test_empty_result_rows_are_kept():
    srx = (b"<sparql xmlns='http://www.w3.org/2005/sparql-results#'><head><variable name='x'/>"
           b"</head><results><result/><result/></results></sparql>")
    assert len(parse_srx(srx).rows) == 2


def test_tsv_terms():
    answer = parse_tsv(b'?x\t?y\n<http://example.org/a>\t"a\\tb"@en\n_:b\t-1.5e3\n\t4\n')
    assert answer.rows == [{"x": A, "y": Literal("a\tb", lang="en")},
                           {"x": BNode("b"), "y": literal("-1.5e3", datatype=DOUBLE)},
                           {"y": literal("4", datatype=INTEGER)}]


def test_a_dataset_clause_is_told_from_a_string():
    assert has_dataset_clause("SELECT * FROM <data.ttl> { ?s ?p ?o }")
    assert has_dataset_clause("SELECT * FROM NAMED :g { }")
    assert not has_dataset_clause('SELECT * { ?s ?p "FROM <x>" }')


# -------------------------------------------------------------------------------------------
# Faults put into a correct engine must show

needs_suite = pytest.mark.skipif(not SUITE.is_dir(), reason=f"no W3C suite at {SUITE}")


def _tests(*ids):
    by_id = {t.id: t for t in approved_tests()}
    return [by_id[i] for i in ids]


class DecimalsAsDoubles(PyoxigraphSurface):
    def query(self, text, default_graphs, named_graphs):
        answer = super().query(text, default_graphs, named_graphs)
        if isinstance(answer, Solutions):
            for row in answer.rows:
                for k, v in row.items():
                    if isinstance(v, Literal) and str(v.datatype) == DECIMAL:
                        row[k] = literal(repr(float(v)), datatype=DOUBLE)
        return answer


class Reversed(PyoxigraphSurface):
    def query(self, text, default_graphs, named_graphs):
        answer = super().query(text, default_graphs, named_graphs)
        if isinstance(answer, Solutions):
            answer.rows.reverse()
        return answer


class UpdatesIgnored(PyoxigraphSurface):
    def update(self, text):
        pass


class StrayGraph(PyoxigraphSurface):
    def dump(self):
        out = super().dump()
        out["http://example.org/stray"] = Graph()
        out["http://example.org/stray"].add((A, A, A))
        return out


@needs_suite
@pytest.mark.parametrize("surface, ids", [
    (DecimalsAsDoubles, ["aggregates/agg-sum-01", "aggregates/agg-avg-01", "functions/abs01"]),
    (Reversed, ["csv-tsv-res/tsv01", "property-path/pp16", "subquery/subquery13"]),
    (UpdatesIgnored, ["delete/dawg-delete-01", "add/add01", "drop/dawg-drop-all-01"]),
    (StrayGraph, ["basic-update/insert-data-spo1", "clear/dawg-clear-default-01"]),
], ids=["decimals-as-doubles", "order-reversed", "updates-ignored", "stray-graph"])
def test_a_fault_fails_the_tests_it_concerns(surface, ids):
    tests = _tests(*ids)
    assert all(run_test(PyoxigraphSurface(), t) is None for t in tests)  # the tests pass untouched
    faulty = surface()
    assert all(run_test(faulty, t) is not None for t in tests)
