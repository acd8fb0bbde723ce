"""SPARQL 1.1 over the embedded store: owlready2's native engine first, rdflib for the rest.

owlready2 compiles SELECT (and simple INSERT/DELETE) to SQL and answers in microseconds, but it
lacks ASK, CONSTRUCT, DESCRIBE and some operators; rdflib's engine, running over owlready2's
rdflib adapter on the same quadstore, covers the whole language but plans joins poorly (DESIGN.md:
a ``subClassOf*`` join took 350 s). So SELECT goes native, and only what native cannot answer
falls back to rdflib. Native queries are prepared once per query text (re-translating costs
~280 us) and kept in an LRU cache.

Error positions come from rdflib's parser, run on the text exactly as the user wrote it.

:func:`execute` is the same routing for the SPARQL 1.1 Protocol endpoint: results as rdflib
terms (datatypes and language tags kept, which the plain values of :meth:`SparqlEngine.run`
drop) and a per-query time limit enforced from inside the query (:class:`SparqlTimeout`).
"""

from __future__ import annotations

import os
import re
import sys
import time
from collections import OrderedDict
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field
from decimal import Decimal
from typing import TYPE_CHECKING, Any, Iterator

import owlready2
import rdflib
from rdflib import BNode, Literal, URIRef
from rdflib.plugins.sparql import parser as sparql_parser

from kb.codec import IRI
from ontology.errors import SparqlError
from ontology.vocab import PREFIXES

_XSD_STRING = "http://www.w3.org/2001/XMLSchema#string"

if TYPE_CHECKING:
    from kb.store import KnowledgeBase

_PROLOGUE = re.compile(r"""\A(?:\s+|\#[^\n]*(?:\n|\Z)|PREFIX\s+[\w.-]*:\s*<[^>]*>|BASE\s*<[^>]*>)*""",
                       re.IGNORECASE)
_DECLARED = re.compile(r"PREFIX\s+([\w.-]*):", re.IGNORECASE)
_UPDATE_WORDS = ("INSERT", "DELETE", "LOAD", "CLEAR", "CREATE", "DROP", "COPY", "MOVE", "ADD",
                 "WITH")
_CACHE_SIZE = 256
# strings and IRIs are kept whole, so a '#' inside them is not taken for a comment
_LEXEMES = re.compile(
    r'("""(?:[^"\\]|\\.|"(?!""))*"""'
    r"|'''(?:[^'\\]|\\.|'(?!''))*'''"
    r'|"(?:[^"\\\n]|\\.)*"'
    r"|'(?:[^'\\\n]|\\.)*'"
    r'|<[^<>"{}|^`\\\s]*>)'
    r"|(#[^\n]*)")
_ASK = re.compile(r"\AASK\s*(?:WHERE\s*)?(\{.*\})\s*\Z", re.IGNORECASE | re.DOTALL)
# a trailing "ORDER BY ?a DESC(?b) LIMIT n OFFSET m" made only of plain variables
_ORDER_TAIL = re.compile(
    r"ORDER\s+BY\s+((?:(?:ASC|DESC)\s*\(\s*[?$]\w+\s*\)|[?$]\w+)(?:\s+|(?=[A-Za-z]|$)))+"
    r"((?:\s*(?:LIMIT|OFFSET)\s+\d+)*)\s*$", re.IGNORECASE)
_ORDER_KEY = re.compile(r"(ASC|DESC)?\s*\(?\s*[?$](\w+)\s*\)?", re.IGNORECASE)


def query_form(query: str) -> str:
    """``SELECT``, ``ASK``, ``CONSTRUCT``, ``DESCRIBE`` or ``UPDATE`` (SparqlError otherwise)."""
    rest = query[_PROLOGUE.match(query).end():]
    word = re.match(r"[A-Za-z]+", rest)
    kw = word.group(0).upper() if word else ""
    if kw in ("SELECT", "ASK", "CONSTRUCT", "DESCRIBE"):
        return kw
    if kw in _UPDATE_WORDS:
        return "UPDATE"
    # let the parser produce the positioned message
    _raise_parse_error(query, update=False)
    raise SparqlError("not a SPARQL query or update: expected SELECT, ASK, CONSTRUCT, DESCRIBE "
                      "or an update operation")


def _raise_parse_error(query: str, update: bool) -> None:
    try:
        if update:
            sparql_parser.parseUpdate(query)
        else:
            sparql_parser.parseQuery(query)
    except Exception as exc:  # pyparsing.ParseException carries line and column
        line, col = getattr(exc, "lineno", None), getattr(exc, "col", None)
        where = f"line {line}, column {col}: " if line is not None else ""
        msg = getattr(exc, "msg", None) or str(exc).splitlines()[0]
        raise SparqlError(f"malformed SPARQL at {where}{msg}".replace("at : ", ": ")) from None


# every string literal (with its language tag or datatype, if any) and every IRI, in order
_LITERALS = re.compile(
    r'"{3}(?:[^"\\]|\\.|"(?!""))*"{3}'
    r"|'{3}(?:[^'\\]|\\.|'(?!''))*'{3}"
    r'|"((?:[^"\\\n]|\\.)*)"((?:@[A-Za-z0-9-]+|\^\^\S+)?)'
    r"|'(?:[^'\\\n]|\\.)*'(?:@[A-Za-z0-9-]+|\^\^\S+)?"
    r'|<[^<>"{}|^`\\\s]*>')


def _templatize(query: str) -> tuple[str, list[str]]:
    """Plain string literals before any FILTER replaced by owlready2 parameters (``??1`` ...).

    owlready2 translates every new query text (~300 us); with the literals taken out, a stream
    of lookups that differ only in a label shares one translation. Literals with escapes, a
    language tag or a datatype stay in the text, and so does everything from the first FILTER,
    BIND or VALUES on, where owlready2 treats parameters differently.
    """
    cut = re.search(r"\b(FILTER|BIND|VALUES)\b", query, re.IGNORECASE)
    head, tail = (query[:cut.start()], query[cut.start():]) if cut else (query, "")
    params: list[str] = []

    def repl(m: re.Match) -> str:
        text, suffix = m.group(1), m.group(2)
        if text is None or suffix or "\\" in text:
            return m.group(0)
        params.append(text)
        return f"??{len(params)}"

    return _LITERALS.sub(repl, head) + tail, params


def strip_comments(query: str) -> str:
    """The query with its ``#`` comments blanked (owlready2's lexer rejects them)."""
    return _LEXEMES.sub(lambda m: m.group(1) if m.group(1) is not None else " ", query)


def _with_prefixes(query: str) -> str:
    declared = {m.group(1) for m in _DECLARED.finditer(query[:_PROLOGUE.match(query).end()])}
    missing = "".join(f"PREFIX {p}: <{iri}> " for p, iri in PREFIXES.items() if p not in declared)
    return missing + query


def _order_key(value: Any) -> tuple:
    """SPARQL 1.1 ORDER BY ranks: unbound, blank nodes, IRIs, then literals."""
    if value is None:
        return (0,)
    if isinstance(value, IRI):
        return (1, str(value)) if value.startswith("_:") else (2, str(value))
    if isinstance(value, bool):
        return (3, 0, float(value))
    if isinstance(value, (int, float)):
        return (3, 0, float(value))
    if isinstance(value, str):
        return (3, 1, value)
    return (3, 2, str(value))


def _term(value: Any) -> Any:
    """An rdflib term as the plain value the API promises."""
    if value is None:
        return None
    if isinstance(value, URIRef):
        return IRI(str(value))
    if isinstance(value, BNode):
        return IRI(f"_:{value}")
    if isinstance(value, Literal):
        py = value.toPython()
        return str(py) if isinstance(py, Literal) else py
    return value


def _plain(term: Any) -> Any:
    """A term as the value :func:`_order_key` ranks (what the value rows would hold)."""
    value = _term(term)
    return float(value) if isinstance(value, Decimal) else value


class SparqlEngine:
    """Routes each query to the engine that can answer it; owned by a :class:`KnowledgeBase`."""

    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb
        self._prepared: OrderedDict[str, Any] = OrderedDict()

    def run(self, query: str) -> Any:
        form = self._form(query)
        if form == "UPDATE":
            return self._update(query)
        if form == "SELECT":
            return self.select(query)[1]
        if form == "ASK":
            answer = self._native_ask(query)
            if answer is not None:
                return answer
        return self._rdflib_query(query, form)[1]

    def _native_ask(self, query: str) -> bool | None:
        """ASK as a one-row native SELECT (owlready2 has no ASK); None if it cannot."""
        text = strip_comments(query)
        head = _PROLOGUE.match(text).end()
        m = _ASK.match(text[head:])
        if m is None:
            return None
        select = f"{text[:head]} SELECT (1 AS ?taskkb_ask) WHERE {m.group(1)} LIMIT 1"
        with self.kb._read():
            result = self._native_select_raw(select)
        return None if result is None else bool(result[1])

    def select(self, query: str) -> tuple[list[str], list[list]]:
        """A SELECT's variable names and rows."""
        if self._form(query) != "SELECT":
            raise SparqlError("not a SELECT query")
        with self.kb._read():
            native = self._native_select(query)
        if native is not None:
            return native
        return self._rdflib_query(query, "SELECT")

    def _form(self, query: str) -> str:
        if not isinstance(query, str) or not query.strip():
            raise SparqlError("empty SPARQL query")
        return query_form(query)

    # ---------------------------------------------------------------- native (owlready2)
    def _prepare(self, query: str):
        prepared = self._prepared.get(query)
        if prepared is not None:
            self._prepared.move_to_end(query)
            return prepared
        prepared = self.kb.world.prepare_sparql(_with_prefixes(query),
                                                  error_on_undefined_entities=False)
        self._prepared[query] = prepared
        if len(self._prepared) > _CACHE_SIZE:
            self._prepared.popitem(last=False)
        return prepared

    def _native_select(self, query: str, terms: bool = False
                       ) -> tuple[list[str], list[list]] | None:
        """Rows from owlready2's engine, or None when it cannot handle this query.

        ``terms``: cells as rdflib terms (datatypes and language tags kept) instead of values.

        owlready2 orders IRIs by internal id, not as SPARQL 1.1 says (unbound < blank < IRI <
        literal, IRIs by their text); a trailing ORDER BY over plain variables is therefore
        applied here, after the native engine has answered the unordered query.
        """
        query = strip_comments(query)
        tail = _ORDER_TAIL.search(query)
        if tail is not None:
            keys = [(m.group(1) or "ASC").upper() == "DESC" and (m.group(2), True)
                    or (m.group(2), False) for m in _ORDER_KEY.finditer(tail.group(1))]
            result = self._native_select_raw(query[:tail.start()], terms)
            if result is None:
                return None
            names, rows = result
            if all(k in names for k, _ in keys):
                for key, desc in reversed(keys):
                    i = names.index(key)
                    rows.sort(key=lambda r: _order_key(_plain(r[i]) if terms else r[i]),
                              reverse=desc)
                limit = re.search(r"LIMIT\s+(\d+)", tail.group(2), re.IGNORECASE)
                offset = re.search(r"OFFSET\s+(\d+)", tail.group(2), re.IGNORECASE)
                start = int(offset.group(1)) if offset else 0
                stop = start + int(limit.group(1)) if limit else None
                return names, rows[start:stop]
        return self._native_select_raw(query, terms)

    def _native_select_raw(self, query: str, terms: bool = False
                           ) -> tuple[list[str], list[list]] | None:
        template, params = _templatize(query)
        prepared = None
        if params:
            # a label lookup with a new literal each time reuses one prepared query
            try:
                prepared = self._prepare(template)
                raw = list(prepared.execute_raw(params))
            except Exception:
                prepared = None
        if prepared is None:
            try:
                prepared = self._prepare(query)
                raw = list(prepared.execute_raw())
            except Exception:
                return None
        w = self.kb.world
        types = prepared.column_types
        rows = []
        for r in raw:
            row, i = [], 0
            if terms:
                rows.append(self._term_row(r, types))
                continue
            while i < len(r):
                if types[i] in ("objs", "onto"):
                    row.append(self._resource(r[i]) if types[i] == "objs" else r[i])
                    i += 1
                else:
                    value, datatype = r[i], r[i + 1]
                    if value is None:
                        row.append(None)
                    elif datatype == "o":
                        row.append(self._resource(value))
                    else:
                        py = w._to_python(value, datatype)
                        row.append(str(py) if type(py).__name__ == "locstr" else py)
                    i += 2
            rows.append(row)
        return [c.lstrip("?$") for c in prepared.column_names], rows

    def _term_row(self, r: tuple, types: list[str]) -> list:
        """One raw owlready2 row as rdflib terms (URIRef, BNode, Literal with its datatype or
        language tag; None where unbound); ``xsd:string`` literals come back plain."""
        row, i = [], 0
        while i < len(r):
            if types[i] in ("objs", "onto"):
                if types[i] == "onto":
                    onto = self.kb.world.graph.c_2_onto.get(r[i]) if r[i] is not None else None
                    row.append(None if onto is None else URIRef(onto.base_iri.rstrip("#/")))
                else:
                    row.append(self._resource_term(r[i]))
                i += 1
                continue
            value, datatype = r[i], r[i + 1]
            if value is None:
                row.append(None)
            elif datatype == "o":
                row.append(self._resource_term(value))
            elif isinstance(datatype, str) and datatype.startswith("@"):
                row.append(Literal(value, lang=datatype[1:]))
            elif datatype in (None, "", 0):
                row.append(Literal(value))
            else:
                dt = self.kb.world._unabbreviate(datatype)
                row.append(Literal(value) if dt == _XSD_STRING else
                           Literal(value, datatype=URIRef(dt)))
            i += 2
        return row

    def _resource_term(self, storid: Any) -> Any:
        if storid is None:
            return None
        if isinstance(storid, int):
            if storid < 0:
                return BNode(f"b{-storid}")
            return URIRef(self.kb.world._unabbreviate(storid))
        return URIRef(storid)

    def _resource(self, storid: Any) -> Any:
        if storid is None:
            return None
        if isinstance(storid, int):
            if storid < 0:
                return IRI(f"_:b{-storid}")
            return IRI(self.kb.world._unabbreviate(storid))
        return storid

    # ---------------------------------------------------------------- rdflib
    def _rdflib_query(self, query: str, form: str) -> Any:
        try:
            parsed = sparql_parser.parseQuery(query)
        except Exception:
            _raise_parse_error(query, update=False)
            raise
        del parsed
        with self.kb._read():
            try:
                result = self.kb.rdflib_graph().query(query, initNs=PREFIXES)
            except Exception as exc:
                raise SparqlError(f"SPARQL evaluation failed: {exc}") from None
            if form == "ASK":
                return [], bool(result.askAnswer)
            if form in ("CONSTRUCT", "DESCRIBE"):
                from rdflib import Graph
                g = Graph()
                for prefix, iri in PREFIXES.items():
                    g.bind(prefix, iri)
                for t in result.graph:
                    g.add(t)
                return [], g
            return ([str(v) for v in result.vars],
                    [[_term(v) for v in row] for row in result])

    # ---------------------------------------------------------------- updates
    def _update(self, query: str) -> None:
        try:
            sparql_parser.parseUpdate(query)
        except Exception:
            _raise_parse_error(query, update=True)
            raise
        with self.kb._write():
            with self.kb._abox:  # new triples land in the KB's own graph
                try:
                    self.kb.world.sparql(_with_prefixes(query), error_on_undefined_entities=False)
                except Exception:
                    # owlready2 cannot run this update (e.g. INSERT DATA): rdflib over the
                    # same store can
                    try:
                        self.kb.rdflib_graph().update(query, initNs=PREFIXES)
                    except Exception as exc:
                        raise SparqlError(f"SPARQL update failed: {exc}") from None
            self.kb._invalidate()
            self.kb._pending_labels.append(("reset", "", ""))  # labels may have changed
            self._prepared.clear()
        return None


# -------------------------------------------------------------------- terms and a time limit
# For the SPARQL 1.1 Protocol endpoint (service/routes/sparql.py): results as rdflib terms, so
# the JSON/XML/CSV serialisations keep datatypes and language tags, and a per-query time limit.

class SparqlTimeout(SparqlError):
    """A query or update ran past its time limit and was stopped; an update changed nothing."""

    status_code = 503


@dataclass
class SparqlResult:
    """The answer of :func:`execute`: ``form`` is SELECT, ASK, CONSTRUCT, DESCRIBE or UPDATE.

    SELECT fills ``vars`` and ``rows`` (lists of rdflib terms, None where unbound), ASK fills
    ``boolean``, CONSTRUCT/DESCRIBE fill ``graph`` (an rdflib Graph with the KB's prefixes).
    """

    form: str
    vars: list[str] = field(default_factory=list)
    rows: list[list] = field(default_factory=list)
    boolean: bool | None = None
    graph: Any = None


class _Abort(BaseException):
    """Raised inside a query by the tracer; :func:`execute` turns it into SparqlTimeout.

    Not an ``Exception``: rdflib and owlready2 catch ``Exception`` in places and would carry
    on (and a trace function that raises is switched off), so the abort must get through.
    """


# the tracer stops only frames of the query engines, never an unrelated callback (a weakref
# finaliser, a logging handler) that happens to run in this thread meanwhile
_FINALIZERS = ("__del__", "_remove")  # finalisers and weakref callbacks, run by the GC
_ENGINE_DIRS = tuple(os.path.dirname(os.path.abspath(f)) + os.sep
                     for f in (rdflib.__file__, owlready2.__file__, __file__))


class _Clock:
    """The deadline of one bounded query, checked by SQLite and by the Python tracer."""

    def __init__(self, timeout: float) -> None:
        self.timeout = timeout
        self.deadline = time.monotonic() + timeout
        self.expired = False

    def sqlite_check(self) -> int:  # SQLite's progress handler: non-zero aborts the statement
        if time.monotonic() > self.deadline:
            self.expired = True
            return 1
        return 0

    def trace(self, frame, event, arg):  # sys.settrace, 'call' events only
        if event == "call" and time.monotonic() > self.deadline \
                and frame.f_code.co_filename.startswith(_ENGINE_DIRS) \
                and frame.f_code.co_name not in _FINALIZERS:
            self.expired = True
            raise _Abort()
        return None

    @contextmanager
    def tracing(self) -> Iterator[None]:
        """The Python guard, around rdflib's evaluator only (tracing costs ~1 us a call, so
        native queries, which spend their time in SQLite, run without it)."""
        previous = sys.gettrace()
        sys.settrace(self.trace)
        try:
            yield
        finally:
            sys.settrace(previous)

    def message(self) -> str:
        return (f"the query ran longer than the time limit of {self.timeout:g} s and was "
                "stopped; nothing was changed (narrow it, e.g. with LIMIT or more bound terms)")


@contextmanager
def _bounded(kb: KnowledgeBase, timeout: float | None) -> Iterator[_Clock | None]:
    """Run the body under the KB lock with a deadline that interrupts it from the inside.

    Two guards, because a query runs in two places: SQLite (owlready2's native engine, and
    every triple pattern rdflib asks the store for) gets a progress handler that aborts the
    running statement after the deadline; Python (rdflib's evaluator) gets a trace function
    (:meth:`_Clock.tracing`) that raises :class:`_Abort` at the next call of engine code.
    Both are installed only
    while this thread holds the KB lock, so no other query is on the connection meanwhile,
    and both are removed before the lock is released. The lock is released when the query
    stops, so a runaway query holds up other KB requests at most ``timeout`` seconds.
    """
    if timeout is None:
        yield None
        return
    clock = _Clock(timeout)
    with kb._read():
        db = kb.world.graph.db
        db.set_progress_handler(clock.sqlite_check, 1000)
        try:
            yield clock
        finally:
            db.set_progress_handler(None, 0)


def execute(kb: KnowledgeBase, query: str, timeout: float | None = None) -> SparqlResult:
    """Run any SPARQL 1.1 query or update with results as rdflib terms, within ``timeout`` s.

    Routing is the same as :meth:`KnowledgeBase.sparql` (SELECT and ASK native first, the rest
    through rdflib). A query past its limit raises :class:`SparqlTimeout`; an update past it is
    rolled back. Malformed text raises :class:`SparqlError` naming line and column.
    """
    engine: SparqlEngine = kb._sparql
    form = engine._form(query)
    with _bounded(kb, timeout) as clock:
        try:
            return _execute(engine, query, form, clock)
        except _Abort:
            raise SparqlTimeout(clock.message()) from None
        except Exception:
            if clock is not None and (clock.expired or time.monotonic() > clock.deadline):
                raise SparqlTimeout(clock.message()) from None
            raise


def _execute(engine: SparqlEngine, query: str, form: str, clock: _Clock | None) -> SparqlResult:
    traced = clock.tracing if clock is not None else nullcontext
    if form == "UPDATE":
        with traced():
            engine._update(query)
        return SparqlResult(form)
    if form == "SELECT":
        with engine.kb._read():
            native = engine._native_select(query, terms=True)
        if native is not None:
            return SparqlResult(form, native[0], native[1])
        with traced():
            return _rdflib_select_terms(engine, query)
    if form == "ASK":
        answer = engine._native_ask(query)
        if answer is None:
            with traced():
                answer = engine._rdflib_query(query, form)[1]
        return SparqlResult(form, boolean=bool(answer))
    with traced():
        return SparqlResult(form, graph=engine._rdflib_query(query, form)[1])


def _rdflib_select_terms(engine: SparqlEngine, query: str) -> SparqlResult:
    try:
        sparql_parser.parseQuery(query)
    except Exception:
        _raise_parse_error(query, update=False)
        raise
    with engine.kb._read():
        try:
            result = engine.kb.rdflib_graph().query(query, initNs=PREFIXES)
            names = [str(v) for v in result.vars]
            rows = [list(row) for row in result]  # rdflib evaluates lazily: consume here
        except Exception as exc:
            raise SparqlError(f"SPARQL evaluation failed: {exc}") from None
    return SparqlResult("SELECT", names, rows)
