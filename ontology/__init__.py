"""The TBox: ``taskkb.owl`` (RDF/XML, the source of truth, editable in Protégé) and its loader.

This package never touches the store; ``kb/`` loads the parsed triples into its owlready2 World.
"""

from pathlib import Path

from ontology.errors import OntologyError
from ontology.loader import parse_ontology_file
from ontology.vocab import KB_NAMESPACE, NAMESPACE, ONTOLOGY_IRI, PREFIXES, TK

#: the TBox shipped with taskkb
TBOX_PATH = Path(__file__).with_name("taskkb.owl")

__all__ = ["TBOX_PATH", "TK", "NAMESPACE", "KB_NAMESPACE", "ONTOLOGY_IRI", "PREFIXES",
           "OntologyError", "parse_ontology_file"]
