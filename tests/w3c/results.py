"""Expected and actual answers of the W3C tests, and how two answers are compared.

An answer is a :class:`Solutions` (SELECT), a ``bool`` (ASK) or an rdflib ``Graph`` (CONSTRUCT,
DESCRIBE, and each graph of an update's dataset). Terms are rdflib terms built with
``normalize=False``: rdflib would otherwise rewrite lexical forms ("01" to "1", "Z" to "+00:00") and
hide what the engine returned.

Comparison follows what the suite's runners do (SPARQL 1.1 Query, section 20 "Conformance", and the
suite's README): solutions are a multiset, blank nodes match by a bijection, typed numeric and boolean
literals of one datatype compare by value ("1.0"^^xsd:decimal is "1"^^xsd:decimal, not
"1"^^xsd:integer), a simple literal is an ``xsd:string``, language tags ignore case, and row order is
checked only on the keys of the query's outermost ORDER BY. Graphs compare by rdflib's isomorphism
after the same literal canonicalisation. CSV answers (``mf:CSVResultFormatTest``) compare cell by cell
as text, since CSV keeps no datatypes.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation

import pyoxigraph as ox
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.compare import isomorphic
from rdflib.namespace import XSD

Term = URIRef | BNode | Literal


@dataclass
class Solutions:
    """A SELECT answer: the projected variable names and the rows (variable -> term; unbound
    variables are absent)."""
    vars: list[str]
    rows: list[dict[str, Term]] = field(default_factory=list)


Answer = Solutions | bool | Graph

# ---------------------------------------------------------------------------------------------
# Terms

_STRING = {None, XSD.string}
_INTEGERS = {XSD[n] for n in ("integer", "int", "long", "short", "byte", "nonNegativeInteger",
                              "positiveInteger", "negativeInteger", "nonPositiveInteger",
                              "unsignedLong", "unsignedInt", "unsignedShort", "unsignedByte")}
_FLOATS = {XSD.float, XSD.double}


def literal(lexical: str, lang: str | None = None, datatype: str | None = None) -> Literal:
    """An rdflib literal that keeps the lexical form as given."""
    if lang:
        return Literal(lexical, lang=lang, normalize=False)
    if datatype in (None, str(XSD.string)):
        return Literal(lexical, normalize=False)
    return Literal(lexical, datatype=URIRef(datatype), normalize=False)


def from_oxigraph(term) -> Term | None:
    """An rdflib term for a pyoxigraph term (None stays None)."""
    if term is None:
        return None
    if isinstance(term, ox.NamedNode):
        return URIRef(term.value)
    if isinstance(term, ox.BlankNode):
        return BNode(term.value)
    if isinstance(term, ox.Literal):
        return literal(term.value, term.language, term.datatype.value)
    raise TypeError(f"unsupported term {term!r}")


def _canonical_lexical(lexical: str, datatype: URIRef) -> str | None:
    text = lexical.strip()
    try:
        if datatype in _INTEGERS:
            return str(int(text))
        if datatype == XSD.decimal:
            d = Decimal(text)
            return f"{int(d)}.0" if d == d.to_integral_value() else format(d.normalize(), "f")
        if datatype in _FLOATS:
            f = float({"INF": "inf", "-INF": "-inf", "+INF": "inf"}.get(text, text))
            return "NaN" if math.isnan(f) else repr(f)
        if datatype == XSD.boolean:
            return {"1": "true", "true": "true", "0": "false", "false": "false"}.get(text)
    except (ValueError, InvalidOperation):
        return None
    return None


def canonical(term: Term | None) -> Term | None:
    """The term the comparison uses: numeric and boolean literals in their canonical lexical form
    (an ill-typed literal stays as it is), ``xsd:string`` as a simple literal, lower-case languages."""
    if not isinstance(term, Literal):
        return term
    if term.language:
        return Literal(str(term), lang=term.language.lower(), normalize=False)
    if term.datatype in _STRING:
        return Literal(str(term), normalize=False)
    lexical = _canonical_lexical(str(term), term.datatype)
    return Literal(str(term) if lexical is None else lexical, datatype=term.datatype,
                   normalize=False)


# ---------------------------------------------------------------------------------------------
# Reading answers

_SRX = "{http://www.w3.org/2005/sparql-results#}"
_XML_LANG = "{http://www.w3.org/XML/1998/namespace}lang"


def parse_srx(data: bytes) -> Solutions | bool:
    """SPARQL Query Results XML. Written by hand: rdflib's parser drops empty ``<result/>`` rows."""
    root = ET.fromstring(data)
    boolean = root.find(f"{_SRX}boolean")
    if boolean is not None:
        return boolean.text.strip() == "true"
    head = root.find(f"{_SRX}head")
    names = [v.get("name") for v in head.findall(f"{_SRX}variable")] if head is not None else []
    rows = []
    results = root.find(f"{_SRX}results")
    for result in (results.findall(f"{_SRX}result") if results is not None else []):
        row = {}
        for binding in result.findall(f"{_SRX}binding"):
            value = next(iter(binding))
            tag = value.tag[len(_SRX):]
            if tag == "uri":
                row[binding.get("name")] = URIRef((value.text or "").strip())
            elif tag == "bnode":
                row[binding.get("name")] = BNode((value.text or "").strip())
            else:
                row[binding.get("name")] = literal(value.text or "", value.get(_XML_LANG),
                                                   value.get("datatype"))
        rows.append(row)
    return Solutions(names, rows)


def _json_term(value: dict) -> Term:
    kind = value["type"]
    if kind == "uri":
        return URIRef(value["value"])
    if kind == "bnode":
        return BNode(value["value"])
    return literal(value["value"], value.get("xml:lang"), value.get("datatype"))


def parse_srj(data: bytes) -> Solutions | bool:
    """SPARQL 1.1 Query Results JSON."""
    doc = json.loads(data)
    if "boolean" in doc:
        return bool(doc["boolean"])
    rows = [{k: _json_term(v) for k, v in b.items()} for b in doc.get("results", {}).get("bindings", [])]
    return Solutions(list(doc.get("head", {}).get("vars", [])), rows)


_TSV_NUMBER = [(re.compile(r"[+-]?\d+$"), XSD.integer),
               (re.compile(r"[+-]?\d*\.\d+$"), XSD.decimal),
               (re.compile(r"[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?\d+$"), XSD.double)]
_ESCAPES = {"t": "\t", "b": "\b", "n": "\n", "r": "\r", "f": "\f", '"': '"', "'": "'", "\\": "\\"}


def _unescape(text: str) -> str:
    def one(m: re.Match) -> str:
        s = m.group(0)
        if s[1] in "uU":
            return chr(int(s[2:], 16))
        return _ESCAPES[s[1]]
    return re.sub(r"\\(u[0-9A-Fa-f]{4}|U[0-9A-Fa-f]{8}|.)", one, text)


def _tsv_term(cell: str) -> Term | None:
    if cell == "":
        return None
    if cell.startswith("<") and cell.endswith(">"):
        return URIRef(cell[1:-1])
    if cell.startswith("_:"):
        return BNode(cell[2:])
    m = re.fullmatch(r'"((?:[^"\\]|\\.)*)"(?:@([A-Za-z0-9-]+)|\^\^<([^>]*)>)?', cell)
    if m:
        return literal(_unescape(m.group(1)), m.group(2), m.group(3))
    if cell in ("true", "false"):
        return literal(cell, datatype=str(XSD.boolean))
    for pattern, datatype in _TSV_NUMBER:
        if pattern.match(cell):
            return literal(cell, datatype=str(datatype))
    raise ValueError(f"unreadable TSV cell {cell!r}")


def parse_tsv(data: bytes) -> Solutions:
    """SPARQL 1.1 Query Results TSV: terms in Turtle syntax."""
    lines = data.decode("utf-8").split("\n")
    while lines and lines[-1] in ("", "\r"):
        lines.pop()
    names = [v.strip()[1:] for v in lines[0].rstrip("\r").split("\t")]
    rows = []
    for line in lines[1:]:
        cells = line.rstrip("\r").split("\t")
        rows.append({n: t for n, c in zip(names, cells) if (t := _tsv_term(c.strip())) is not None})
    return Solutions(names, rows)


def parse_csv(data: bytes) -> Solutions:
    """SPARQL 1.1 Query Results CSV, as text: ``_:x`` cells are blank nodes, empty cells unbound,
    every other cell a simple literal (CSV says nothing more)."""
    reader = csv.reader(io.StringIO(data.decode("utf-8"), newline=""))
    table = [r for r in reader]
    names, rows = table[0], []
    for cells in table[1:]:
        row = {}
        for n, c in zip(names, cells):
            if c.startswith("_:"):
                row[n] = BNode(c[2:])
            elif c != "":
                row[n] = Literal(c, normalize=False)
        rows.append(row)
    return Solutions(names, rows)


def csv_cells(answer: Solutions) -> Solutions:
    """What a CSV serialisation of ``answer`` holds (SPARQL 1.1 Query Results CSV, section 3.2)."""
    rows = []
    for row in answer.rows:
        rows.append({k: (v if isinstance(v, BNode) else Literal(str(v), normalize=False))
                     for k, v in row.items()})
    return Solutions(list(answer.vars), rows)


RDF_FORMATS = {".ttl": ox.RdfFormat.TURTLE, ".nt": ox.RdfFormat.N_TRIPLES,
               ".rdf": ox.RdfFormat.RDF_XML, ".trig": ox.RdfFormat.TRIG, ".nq": ox.RdfFormat.N_QUADS}


def parse_graph(data: bytes, fmt: ox.RdfFormat, base_iri: str | None = None) -> Graph:
    """An rdflib graph, parsed by Oxigraph's parsers so lexical forms stay as written."""
    g = Graph()
    for q in ox.parse(data, format=fmt, base_iri=base_iri):
        g.add((from_oxigraph(q.subject), from_oxigraph(q.predicate), from_oxigraph(q.object)))
    return g


def to_ntriples(data: bytes, fmt: ox.RdfFormat, base_iri: str | None = None) -> bytes:
    """A file of the suite as N-Triples with absolute IRIs: the one format every surface loads."""
    triples = [ox.Triple(q.subject, q.predicate, q.object)
               for q in ox.parse(data, format=fmt, base_iri=base_iri)]
    return ox.serialize(triples, format=ox.RdfFormat.N_TRIPLES) or b""


def read_expected(path, iri: str) -> Answer:
    data = path.read_bytes()
    suffix = path.suffix
    if suffix == ".srx":
        return parse_srx(data)
    if suffix == ".srj":
        return parse_srj(data)
    if suffix == ".tsv":
        return parse_tsv(data)
    if suffix == ".csv":
        return parse_csv(data)
    return parse_graph(data, RDF_FORMATS[suffix], iri)


# ---------------------------------------------------------------------------------------------
# Comparing answers

def _order_keys(query: str) -> list[str] | None:
    """The variables of the outermost ORDER BY (depth 0 in braces), None if the query has none."""
    text = re.sub(r"#[^\n]*", "", re.sub(r'"(?:[^"\\\n]|\\.)*"|\'(?:[^\'\\\n]|\\.)*\'', '""', query))
    depth, start = 0, None
    for i, ch in enumerate(text):
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        elif depth == 0 and re.match(r"(?i)ORDER\s+BY\b", text[i:i + 20]) and \
                (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            start = i
    if start is None:
        return None
    clause = re.split(r"(?i)\b(LIMIT|OFFSET|VALUES)\b", text[start + 8:])[0]
    return re.findall(r"[?$]([A-Za-z0-9_]+)", clause)


def _rows(answer: Solutions, names: list[str]) -> list[tuple]:
    return [tuple(canonical(row.get(n)) for n in names) for row in answer.rows]


def _shape(row: tuple) -> tuple:
    return tuple("_:" if isinstance(t, BNode) else t for t in row)


def _match_bnodes(actual: list[tuple], expected: list[tuple]) -> bool:
    """Whether a bijection of blank nodes maps the multiset ``actual`` onto ``expected``."""
    if Counter(map(_shape, actual)) != Counter(map(_shape, expected)):
        return False
    plain_a = [r for r in actual if not any(isinstance(t, BNode) for t in r)]
    plain_e = [r for r in expected if not any(isinstance(t, BNode) for t in r)]
    if Counter(plain_a) != Counter(plain_e):
        return False
    rest_a = [r for r in actual if any(isinstance(t, BNode) for t in r)]
    rest_e = [r for r in expected if any(isinstance(t, BNode) for t in r)]
    used = [False] * len(rest_e)

    def extend(row_a, row_e, fwd, back):
        fwd, back = dict(fwd), dict(back)
        for a, e in zip(row_a, row_e):
            if isinstance(a, BNode):
                if fwd.get(a, e) != e or back.get(e, a) != a:
                    return None
                fwd[a], back[e] = e, a
        return fwd, back

    def solve(i, fwd, back) -> bool:
        if i == len(rest_a):
            return True
        for j, row_e in enumerate(rest_e):
            if used[j] or _shape(row_e) != _shape(rest_a[i]):
                continue
            maps = extend(rest_a[i], row_e, fwd, back)
            if maps is None:
                continue
            used[j] = True
            if solve(i + 1, *maps):
                return True
            used[j] = False
        return False

    return solve(0, {}, {})


def _canonical_graph(g: Graph) -> Graph:
    out = Graph()
    for s, p, o in g:
        out.add((s, p, canonical(o)))
    return out


def same_graph(actual: Graph, expected: Graph) -> bool:
    return isomorphic(_canonical_graph(actual), _canonical_graph(expected))


def _show(answer: Answer, limit: int = 12) -> str:
    if isinstance(answer, bool):
        return str(answer).lower()
    if isinstance(answer, Graph):
        lines = sorted(f"{s.n3()} {p.n3()} {o.n3()} ." for s, p, o in answer)
    else:
        lines = [" ".join(f"?{k}={v.n3()}" for k, v in sorted(r.items())) for r in answer.rows]
    more = f"\n  ... {len(lines) - limit} more" if len(lines) > limit else ""
    return "\n  ".join([""] + lines[:limit]) + more


def compare(actual: Answer, expected: Answer, query: str = "") -> str | None:
    """None if ``actual`` answers as ``expected`` does, else why not (with both answers)."""
    why = _difference(actual, expected, query)
    if why is None:
        return None
    return f"{why}\nexpected:{_show(expected)}\nactual:{_show(actual)}"


def _difference(actual: Answer, expected: Answer, query: str) -> str | None:
    if isinstance(expected, bool):
        if not isinstance(actual, bool):
            return f"expected a boolean, got {type(actual).__name__}"
        return None if actual == expected else "wrong boolean"
    if isinstance(expected, Graph):
        if not isinstance(actual, Graph):
            return f"expected a graph, got {type(actual).__name__}"
        return None if same_graph(actual, expected) else "graphs are not isomorphic"
    if not isinstance(actual, Solutions):
        return f"expected solutions, got {type(actual).__name__}"
    if set(actual.vars) != set(expected.vars):
        return f"variables {sorted(actual.vars)} != {sorted(expected.vars)}"
    names = sorted(expected.vars)
    got, want = _rows(actual, names), _rows(expected, names)
    if len(got) != len(want):
        return f"{len(got)} solutions, expected {len(want)}"
    if not _match_bnodes(got, want):
        return "solutions differ"
    keys = _order_keys(query)
    if keys:
        keys = [k for k in keys if k in expected.vars]
        idx = [names.index(k) for k in keys]
        seq_a = [_shape(tuple(r[i] for i in idx)) for r in got]
        seq_e = [_shape(tuple(r[i] for i in idx)) for r in want]
        if seq_a != seq_e:
            return f"solutions in the wrong order for ORDER BY {' '.join('?' + k for k in keys)}"
    return None
