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


def read_bytes(path: Path) -> bytes:
    """A file's bytes, or OntologyError naming the file when it is missing or unreadable."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise OntologyError(f"{path}: no such file") from None
    except OSError as exc:
        raise OntologyError(f"{path}: cannot read ({exc.strerror})") from None


def parse_ontology_file(path: str | Path, fmt: str | None = None) -> Graph:
    """Parse an RDF file into a new rdflib Graph.

    Raises :class:`OntologyError` naming the file (and the line, where the parser reports one)
    when the file is missing, unreadable or malformed, or holds no triples at all.
    """
    path = Path(path)
    data = read_bytes(path)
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


# --------------------------------------------------------------------------- for the store

_OWL_XML = b"http://www.w3.org/2002/07/owl#"
_documents: dict[tuple[str, str], tuple[str, bytes, int]] = {}


def file_digest(path: str | Path) -> str:
    """What decides whether a stored ontology is current: the file's bytes (a parsed graph's
    blank nodes get new ids on every parse, so a serialisation would never compare equal)."""
    import hashlib
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _is_owl_xml(head: bytes) -> bool:
    text = head.lstrip()
    return text.startswith(b"<") and b"<Ontology" in head and _OWL_XML in head \
        and b"rdf:RDF" not in head


def ontology_document(path: str | Path) -> tuple[str, bytes, int]:
    """An ontology file as ``(ontology IRI, N-Triples bytes, triple count)``, parsed once per
    file content in this process.

    RDF/XML (as Protégé writes it), Turtle and N-Triples are parsed by Oxigraph's parsers
    (WordNet's 82k classes in about a second); OWL/XML by owlready2. A malformed file is
    parsed again by rdflib for an error that names the line (:func:`parse_ontology_file`).
    """
    import pyoxigraph as ox
    path = Path(path)
    data = read_bytes(path)
    import hashlib
    key = (str(path.resolve()), hashlib.sha256(data).hexdigest())
    cached = _documents.get(key)
    if cached is not None:
        return cached
    head = data[:4096]
    if _is_owl_xml(head):
        nt = _owl_xml_ntriples(path)
        triples = list(ox.parse(nt, format=ox.RdfFormat.N_TRIPLES))
    else:
        fmt = {"xml": ox.RdfFormat.RDF_XML, "turtle": ox.RdfFormat.TURTLE,
               "nt": ox.RdfFormat.N_TRIPLES, "n3": ox.RdfFormat.N3}[guess_format(path, head[:256])]
        try:
            triples = list(ox.parse(data, format=fmt, base_iri=path.resolve().as_uri()))
        except SyntaxError:
            parse_ontology_file(path)  # raises the positioned OntologyError
            raise OntologyError(f"{path}: malformed RDF") from None
    if not triples:
        raise OntologyError(f"{path}: holds no RDF triples")
    iri = None
    owl_ontology = "http://www.w3.org/2002/07/owl#Ontology"
    rdf_type = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
    lines = []
    for t in triples:
        if iri is None and t.predicate.value == rdf_type and t.object.value == owl_ontology \
                and isinstance(t.subject, ox.NamedNode):
            iri = t.subject.value
        lines.append(f"{t.subject} {t.predicate} {t.object} .\n")
    result = (iri or path.resolve().as_uri(), "".join(lines).encode(), len(triples))
    _documents[key] = result
    return result


def _owl_xml_ntriples(path: Path) -> bytes:
    """OWL/XML read by owlready2 into a scratch World, written out as N-Triples."""
    import io
    import owlready2
    world = owlready2.World()
    try:
        try:
            world.get_ontology(path.resolve().as_uri()).load(fileobj=open(path, "rb"),
                                                             format="owlxml")
        except Exception as exc:  # owlready2 raises many types for bad input
            raise OntologyError(f"{path}: malformed OWL/XML: {_first_line(exc)}") from None
        out = io.BytesIO()
        world.save(out, format="ntriples")
        return out.getvalue()
    finally:
        world.close()
