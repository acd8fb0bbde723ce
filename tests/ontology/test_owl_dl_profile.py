"""Protégé-clean, checked: the OWL API (Debian's ``libowlapi-java``, the parser Protégé uses)
loads the TBox and a KB export in OWL 2 DL with no profile violation.

The export holds every seed example saved with provenance (an agent, PROV-O times, derivations,
demonstration records) and an archived version (``prov:invalidatedAtTime``): every PROV-O term
the KB writes. ``tests/ontology/OwlProfileCheck.java`` runs as a single-file Java program.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from rdflib import RDF, Graph, URIRef

from kb import examples
from kb.provenance import PROV, acting_as
from ontology import KB_NAMESPACE, TBOX_PATH

JAVA_DIR = Path("/usr/share/java")
CHECKER = Path(__file__).with_name("OwlProfileCheck.java")
#: the OWL API distribution jar and the Debian jars it needs at run time (found by loading
#: RDF/XML and Turtle with each left out); rdf4j's are many, so every unversioned one is taken
OWLAPI_JARS = ("owlapi-distribution", "guava", "commons-io", "commons-codec", "slf4j-api",
               "slf4j-nop", "caffeine", "commons-rdf-api", "atinject-jsr330-api", "jsr305",
               "hppcrt", "xz")


def owlapi_classpath() -> str | None:
    """The class path for the checker, or None when Java's OWL API is not installed."""
    jars = [JAVA_DIR / f"{name}.jar" for name in OWLAPI_JARS]
    rdf4j = sorted(p for p in JAVA_DIR.glob("rdf4j-*.jar") if not p.stem[-1].isdigit())
    if not all(j.exists() for j in jars) or not rdf4j:
        return None
    return ":".join(str(p) for p in jars + rdf4j)


def check_profile(*files: Path) -> subprocess.CompletedProcess:
    java, cp = shutil.which("java"), owlapi_classpath()
    if java is None:
        pytest.skip("no java on PATH (apt-get install default-jre-headless)")
    if cp is None:
        pytest.skip(f"the OWL API is not installed in {JAVA_DIR} (apt-get install libowlapi-java)")
    return subprocess.run([java, "-cp", cp, str(CHECKER), *map(str, files)],
                          capture_output=True, text=True, timeout=300)


def test_tbox_and_export_have_no_owl2_dl_violation(kb, tmp_path):
    with acting_as("alice"):
        for make in examples.ALL.values():
            kb.save(make())
    with acting_as("bob", how="api"):
        kb.save(examples.patrol_the_lab())  # replaces: an archived version with its PROV-O times
    assert any(v.reason == "replaced" for v in kb.versions("patrol the lab"))
    xml, ttl = tmp_path / "export.owl", tmp_path / "export.ttl"
    xml.write_bytes(kb.export("xml"))
    ttl.write_bytes(kb.export("turtle"))
    # the export really uses every PROV-O term on what the KB stores, not only declares it
    g = Graph().parse(ttl, format="turtle")
    used = {p for s, p, _o in g if str(s).startswith(KB_NAMESPACE)}
    for term in ("wasAttributedTo", "generatedAtTime", "invalidatedAtTime", "wasDerivedFrom"):
        assert URIRef(PROV + term) in used, term
    assert any(str(s).startswith(KB_NAMESPACE) for s in g.subjects(RDF.type, URIRef(PROV + "Agent")))
    run = check_profile(Path(TBOX_PATH), xml, ttl)
    assert run.returncode == 0, run.stdout + run.stderr
    for f in (TBOX_PATH, xml, ttl):
        assert f"{f}: 0 violations" in run.stdout


def test_checker_reports_an_undeclared_term(tmp_path):
    """The check can fail: a term used but not declared is a violation it names."""
    bad = tmp_path / "bad.ttl"
    bad.write_text("@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
                   "@prefix ex: <http://example.org/> .\n"
                   "<http://example.org/o> a owl:Ontology .\n"
                   "ex:a a owl:NamedIndividual ; ex:undeclared ex:b .\n")
    run = check_profile(bad)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "undeclared" in run.stdout.lower() and "http://example.org/undeclared" in run.stdout
