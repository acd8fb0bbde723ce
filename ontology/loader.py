"""Reading OWL files (RDF/XML or Turtle) into rdflib graphs with errors that name file and line.

Parsing happens before anything touches a store, so a malformed file cannot leave a KB
half-loaded. owlready2 only reads RDF/XML, N-Triples and OWL/XML, so ``kb/`` hands it the
N-Triples of the graph parsed here, which also makes Turtle extension files work.
"""

from __future__ import annotations

import re
from pathlib import Path
from xml.sax import SAXParseException

from rdflib import Graph
from rdflib.namespace import OWL, RDF

from ontology.errors import OntologyError

_FORMATS = {".owl": "xml", ".rdf": "xml", ".xml": "xml", ".ttl": "turtle", ".turtle": "turtle",
            ".nt": "nt", ".n3": "n3"}


def guess_format(path: Path, head: bytes) -> str:
    """The rdflib parser name for ``path``: by extension, else by sniffing the first bytes."""
    fmt = _FORMATS.get(path.suffix.lower())
    if fmt:
        return fmt
    text = head.lstrip()
    if text.startswith(b"<"):
        return "xml"
    return "turtle"


def parse_ontology_file(path: str | Path, fmt: str | None = None) -> Graph:
    """Parse an RDF file into a new rdflib Graph.

    Raises :class:`OntologyError` naming the file (and the line, where the parser reports one)
    when the file is missing, unreadable or malformed, or holds no triples at all.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise OntologyError(f"{path}: no such file") from None
    except OSError as exc:
        raise OntologyError(f"{path}: cannot read ({exc.strerror})") from None
    fmt = fmt or guess_format(path, data[:256])
    graph = Graph()
    try:
        graph.parse(data=data, format=fmt, publicID=path.resolve().as_uri())
    except SAXParseException as exc:
        raise OntologyError(f"{path}:{exc.getLineNumber()}:{exc.getColumnNumber()}: "
                            f"malformed RDF/XML: {exc.getMessage()}") from None
    except Exception as exc:  # rdflib raises many unrelated types for bad input
        raise OntologyError(f"{path}:{_line_of(exc)}malformed {fmt}: {_first_line(exc)}") from None
    if len(graph) == 0:
        raise OntologyError(f"{path}: holds no RDF triples")
    return graph


def ontology_iri(graph: Graph, path: Path) -> str:
    """The IRI the file declares with ``owl:Ontology``, or one made from its file name."""
    for s in graph.subjects(RDF.type, OWL.Ontology):
        return str(s)
    return path.resolve().as_uri()


def _first_line(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _line_of(exc: Exception) -> str:
    match = re.search(r"line (\d+)", str(exc))
    return f"{match.group(1)}: " if match else " "
