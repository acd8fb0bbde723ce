"""The project's error hierarchy, re-exported where the store's users look for it.

Defined in :mod:`ontology.errors` (the lowest layer) so every layer can raise it.
"""

from ontology.errors import (AuthError, ConflictError, KBFileError, NotFoundError, OntologyError,
                             SparqlError, TaskKBError, UnknownTermError, ValidationError)

__all__ = ["TaskKBError", "OntologyError", "KBFileError", "UnknownTermError", "NotFoundError",
           "ConflictError", "SparqlError", "ValidationError", "AuthError"]
