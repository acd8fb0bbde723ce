"""HermiT's verdict on an extension ontology, before the KB accepts it (owlready2 runs HermiT).

The TBox and the extension are loaded into a scratch owlready2 World, never the KB's store,
and classified; an inconsistent ABox or a class made unsatisfiable is an :class:`OntologyError`
naming the file. A Java reasoner failure becomes a named error at this boundary too. Without
Java (HermiT is a Java program) the check is skipped.
"""

from __future__ import annotations

import io
import shutil
from pathlib import Path

from ontology.errors import OntologyError
from ontology.vocab import ONTOLOGY_IRI


def check_consistent(tbox_nt: bytes, path: Path, extra_iri: str, extra_nt: bytes) -> None:
    """Classify TBox + extension (both as N-Triples) with HermiT; OntologyError if the
    extension contradicts the TBox or makes a class unsatisfiable."""
    if shutil.which("java") is None:
        return
    import owlready2
    scratch = owlready2.World()
    try:
        onto = scratch.get_ontology(ONTOLOGY_IRI + "#")
        onto.load(fileobj=io.BytesIO(tbox_nt), format="ntriples")
        ext = scratch.get_ontology(extra_iri + "#extension")
        ext.load(fileobj=io.BytesIO(extra_nt), format="ntriples")
        try:
            with ext:
                owlready2.sync_reasoner_hermit(scratch, infer_property_values=False, debug=0)
        except owlready2.OwlReadyInconsistentOntologyError:
            raise OntologyError(f"{path}: inconsistent with the taskkb TBox "
                                "(HermiT found a contradiction)") from None
        except Exception as exc:  # the Java side failed for another reason: report, don't crash
            raise OntologyError(f"{path}: HermiT could not classify it ({_first(exc)})") from None
        bad = [c.iri for c in scratch.inconsistent_classes() if c is not owlready2.Nothing]
        if bad:
            names = ", ".join(b.rsplit("#", 1)[-1].rsplit("/", 1)[-1] for b in bad[:5])
            raise OntologyError(f"{path}: makes these classes unsatisfiable: {names}")
    finally:
        scratch.close()


def _first(exc: Exception) -> str:
    lines = [ln for ln in str(exc).splitlines() if ln.strip()]
    return lines[-1][:200] if lines else type(exc).__name__
