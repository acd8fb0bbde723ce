"""The documentation stays true: generated tables match the OWL file, examples match the KB."""

import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).parent.parent / "docs"


def test_ontology_tables_are_up_to_date():
    r = subprocess.run([sys.executable, str(DOCS / "gen_ontology_doc.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_every_sparql_example_in_the_docs_gives_the_output_shown():
    r = subprocess.run([sys.executable, str(DOCS / "examples_check.py")], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
