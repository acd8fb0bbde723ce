"""SPARQL text as the KB handles it, whatever engine answers: forms, prefixes, datasets, results.

Both backends (:mod:`kb.embedded`, :mod:`kb.remote`) run Oxigraph's SPARQL 1.1 engine (or another
conformant server's), so nothing here evaluates SPARQL. What is left is the text around it:

* :func:`query_form` tells a query from an update without parsing it;
* :func:`with_prefixes` declares the KB's prefixes (``tk:``, ``kb:``, ``rdf:``, ``rdfs:``, ``owl:``,
  ``xsd:``, ``prov:``) that a query uses without declaring;
* :func:`has_dataset` sees a query's own ``FROM``/``FROM NAMED``, which must win over the union
  default graph the KB gives a query without one (docs/decisions.md, "One engine");
* :func:`with_using` applies the protocol's ``using-graph-uri``/``using-named-graph-uri`` to an
  update as ``USING`` clauses, the same on every backend;
* :func:`syntax_error` turns an engine's parse error into :class:`SparqlError` with line and column.

Strings, IRIs and comments are blanked before any keyword is looked for, so a label holding
"FROM" or a ``#`` inside an IRI cannot confuse the scans.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Iterable

from ontology.errors import SparqlError
from ontology.vocab import PREFIXES

_PROLOGUE = re.compile(r"""\A(?:\s+|\#[^\n]*(?:\n|\Z)|PREFIX\s+[\w.-]*:\s*<[^>]*>|BASE\s*<[^>]*>)*""",
                       re.IGNORECASE)
_DECLARED = re.compile(r"PREFIX\s+([\w.-]*):", re.IGNORECASE)
_UPDATE_WORDS = ("INSERT", "DELETE", "LOAD", "CLEAR", "CREATE", "DROP", "COPY", "MOVE", "ADD",
                 "WITH")
# strings and IRIs are kept whole, so a '#' inside them is not taken for a comment
_LEXEMES = re.compile(
    r'("""(?:[^"\\]|\\.|"(?!""))*"""'
    r"|'''(?:[^'\\]|\\.|'(?!''))*'''"
    r'|"(?:[^"\\\n]|\\.)*"'
    r"|'(?:[^'\\\n]|\\.)*'"
    r'|<[^<>"{}|^`\\\s]*>)'
    r"|(#[^\n]*)")
_FROM = re.compile(r"(?<![?$\w:.-])FROM\b", re.IGNORECASE)
_KEYWORD = re.compile(r"(?<![?$\w:.-])(WITH|USING|WHERE|INSERT|DELETE|DATA|LOAD|CLEAR|CREATE|"
                      r"DROP|COPY|MOVE|ADD)\b|([{};])", re.IGNORECASE)


class SparqlTimeout(SparqlError):
    """A query or update ran past its time limit and was stopped; an update changed nothing."""

    status_code = 503


@dataclass
class SparqlResult:
    """The answer of :meth:`kb.KnowledgeBase.execute`: ``form`` is SELECT, ASK, CONSTRUCT,
    DESCRIBE or UPDATE.

    SELECT fills ``vars`` and ``rows`` (lists of rdflib terms -- URIRef, BNode, Literal with its
    datatype or language tag -- and None where unbound), ASK fills ``boolean``,
    CONSTRUCT/DESCRIBE fill ``graph`` (an rdflib Graph with the KB's prefixes bound).
    """

    form: str
    vars: list[str] = field(default_factory=list)
    rows: list[list] = field(default_factory=list)
    boolean: bool | None = None
    graph: Any = None


def prologue_end(text: str) -> int:
    """Where the prologue (BASE and PREFIX declarations, comments) of a query ends."""
    return _PROLOGUE.match(text).end()


def blank_lexemes(text: str) -> str:
    """``text`` with every string, IRI and comment replaced by spaces of the same length, so
    positions stay where they were and keywords can be found with plain regular expressions."""
    return _LEXEMES.sub(lambda m: " " * len(m.group(0)), text)


def strip_comments(query: str) -> str:
    """The query with its ``#`` comments blanked (strings and IRIs kept)."""
    return _LEXEMES.sub(lambda m: m.group(1) if m.group(1) is not None else " ", query)


def query_form(query: str) -> str:
    """``SELECT``, ``ASK``, ``CONSTRUCT``, ``DESCRIBE`` or ``UPDATE`` (SparqlError otherwise)."""
    if not isinstance(query, str) or not query.strip():
        raise SparqlError("empty SPARQL query")
    rest = query[_PROLOGUE.match(query).end():]
    word = re.match(r"[A-Za-z]+", rest)
    kw = word.group(0).upper() if word else ""
    if kw in ("SELECT", "ASK", "CONSTRUCT", "DESCRIBE"):
        return kw
    if kw in _UPDATE_WORDS:
        return "UPDATE"
    if not rest.strip():  # prologue only: an empty update is a valid SPARQL 1.1 request
        return "UPDATE"
    where = _position(query, len(query) - len(rest))
    raise SparqlError(f"malformed SPARQL at {where}: expected SELECT, ASK, CONSTRUCT, DESCRIBE "
                      "or an update operation")


def with_prefixes(query: str) -> tuple[str, int]:
    """The query with a ``PREFIX`` line in front for each KB prefix it does not declare, and
    the number of lines added (so an error position can be given in the user's own text)."""
    head = _PROLOGUE.match(query).end()
    declared = {m.group(1) for m in _DECLARED.finditer(query[:head])}
    missing = [f"PREFIX {p}: <{iri}>\n" for p, iri in PREFIXES.items() if p not in declared]
    return "".join(missing) + query, len(missing)


def has_dataset(query: str) -> bool:
    """Whether the query names its own dataset (``FROM`` or ``FROM NAMED``)."""
    return _FROM.search(blank_lexemes(query)) is not None


def with_using(update: str, using: Iterable[str] = (), using_named: Iterable[str] = ()) -> str:
    """Apply the protocol's ``using-graph-uri``/``using-named-graph-uri`` parameters: a
    ``USING``/``USING NAMED`` clause before the ``WHERE`` of every ``DELETE``/``INSERT ...
    WHERE`` operation (SPARQL 1.1 Protocol, section 2.2.3). An update that has its own
    ``USING`` or ``WITH`` together with the parameters is refused, as the protocol says."""
    using, using_named = list(using), list(using_named)
    if not using and not using_named:
        return update
    blank = blank_lexemes(update)
    clause = "".join(f" USING <{g}>" for g in using) + \
        "".join(f" USING NAMED <{g}>" for g in using_named) + " "
    inserts: list[int] = []
    depth, saw_template, shorthand = 0, False, False
    prev = ""
    for m in _KEYWORD.finditer(blank):
        word, brace = m.group(1), m.group(2)
        if brace:
            depth += {"{": 1, "}": -1}.get(brace, 0)
            if brace == ";" and depth == 0:
                saw_template = shorthand = False
            prev = brace
            continue
        if depth:
            continue
        w = word.upper()
        if w in ("WITH", "USING"):
            raise SparqlError("the update has its own USING or WITH clause; it cannot also take "
                              "using-graph-uri or using-named-graph-uri (SPARQL 1.1 Protocol)")
        if w in ("DELETE", "INSERT"):
            saw_template = True
        elif w == "WHERE":
            if prev.upper() == "DELETE":
                shorthand = True  # DELETE WHERE { ... }: no dataset clause possible
            elif saw_template and not shorthand:
                inserts.append(m.start())
        prev = w
    for pos in reversed(inserts):
        update = update[:pos] + clause.lstrip() + update[pos:]
    return update


def where_patterns(update: str) -> list[str]:
    """The ``WHERE { ... }`` group patterns of an update (and the pattern of each ``DELETE
    WHERE { ... }``), as text: what :meth:`kb.KnowledgeBase.execute` counts, under the time
    limit, before it sends an update it must bound."""
    blank = blank_lexemes(update)
    out = []
    for m in re.finditer(r"\bWHERE\s*\{", blank, re.IGNORECASE):
        start, depth = m.end() - 1, 0
        for i in range(start, len(blank)):
            if blank[i] == "{":
                depth += 1
            elif blank[i] == "}":
                depth -= 1
                if depth == 0:
                    out.append(update[start:i + 1])
                    break
    return out


def update_dataset(update: str) -> str:
    """The dataset an update's WHERE reads, as ``FROM``/``FROM NAMED`` clauses for a query that
    counts its solutions: each ``USING``, ``USING NAMED`` and ``WITH`` graph of the update (for
    several operations, all of them: a count over more graphs only bounds more)."""
    blank = blank_lexemes(update)
    clauses = []
    for m in re.finditer(r"(?<![?$\w:.-])(USING\s+NAMED|USING|WITH)\b", blank, re.IGNORECASE):
        iri = re.match(r"\s*(<[^<>\s]*>)", update[m.end():])  # IRIs are blanked in ``blank``
        if iri is None:
            continue  # a prefixed name: the count reads the default graph (bounds less)
        iri = iri.group(1)
        word = " ".join(m.group(1).upper().split())
        clauses.append(("FROM NAMED " if word == "USING NAMED" else "FROM ") + iri)
    return " ".join(dict.fromkeys(clauses))


def syntax_error(text: str, message: str, update: bool, offset_lines: int = 0) -> SparqlError:
    """A :class:`SparqlError` for an engine's parse error ``message`` (Oxigraph writes
    ``error at LINE:COLUMN: expected ...``), the line counted in the text the user wrote
    (``offset_lines`` declarations were added in front of it)."""
    what = "update" if update else "query"
    m = re.search(r"(?:error at |at )(\d+):(\d+)(?:-\d+:\d+)?:?\s*(.*)", message, re.DOTALL)
    if m is None:
        return SparqlError(f"malformed SPARQL {what}: {_short(message)}")
    line, col, rest = int(m.group(1)) - offset_lines, int(m.group(2)), m.group(3)
    if line < 1:
        line = 1
    return SparqlError(f"malformed SPARQL {what} at line {line}, column {col}: {_short(rest)}")


def _short(message: str) -> str:
    """An engine message cut to something a person reads: long 'expected one of' lists of
    character classes are summarised."""
    text = " ".join(message.split())
    m = re.match(r"(expected one of )(.*)", text)
    if m:
        items = [i.strip() for i in re.split(r",\s*(?![^\[]*\])", m.group(2)) if i.strip()]
        words = [i for i in items if not i.startswith("[")]
        more = len(items) - len(words[:8])
        text = m.group(1) + ", ".join(words[:8]) + (f" (and {more} more)" if more > 0 else "")
    return text[:300]


def _position(text: str, index: int) -> str:
    line = text.count("\n", 0, index) + 1
    col = index - (text.rfind("\n", 0, index) + 1) + 1
    return f"line {line}, column {col}"
