"""Pure algorithms over the ontology and the stored structures (no I/O of their own)."""

from reasoning.similarity import Similarity, most_similar, similarity, wu_palmer
from reasoning.taxonomy import Taxonomy, build_taxonomy, taxonomy

__all__ = ["wu_palmer", "similarity", "most_similar", "Similarity", "Taxonomy", "taxonomy",
           "build_taxonomy"]
