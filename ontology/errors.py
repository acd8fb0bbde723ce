"""One error hierarchy for the whole project.

It lives in the lowest layer so that every layer above can raise and catch it. ``service/`` maps
each class to an HTTP status in one exception handler; the CLI prints ``str(error)`` on one line.
Messages name the offending value and where it came from (a file, a term, a position).
"""

from __future__ import annotations


class TaskKBError(Exception):
    """Root of every error taskkb raises on purpose; catch this to catch "any taskkb error"."""

    #: HTTP status the service answers with; subclasses narrow it
    status_code = 400


class OntologyError(TaskKBError):
    """An OWL file is unreadable, malformed, or inconsistent; the message names the file and line."""

    status_code = 422


class KBFileError(TaskKBError):
    """A knowledge-base file is corrupt, foreign (not a taskkb quadstore) or cannot be opened."""

    status_code = 422


class UnknownTermError(TaskKBError):
    """A class or property name that no ontology in the KB defines."""

    status_code = 404


class NotFoundError(TaskKBError):
    """A stored structure (activity, graph, ...) with that label does not exist."""

    status_code = 404


class ConflictError(TaskKBError):
    """A label is already used by a stored structure of another kind."""

    status_code = 409


class SparqlError(TaskKBError):
    """A SPARQL query or update that does not parse or cannot be run; names line and column."""

    status_code = 400


class MalformedRDFError(TaskKBError):
    """An RDF document (a Graph Store body, an import) that does not parse; names the reason."""

    status_code = 400


class ValidationError(TaskKBError):
    """Input that does not have the shape the contract asks for; names the field."""

    status_code = 422


class BrokenStructureError(ValidationError):
    """A stored structure whose triples break the SHACL shapes of its kind (``ontology/shapes.ttl``),
    e.g. after a raw SPARQL update; the message names the shape, the node and the property.
    ``violations`` holds them as :class:`kb.validation.Violation` records."""

    status_code = 422

    def __init__(self, message: str, violations: tuple = ()) -> None:
        super().__init__(message)
        self.violations = tuple(violations)


class AuthError(TaskKBError):
    """A request that changes the KB came without the right bearer token."""

    status_code = 401


class BackendUnavailableError(TaskKBError):
    """The remote SPARQL server holding the KB did not answer; nothing was half-written."""

    status_code = 503


class ToolMissingError(TaskKBError):
    """A program taskkb runs is not installed (Graphviz's ``dot`` for structure pictures)."""

    status_code = 503


class BusyError(TaskKBError):
    """The service already does as much of some work as it takes at once (streaming runs)."""

    status_code = 503
