"""The small interface between the KnowledgeBase and a store engine, and RDF terms across it.

A :class:`Backend` is an RDF dataset that answers SPARQL 1.1 and the Graph Store Protocol's four
verbs. There are two: :class:`kb.embedded.EmbeddedBackend` (an on-disk ``pyoxigraph.Store`` in
this process) and :class:`kb.remote.ServerBackend` (a SPARQL 1.1 Protocol + Graph Store Protocol
server: Oxigraph, Virtuoso). :class:`kb.store.KnowledgeBase` holds everything else -- the dataset
layout, structures, versions, provenance, the TBox as plain data -- once, for both.

Terms cross the interface in two shapes:

* *plain values* for the KB's own reads (what :mod:`kb.codec` decodes): an IRI as
  :class:`kb.codec.IRI`, a blank node as ``IRI("_:id")``, a literal as its Python value (str,
  int, float, bool, datetime);
* *rdflib terms* for a user's query (``URIRef``, ``BNode``, ``Literal`` with datatype or
  language tag kept, lexical form unchanged), as DESIGN.md's Python API promises.

Writes go as SPARQL Update text, which every backend applies as one transaction:
:func:`term_text` writes a plain value or an rdflib term in SPARQL/N-Triples syntax.
"""

from __future__ import annotations

import json
import re
from abc import ABC, abstractmethod
from datetime import datetime
from decimal import Decimal
from typing import Any

from rdflib import BNode, Literal, URIRef

from kb.codec import IRI
from kb.sparql import SparqlResult

XSD = "http://www.w3.org/2001/XMLSchema#"
XSD_STRING = XSD + "string"
RDF_LANG_STRING = "http://www.w3.org/1999/02/22-rdf-syntax-ns#langString"

#: media types of RDF documents the Graph Store Protocol and import take
RDF_MEDIA = {"turtle": "text/turtle", "ntriples": "application/n-triples",
             "rdfxml": "application/rdf+xml", "trig": "application/trig",
             "nquads": "application/n-quads"}


def _bool(s: str) -> bool:
    return s.strip() in ("true", "1")


def _datetime(s: str) -> Any:
    try:
        return datetime.fromisoformat(s.strip())
    except ValueError:
        return s


def _number(convert):
    def read(s: str) -> Any:
        try:
            return convert(s.strip())
        except (ValueError, ArithmeticError):
            return s
    return read


#: plain values of the datatypes the codec writes (others: rdflib's toPython, else the text)
_PLAIN = {XSD + "integer": _number(int), XSD + "int": _number(int), XSD + "long": _number(int),
          XSD + "double": _number(float), XSD + "float": _number(float),
          XSD + "decimal": _number(lambda s: float(Decimal(s))), XSD + "boolean": _bool,
          XSD + "dateTime": _datetime}


def plain_literal(value: str, datatype: str | None, language: str | None) -> Any:
    """A literal as the plain Python value the codec reads."""
    if language or datatype in (None, XSD_STRING, RDF_LANG_STRING):
        return value
    convert = _PLAIN.get(datatype)
    if convert is not None:
        return convert(value)
    py = Literal(value, datatype=URIRef(datatype)).toPython()
    return value if isinstance(py, Literal) else py


def rdflib_literal(value: str, datatype: str | None, language: str | None) -> Literal:
    """A literal as an rdflib term, its lexical form as the engine gave it (``01`` stays
    ``01``); ``xsd:string`` comes back as a plain literal, as RDF 1.1 makes them one."""
    if language:
        return Literal(value, lang=language)
    if datatype in (None, XSD_STRING):
        return Literal(value)
    return Literal(value, datatype=URIRef(datatype), normalize=False)


def _blank_id(value: str) -> str:
    """A blank node id that N-Triples can write (Virtuoso answers ``nodeID://b10000``)."""
    return re.sub(r"[^A-Za-z0-9_]", "_", value)


def _is_blank(binding: dict) -> bool:
    # Virtuoso hands a blank node in object position back as a "uri" named nodeID://...
    return binding["type"] == "bnode" or binding["value"].startswith("nodeID://")


def json_term(binding: dict) -> Any:
    """A SPARQL 1.1 Query Results JSON binding as an rdflib term."""
    kind = binding["type"]
    if kind in ("uri", "bnode") and _is_blank(binding):
        return BNode(_blank_id(binding["value"]))
    if kind == "uri":
        return URIRef(binding["value"])
    if kind in ("literal", "typed-literal"):
        return rdflib_literal(binding["value"], binding.get("datatype"), binding.get("xml:lang"))
    return None  # an RDF-star triple term: not in taskkb's data


def json_plain(binding: dict) -> Any:
    """A SPARQL 1.1 Query Results JSON binding as a plain value."""
    kind = binding["type"]
    if kind in ("uri", "bnode") and _is_blank(binding):
        return IRI("_:" + _blank_id(binding["value"]))
    if kind == "uri":
        return IRI(binding["value"])
    return plain_literal(binding["value"], binding.get("datatype"), binding.get("xml:lang"))


def term_text(o: Any) -> str:
    """A plain value or rdflib term in SPARQL/N-Triples syntax."""
    if isinstance(o, IRI):
        return o if o.startswith("_:") else f"<{o}>"
    if isinstance(o, (URIRef, BNode, Literal)):
        return o.n3()
    if isinstance(o, bool):
        return f'"{"true" if o else "false"}"^^<{XSD}boolean>'
    if isinstance(o, int):
        return f'"{o}"^^<{XSD}integer>'
    if isinstance(o, float):
        return f'"{o!r}"^^<{XSD}double>'
    if isinstance(o, datetime):
        return f'"{o.isoformat()}"^^<{XSD}dateTime>'
    # JSON's string escapes (\" \\ \n \r \t \b \f \u00XX) are SPARQL and N-Triples escapes too
    return json.dumps(str(o), ensure_ascii=False)


class Backend(ABC):
    """An RDF dataset that answers SPARQL 1.1 and the Graph Store Protocol.

    ``location`` names it in messages (a path or a URL). ``shared`` says other processes may
    write it too, so the KB follows change marks instead of trusting its own counters.
    Queries without a dataset of their own see the union of all graphs when ``union`` is
    true (the KB's own reads always are); ``default_graphs``/``named_graphs`` (the protocol's
    ``default-graph-uri``/``named-graph-uri``) replace the dataset when given. Updates have
    standard semantics: without ``GRAPH``, ``WITH`` or ``USING`` they read and write the
    default graph. Every update request is one transaction.
    """

    location: str = ""
    shared: bool = False
    #: graphs the engine keeps for itself (Virtuoso's), left out of counts, lists and dumps
    system_graphs: frozenset = frozenset()

    @abstractmethod
    def select(self, query: str) -> tuple[list[str], list[list]]:
        """A SELECT over the union default graph: variable names and rows of plain values."""

    def sole_writer(self) -> object | None:
        """A token that stays the same while this connection is the only one that can have
        written the store, or None when that is not known (the KB then reads instead of
        trusting what it wrote last: :meth:`kb.store.KnowledgeBase.save`)."""
        return None

    def peek(self, query: str) -> tuple[list[str], list[list]]:
        """:meth:`select` for a tiny answer asked very often (the change marks); a backend
        may answer it on a cheaper path."""
        return self.select(query)

    @abstractmethod
    def ask(self, query: str) -> bool:
        """An ASK over the union default graph."""

    @abstractmethod
    def execute(self, query: str, form: str, *, union: bool = True,
                default_graphs: list[str] | None = None, named_graphs: list[str] | None = None,
                timeout: float | None = None) -> SparqlResult:
        """A user's query (``form`` is not UPDATE), results as rdflib terms."""

    @abstractmethod
    def serialize(self, query: str, form: str, media_type: str, *, union: bool = True,
                  default_graphs: list[str] | None = None,
                  named_graphs: list[str] | None = None,
                  timeout: float | None = None) -> bytes:
        """A user's query, its answer serialised by the engine as ``media_type`` (a SPARQL
        results format for SELECT/ASK, an RDF format for CONSTRUCT/DESCRIBE)."""

    @abstractmethod
    def update(self, text: str, timeout: float | None = None) -> None:
        """Apply a SPARQL 1.1 update as one transaction."""

    @abstractmethod
    def get_graph(self, graph: str | None) -> bytes:
        """One graph (None: the default graph) as N-Triples; NotFoundError when it is absent."""

    @abstractmethod
    def put_graph(self, graph: str | None, data: bytes, media_type: str) -> bool:
        """Replace one graph with the document ``data``; True when it existed before."""

    def load_graph(self, graph: str, data: bytes) -> None:
        """Replace one graph with N-Triples ``data`` as fast as the engine can, not
        necessarily in one transaction: for the ontology graphs, whose file digest is written
        after them, so an interrupted load is loaded again at the next open."""
        self.put_graph(graph, data, "application/n-triples")

    @abstractmethod
    def post_graph(self, graph: str | None, data: bytes, media_type: str) -> bool:
        """Merge the document ``data`` into one graph; True when it existed before."""

    @abstractmethod
    def delete_graph(self, graph: str | None) -> bool:
        """Remove one graph (the default graph: empty it); False when there was none."""

    @abstractmethod
    def load_dataset(self, data: bytes, media_type: str) -> None:
        """Add the quads of an N-Quads or TriG document, all or nothing."""

    @abstractmethod
    def dump(self) -> bytes:
        """Every quad, as N-Quads."""

    @abstractmethod
    def close(self) -> None:
        """Let go of the engine (files, connections)."""
