"""The SPARQL 1.1 Protocol endpoint (issue 6 part 1) and the OpenAPI document (part 2).

Two halves: standard clients (SPARQLWrapper, rdflib's SPARQLStore and SPARQLUpdateStore)
against a real ``taskkb serve`` process on loopback, and the app through TestClient for
content negotiation, errors, the time limit and the service description. Both run on each
backend: the embedded file, and the remote KB in a real Oxigraph server (issue 6 part 4).
"""

from __future__ import annotations

import csv
import io
import json
import threading
import time
import urllib.error

import httpx
import pytest
from rdflib import BNode, Graph, Literal, Namespace, URIRef
from rdflib.graph import DATASET_DEFAULT_GRAPH_ID
from rdflib.namespace import RDF, RDFS
from rdflib.plugins.stores.sparqlstore import SPARQLStore, SPARQLUpdateStore
from rdflib.query import Result
from SPARQLWrapper import CSV, JSON, JSONLD, POST, POSTDIRECTLY, RDFXML, TSV, TURTLE, XML
from SPARQLWrapper import SPARQLWrapper
from SPARQLWrapper.SPARQLExceptions import QueryBadFormed, Unauthorized

from kb import KnowledgeBase, examples
from tests.conftest import TOKEN
from tests.service.test_serve import serving

# SPARQLWrapper and rdflib's JSON-LD parser still build ConjunctiveGraphs
pytestmark = pytest.mark.filterwarnings("ignore:ConjunctiveGraph is deprecated")

TK = Namespace("http://taskkb.org/ontology#")
KBNS = Namespace("http://taskkb.org/kb/")
XSD = Namespace("http://www.w3.org/2001/XMLSchema#")  # plain: pytest probes module globals
SD = Namespace("http://www.w3.org/ns/sparql-service-description#")
LIVE_TOKEN = "live-token"
LIVE_LIMIT = 2.0  # the real server's --sparql-timeout

SUBCLASSES = "SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean } ORDER BY ?c"
PATROL = ('SELECT ?i ?a WHERE { ?t rdfs:label "patrol the lab" ; tk:hasItem ?i . '
          'OPTIONAL { ?i tk:activityLabel ?a } } ORDER BY ?i')
# a cross product of the whole store three times: billions of rows, native engine
RUNAWAY = "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }"
# the same through rdflib's evaluator (owlready2 has no MINUS)
RUNAWAY_RDFLIB = "SELECT * WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i MINUS { ?a ?b ?i } }"
RUNAWAY_CONSTRUCT = "CONSTRUCT { ?a ?b ?i } WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }"
# an update's WHERE reads the default graph unless told otherwise: this one reads the TBox
RUNAWAY_UPDATE = ("INSERT { ?a tk:seen ?i } USING <http://taskkb.org/ontology> "
                  "WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }")
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }"


@pytest.fixture(params=["embedded", pytest.param("remote", marks=pytest.mark.remote)])
def client(request, kb_path, served_template):
    """The app over each backend in turn (the embedded one on a copy of the session's served
    template, the remote one on an emptied Oxigraph server)."""
    from fastapi.testclient import TestClient

    from service.app import create_app
    from tests.conftest import new_kb
    location = (new_kb(served_template, kb_path) if request.param == "embedded"
                else request.getfixturevalue("remote_url"))
    with TestClient(create_app(location, token=TOKEN)) as c:
        yield c


# ------------------------------------------------------------------ a real `taskkb serve`
@pytest.fixture(scope="module", params=["embedded", "remote"])
def live(request, tmp_path_factory):
    """A served KB holding the seed cases, and what the embedded API answers for PATROL; on
    each backend (the remote one on an Oxigraph server of its own)."""
    from contextlib import ExitStack

    from tests.oxigraph import OxigraphServer
    folder = tmp_path_factory.mktemp("live")
    with ExitStack() as stack:
        location = folder / "kb.sqlite3"
        if request.param == "remote":
            location = stack.enter_context(OxigraphServer()).url
        with KnowledgeBase.open(location) as kb:
            kb.save(examples.patrol_the_lab())
            kb.save(examples.cooking_graph())
            patrol = kb.sparql(PATROL)
        server = stack.enter_context(serving(location, "--token", LIVE_TOKEN, "--sparql-timeout",
                                             str(LIVE_LIMIT), log_dir=folder))
        server.patrol = patrol
        yield server


def wrapper(live, fmt=JSON, token: str | None = None) -> SPARQLWrapper:
    client = SPARQLWrapper(live.url + "/sparql", updateEndpoint=live.url + "/sparql")
    client.setReturnFormat(fmt)
    if token:
        client.addCustomHttpHeader("Authorization", f"Bearer {token}")
    return client


def test_sparqlwrapper_select_needs_no_prefix_declarations(live):
    client = wrapper(live)
    client.setQuery(SUBCLASSES)
    body = client.queryAndConvert()
    assert body["head"]["vars"] == ["c"]
    assert [b["c"] for b in body["results"]["bindings"]] == [
        {"type": "uri", "value": str(TK.Sweep)}, {"type": "uri", "value": str(TK.Wipe)}]


def test_sparqlwrapper_answers_what_the_embedded_api_answers(live):
    """The README's query over the seed task "patrol the lab" (seed 000, fig. 7)."""
    client = wrapper(live)
    client.setQuery(PATROL)
    rows = [[b[v]["value"] if v in b else None for v in ("i", "a")]
            for b in client.queryAndConvert()["results"]["bindings"]]
    assert rows == [[str(i), None if a is None else str(a)] for i, a in live.patrol]
    assert rows[-1][1] == "drive around the lab"  # item 2 runs that task


@pytest.mark.parametrize("fmt", [XML, CSV, TSV])
def test_sparqlwrapper_select_in_xml_csv_tsv(live, fmt):
    client = wrapper(live, fmt)
    client.setQuery(SUBCLASSES)
    result = client.query()
    assert result.response.status == 200
    converted = result.convert()
    if fmt == XML:
        uris = [n.firstChild.data for n in converted.getElementsByTagName("uri")]
        assert uris == [str(TK.Sweep), str(TK.Wipe)]
    elif fmt == CSV:
        assert converted.decode().split("\r\n")[:3] == ["c", str(TK.Sweep), str(TK.Wipe)]
    else:
        assert converted.decode().splitlines()[:3] == ["?c", f"<{TK.Sweep}>", f"<{TK.Wipe}>"]


def test_sparqlwrapper_ask_and_construct(live):
    client = wrapper(live)
    client.setQuery("ASK { tk:Wipe rdfs:subClassOf tk:Clean }")
    assert client.queryAndConvert() == {"head": {}, "boolean": True}
    client.setQuery("ASK { tk:Wipe rdfs:subClassOf tk:Sweep }")
    assert client.queryAndConvert()["boolean"] is False
    construct = "CONSTRUCT { ?c rdfs:subClassOf tk:Clean } WHERE { ?c rdfs:subClassOf tk:Clean }"
    for fmt in (RDFXML, JSONLD):
        client = wrapper(live, fmt)
        client.setQuery(construct)
        g = client.queryAndConvert()
        assert set(g) == {(TK.Sweep, RDFS.subClassOf, TK.Clean),
                          (TK.Wipe, RDFS.subClassOf, TK.Clean)}
    client = wrapper(live, TURTLE)
    client.setQuery(construct)
    g = Graph().parse(data=client.queryAndConvert().decode(), format="turtle")
    assert (TK.Wipe, RDFS.subClassOf, TK.Clean) in g and len(g) == 2


def test_sparqlwrapper_update_needs_the_token(live):
    client = wrapper(live)
    client.setMethod(POST)
    client.setQuery('INSERT DATA { kb:paul a tk:Person ; rdfs:label "Paul" }')
    with pytest.raises(Unauthorized):
        client.query()
    ask = wrapper(live)
    ask.setQuery('ASK { kb:paul a tk:Person }')
    assert ask.queryAndConvert()["boolean"] is False  # the refused update changed nothing
    for method, label in ((None, "Paul"), (POSTDIRECTLY, "Paula")):
        client = wrapper(live, token=LIVE_TOKEN)
        client.setMethod(POST)
        if method:
            client.setRequestMethod(method)  # an application/sparql-update body
        client.setQuery(f'INSERT DATA {{ kb:paul a tk:Person ; rdfs:label "{label}" }}')
        assert client.query().response.status == 204
    ask.setQuery('SELECT ?l WHERE { kb:paul rdfs:label ?l } ORDER BY ?l')
    assert [b["l"]["value"] for b in ask.queryAndConvert()["results"]["bindings"]] == [
        "Paul", "Paula"]


def test_sparqlwrapper_malformed_query_names_the_position(live):
    client = wrapper(live)
    client.setQuery("SELECT ?c WHERE { ?c rdfs:subClassOf tk:Clean ")
    with pytest.raises(QueryBadFormed) as err:
        client.query()
    assert "line 1, column" in str(err.value)


def test_rdflib_sparqlstore_reads_the_kb(live):
    g = Graph(SPARQLStore(live.url + "/sparql"))
    assert (TK.Wipe, RDFS.subClassOf, TK.Clean) in g
    assert set(g.objects(TK.Sweep, RDFS.subClassOf)) == {TK.Clean}
    rows = list(g.query(SUBCLASSES))
    assert [r.c for r in rows] == [TK.Sweep, TK.Wipe]
    assert g.query("ASK { tk:Clean rdfs:subClassOf tk:RemoveSomething }").askAnswer is True
    built = g.query("CONSTRUCT { ?c a tk:CleaningKind } WHERE { ?c rdfs:subClassOf tk:Clean }")
    assert set(built.graph.subjects(RDF.type, TK.CleaningKind)) == {TK.Sweep, TK.Wipe}


def test_rdflib_sparqlupdatestore_writes_with_the_token(live):
    url = live.url + "/sparql"
    store = SPARQLUpdateStore(url, url, headers={"Authorization": f"Bearer {LIVE_TOKEN}"})
    g = Graph(store, identifier=DATASET_DEFAULT_GRAPH_ID)
    g.add((KBNS.robby, RDF.type, TK.Robot))
    g.add((KBNS.robby, RDFS.label, Literal("Robby", lang="en")))
    reader = Graph(SPARQLStore(url))
    assert (KBNS.robby, RDF.type, TK.Robot) in reader
    assert set(reader.objects(KBNS.robby, RDFS.label)) == {Literal("Robby", lang="en")}
    g.remove((KBNS.robby, RDF.type, TK.Robot))
    assert (KBNS.robby, RDF.type, TK.Robot) not in reader
    anonymous = Graph(SPARQLUpdateStore(url, url), identifier=DATASET_DEFAULT_GRAPH_ID)
    with pytest.raises(urllib.error.HTTPError) as err:
        anonymous.add((KBNS.robby, RDF.type, TK.Robot))
    assert err.value.code == 401
    assert (KBNS.robby, RDF.type, TK.Robot) not in reader


def test_runaway_query_is_cut_off_while_the_server_keeps_answering(live):
    """The runaway holds the KB for at most the limit; /health never waits for it."""
    answers: dict = {}

    def runaway():
        started = time.monotonic()
        answers["r"] = httpx.get(live.url + "/sparql", params={"query": RUNAWAY}, timeout=60)
        answers["took"] = time.monotonic() - started

    thread = threading.Thread(target=runaway)
    thread.start()
    health = []
    while thread.is_alive() and len(health) < 200:
        started = time.monotonic()
        r = httpx.get(live.url + "/health", timeout=30)
        health.append((r.status_code, time.monotonic() - started, thread.is_alive()))
    started = time.monotonic()
    other = httpx.get(live.url + "/sparql", params={"query": SUBCLASSES}, timeout=60)
    other_took = time.monotonic() - started
    thread.join(60)
    r = answers["r"]
    assert r.status_code == 503 and "time limit" in r.json()["detail"]
    assert LIVE_LIMIT <= answers["took"] < LIVE_LIMIT + 8
    during = [h for h in health if h[2]]
    assert during and all(code == 200 for code, _, _ in during)
    assert max(took for _, took, _ in during) < 1.5
    assert other.status_code == 200 and other_took < LIVE_LIMIT + 8
    assert len(other.json()["results"]["bindings"]) == 2


# ------------------------------------------------------------------ TestClient
def select(client, query=SUBCLASSES, accept=None, **params):
    headers = {"Accept": accept} if accept else {}
    return client.get("/sparql", params={"query": query, **params}, headers=headers)


def update(client, text, auth=None):
    return client.post("/sparql", content=text, headers={
        "Content-Type": "application/sparql-update", **(auth or {})})


def count(client) -> int:
    return int(select(client, COUNT).json()["results"]["bindings"][0]["n"]["value"])


@pytest.mark.parametrize("accept, media", [
    (None, "application/sparql-results+json"),
    ("*/*", "application/sparql-results+json"),
    ("application/json", "application/sparql-results+json"),
    ("application/sparql-results+xml", "application/sparql-results+xml"),
    ("text/csv", "text/csv"),
    ("text/tab-separated-values", "text/tab-separated-values"),
    ("text/csv;q=0.5, application/sparql-results+xml", "application/sparql-results+xml"),
    ("application/sparql-results+json;q=0.1, text/*;q=0.9", "text/csv"),
    ("text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8",
     "application/sparql-results+xml"),
])
def test_select_content_negotiation(reader, accept, media):
    r = select(reader, accept=accept)
    assert r.status_code == 200 and r.headers["content-type"].split(";")[0] == media
    if media.endswith("json"):
        values = [b["c"]["value"] for b in r.json()["results"]["bindings"]]
    elif media.endswith("xml"):
        parsed = Result.parse(io.BytesIO(r.content), format="xml")
        values = [str(row[0]) for row in parsed]
    elif media == "text/csv":
        values = [row[0] for row in list(csv.reader(io.StringIO(r.text)))[1:]]
    else:
        values = [line.strip("<>") for line in r.text.splitlines()[1:]]
    assert values == [str(TK.Sweep), str(TK.Wipe)]


def test_literals_keep_their_datatype_and_language(client, auth):
    assert update(client, 'INSERT DATA { kb:kevin rdfs:label "Kevin"@en ; tk:height 1.8 ; '
                          'tk:age 42 ; tk:tall true ; tk:born "1990-05-01"^^xsd:date ; '
                          'tk:note "a\\tb" ; tk:knows kb:paul }', auth).status_code == 204
    query = "SELECT ?p ?o WHERE { kb:kevin ?p ?o }"
    body = select(client, query).json()
    got = {b["p"]["value"]: b["o"] for b in body["results"]["bindings"]}
    assert got[str(RDFS.label)] == {"type": "literal", "value": "Kevin", "xml:lang": "en"}
    assert got[str(TK.age)] == {"type": "literal", "value": "42", "datatype": str(XSD.integer)}
    assert got[str(TK.tall)]["datatype"] == str(XSD.boolean)
    assert got[str(TK.height)]["datatype"] == str(XSD.decimal)
    assert got[str(TK.born)] == {"type": "literal", "value": "1990-05-01",
                                 "datatype": str(XSD.date)}
    assert got[str(TK.note)] == {"type": "literal", "value": "a\tb"}
    assert got[str(TK.knows)] == {"type": "uri", "value": str(KBNS.paul)}
    xml = Result.parse(io.BytesIO(select(client, query, "application/sparql-results+xml")
                                  .content), format="xml")
    terms = {row[0]: row[1] for row in xml}
    assert terms[RDFS.label] == Literal("Kevin", lang="en")
    assert terms[TK.born] == Literal("1990-05-01", datatype=XSD.date)
    tsv = dict(line.split("\t", 1) for line in
               select(client, query, "text/tab-separated-values").text.splitlines()[1:])
    assert tsv[f"<{RDFS.label}>"] == '"Kevin"@en' and tsv[f"<{TK.age}>"] == "42"
    assert tsv[f"<{TK.note}>"] == '"a\\tb"'  # a tab inside a term is escaped
    # the rdflib path (MINUS) keeps them too
    body = select(client, "SELECT ?o WHERE { kb:kevin ?p ?o MINUS { kb:kevin tk:knows ?o } }"
                  ).json()
    assert {"type": "literal", "value": "Kevin", "xml:lang": "en"} in [
        b["o"] for b in body["results"]["bindings"]]


def test_ask_in_every_result_format(reader):
    ask = "ASK { tk:Wipe rdfs:subClassOf tk:Clean }"
    assert select(reader, ask).json() == {"head": {}, "boolean": True}
    xml = Result.parse(io.BytesIO(select(reader, ask, "application/sparql-results+xml").content),
                       format="xml")
    assert xml.askAnswer is True
    # the specs define no CSV/TSV for ASK: the engine writes the bare word
    assert select(reader, ask, "text/csv").text.split() == ["true"]
    assert select(reader, "ASK { tk:Wipe a tk:Nothing }", "text/tab-separated-values"
                  ).text.split() == ["false"]


@pytest.mark.parametrize("accept, media, fmt", [
    (None, "text/turtle", "turtle"),
    ("application/rdf+xml", "application/rdf+xml", "xml"),
    ("application/n-triples", "application/n-triples", "nt"),
    ("application/ld+json", "application/ld+json", "json-ld"),
    ("application/sparql-results+json, text/turtle;q=0.2", "text/turtle", "turtle"),
])
def test_construct_and_describe_formats(reader, accept, media, fmt):
    headers = {"Content-Type": "application/sparql-query", **({"Accept": accept} if accept else {})}
    r = reader.post("/sparql", headers=headers, content="CONSTRUCT { ?c rdfs:subClassOf "
                    "tk:Clean } WHERE { ?c rdfs:subClassOf tk:Clean }")
    assert r.status_code == 200 and r.headers["content-type"].split(";")[0] == media
    g = Graph().parse(data=r.text, format=fmt)
    assert set(g) == {(TK.Sweep, RDFS.subClassOf, TK.Clean), (TK.Wipe, RDFS.subClassOf, TK.Clean)}
    r = reader.get("/sparql", params={"query": "DESCRIBE tk:Wipe"}, headers=headers)
    assert r.status_code == 200
    assert (TK.Wipe, RDFS.subClassOf, TK.Clean) in Graph().parse(data=r.text, format=fmt)


def test_query_by_form_post_and_direct_post(reader):
    r = reader.post("/sparql", data={"query": 'SELECT ?from WHERE { ?from rdfs:label '
                                              '"FROM the SERVICE, LOAD" }'})
    assert r.status_code == 200  # keywords inside strings and variable names are no keywords
    r = reader.post("/sparql", data={"query": SUBCLASSES})
    assert r.status_code == 200 and len(r.json()["results"]["bindings"]) == 2
    r = reader.post("/sparql", content=SUBCLASSES,
                    headers={"Content-Type": "application/sparql-query; charset=utf-8"})
    assert r.status_code == 200 and len(r.json()["results"]["bindings"]) == 2


@pytest.mark.parametrize("accept, query", [
    ("text/turtle", SUBCLASSES),
    ("image/png", SUBCLASSES),
    ("application/sparql-results+json;q=0", SUBCLASSES),
    ("text/csv", "CONSTRUCT { ?s ?p ?o } WHERE { tk:Wipe ?p ?o }"),
])
def test_unsupported_accept_is_406(reader, accept, query):
    r = select(reader, query, accept)
    assert r.status_code == 406
    assert accept in r.json()["detail"] and "offered" in r.json()["detail"]


@pytest.mark.parametrize("send", [
    lambda c: c.get("/sparql", params={"query": "SELECT ?x WHERE { ?x ?y }"}),
    lambda c: c.post("/sparql", data={"query": "SELECT ?x WHERE { ?x ?y }"}),
    lambda c: c.post("/sparql", content="SELECT ?x WHERE { ?x ?y }",
                     headers={"Content-Type": "application/sparql-query"}),
    lambda c: c.post("/sparql", data={"update": "INSERT DATA { kb:a kb:b }"},
                     headers={"Authorization": f"Bearer {TOKEN}"}),
])
def test_malformed_query_is_400_with_line_and_column(reader, send):
    r = send(reader)
    assert r.status_code == 400
    assert "line 1, column" in r.json()["detail"]


def test_from_names_a_graph_of_the_kb_and_never_reads_a_file(reader):
    r = reader.get("/sparql", params={"query": "SELECT * FROM <file:///etc/passwd> "
                                               "WHERE { ?s ?p ?o }"})
    assert r.status_code == 200 and r.json()["results"]["bindings"] == []


def test_dataset_parameters_choose_the_graphs(client, auth):
    r = client.put("/store", params={"graph": "urn:notes"}, content=b"<urn:a> <urn:b> 1 .",
                   headers={**auth, "Content-Type": "text/turtle"})
    assert r.status_code == 201
    ask = "ASK { <urn:a> <urn:b> 1 }"
    assert select(client, ask).json()["boolean"] is True  # the union
    r = client.get("/sparql", params={"query": ask, "default-graph-uri": "urn:other"})
    assert r.json()["boolean"] is False
    r = client.get("/sparql", params={"query": "SELECT ?g WHERE { GRAPH ?g { ?s ?p ?o } }",
                                      "named-graph-uri": "urn:notes"})
    assert r.json()["results"]["bindings"] == [{"g": {"type": "uri", "value": "urn:notes"}}]
    r = client.post("/sparql", data={"update": "INSERT { GRAPH <urn:copy> { ?s ?p ?o } } "
                                               "WHERE { ?s ?p ?o }",
                                     "using-graph-uri": "urn:notes"}, headers=auth)
    assert r.status_code == 204
    assert client.get("/store", params={"graph": "urn:copy"},
                      headers={"Accept": "application/n-triples"}).text.strip() == \
        '<urn:a> <urn:b> "1"^^<http://www.w3.org/2001/XMLSchema#integer> .'


def test_the_graph_store_protocol(client, auth):
    nt = {"Content-Type": "application/n-triples"}
    assert client.put("/store?graph=urn:g", content=b"<urn:a> <urn:b> <urn:c> .",
                      headers=nt).status_code == 401
    assert client.put("/store?graph=urn:g", content=b"<urn:a> <urn:b> <urn:c> .",
                      headers={**auth, **nt}).status_code == 201
    assert client.post("/store?graph=urn:g", content=b"<urn:a> <urn:b> <urn:d> .",
                       headers={**auth, **nt}).status_code == 204
    r = client.get("/store?graph=urn:g", headers={"Accept": "application/n-triples"})
    assert sorted(r.text.split("\n")[:2]) == ["<urn:a> <urn:b> <urn:c> .",
                                               "<urn:a> <urn:b> <urn:d> ."]
    assert "text/turtle" in client.get("/store?graph=urn:g").headers["content-type"]
    r = client.put("/store?graph=urn:g", content=b"<urn:a> <urn:b> .", headers={**auth, **nt})
    assert r.status_code == 400 and "malformed" in r.json()["detail"]
    assert len(client.get("/store?graph=urn:g", headers={"Accept": "application/n-triples"}
                          ).text.strip().splitlines()) == 2  # nothing half-written
    assert client.put("/store?graph=urn:g", content=b"x", headers={
        **auth, "Content-Type": "image/png"}).status_code == 415
    assert client.put("/store?graph=http://taskkb.org/kb/meta", content=b"",
                      headers={**auth, **nt}).status_code == 400
    assert client.get("/store").status_code == 400
    assert client.delete("/store?graph=urn:g", headers=auth).status_code == 204
    assert client.get("/store?graph=urn:g").status_code == 404
    assert client.delete("/store?graph=urn:g", headers=auth).status_code == 404


@pytest.mark.parametrize("send, words", [
    (lambda c: c.get("/sparql", params={"query": ""}), "empty"),
    (lambda c: c.get("/sparql", params={"query": "   "}), "empty"),
    (lambda c: c.get("/sparql", params=[("query", "ASK {}"), ("query", "ASK {}")]), "2 times"),
    (lambda c: c.get("/sparql", params={"query": "INSERT DATA { kb:a kb:b kb:c }"}), "update"),
    (lambda c: c.get("/sparql", params={"update": "INSERT DATA { kb:a kb:b kb:c }"}), "POST"),
    (lambda c: c.post("/sparql", data={"other": "x"}), "no query= or update="),
    (lambda c: c.post("/sparql", data={"query": "ASK {}", "update": "CLEAR ALL"}), "not both"),
    (lambda c: c.post("/sparql", data={"update": "ASK {}"},
                      headers={"Authorization": f"Bearer {TOKEN}"}), "ASK"),
    (lambda c: c.get("/sparql", params={"query": "ASK {}", "using-graph-uri": "http://x"}),
     "using-graph-uri: a parameter for an update"),
    (lambda c: c.post("/sparql", data={"update": "CLEAR DEFAULT", "default-graph-uri": "urn:x"},
                      headers={"Authorization": f"Bearer {TOKEN}"}),
     "default-graph-uri: a parameter for a query"),
    (lambda c: c.get("/sparql", params={"query": "ASK {}", "default-graph-uri": "not an iri"}),
     "is not an IRI"),
    (lambda c: c.get("/sparql", params={"query": "ASK {}", "timeout": "soon"}), "timeout"),
    (lambda c: c.get("/sparql", params={"query": "ASK {}", "timeout": "-1"}), "timeout"),
    (lambda c: c.get("/sparql", params={"query": "HELLO"}), "line 1, column 1"),
    # the server never fetches another resource for a client
    (lambda c: c.get("/sparql", params={"query": "SELECT * WHERE { SERVICE "
                                                  "<http://127.0.0.1:9/sparql> { ?s ?p ?o } }"}),
     "SERVICE: not supported"),
    (lambda c: c.post("/sparql", data={"update": "LOAD <file:///etc/hostname>"},
                      headers={"Authorization": f"Bearer {TOKEN}"}), "LOAD: not supported"),
    (lambda c: c.post("/sparql", content=b"ASK {\xff}",
                      headers={"Content-Type": "application/sparql-query"}), "UTF-8"),
])
def test_protocol_mistakes_are_400_naming_the_problem(reader, send, words):
    r = send(reader)
    assert r.status_code == 400, r.text
    assert words.lower() in r.json()["detail"].lower()


def test_other_bodies_are_415_and_huge_ones_413(reader):
    r = reader.post("/sparql", json={"query": "ASK {}"})
    assert r.status_code == 415 and "application/json" in r.json()["detail"]
    r = reader.post("/sparql", content="ASK {}")  # no Content-Type at all
    assert r.status_code == 415
    big = "ASK { kb:a kb:b \"" + "x" * 1_100_000 + "\" }"
    r = reader.post("/sparql", content=big, headers={"Content-Type": "application/sparql-query"})
    assert r.status_code == 413 and "1000000" in r.json()["detail"]


def test_update_needs_the_token_and_a_refused_one_changes_nothing(client, auth):
    before = count(client)
    insert = 'INSERT DATA { kb:kevin a tk:Person }'
    for headers in ({}, {"Authorization": "Bearer wrong"}, {"Authorization": "Basic x"}):
        r = update(client, insert, headers)
        assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer"
        r = client.post("/sparql", data={"update": insert}, headers=headers)
        assert r.status_code == 401
    assert count(client) == before
    assert update(client, insert, auth).status_code == 204
    assert count(client) == before + 1
    assert select(client, "ASK { kb:kevin a tk:Person }").json()["boolean"] is True
    r = client.post("/sparql", data={"update": "DELETE DATA { kb:kevin a tk:Person }"},
                    headers=auth)
    assert r.status_code == 204 and count(client) == before


def test_updates_are_open_when_the_app_has_no_token(kb_path):
    from fastapi.testclient import TestClient

    from service.app import create_app
    with TestClient(create_app(kb_path)) as c:
        assert update(c, "INSERT DATA { kb:kevin a tk:Person }").status_code == 204
        assert select(c, "ASK { kb:kevin a tk:Person }").json()["boolean"] is True


@pytest.mark.parametrize("query", [RUNAWAY, RUNAWAY_RDFLIB, RUNAWAY_CONSTRUCT])
def test_time_limit_stops_a_runaway_query(reader, query):
    reader.app.state.sparql_timeout = 0.3
    started = time.monotonic()
    r = select(reader, query)
    took = time.monotonic() - started
    assert r.status_code == 503 and "time limit of 0.3 s" in r.json()["detail"]
    assert took < 5
    assert select(reader).status_code == 200  # the KB answers the next query at once


def test_time_limit_rolls_back_a_runaway_update(client, auth):
    client.app.state.sparql_timeout = 0.3
    before = count(client)
    r = update(client, RUNAWAY_UPDATE, auth)
    assert r.status_code == 503 and "nothing was changed" in r.json()["detail"]
    assert count(client) == before
    assert select(client, "ASK { ?a tk:seen ?b }").json()["boolean"] is False


def test_timeout_parameter_lowers_the_limit_but_never_raises_it(reader):
    started = time.monotonic()
    r = select(reader, RUNAWAY, timeout="0.2")  # the app's limit is the default 10 s
    assert r.status_code == 503 and "0.2 s" in r.json()["detail"]
    assert time.monotonic() - started < 5
    reader.app.state.sparql_timeout = 0.3
    r = reader.post("/sparql", data={"query": RUNAWAY, "timeout": "100"})
    assert r.status_code == 503 and "0.3 s" in r.json()["detail"]


@pytest.mark.parametrize("accept, fmt", [(None, "turtle"), ("application/rdf+xml", "xml")])
def test_service_description(reader, accept, fmt):
    r = reader.get("/sparql", headers={"Accept": accept} if accept else {})
    assert r.status_code == 200
    g = Graph().parse(data=r.text, format=fmt)
    endpoint = URIRef("http://testserver/sparql")
    assert (endpoint, RDF.type, SD.Service) in g and (endpoint, SD.endpoint, endpoint) in g
    assert set(g.objects(endpoint, SD.supportedLanguage)) == {SD.SPARQL11Query,
                                                              SD.SPARQL11Update}
    formats = {str(f).rsplit("/", 1)[1] for f in g.objects(endpoint, SD.resultFormat)}
    assert {"SPARQL_Results_JSON", "SPARQL_Results_XML", "SPARQL_Results_CSV",
            "SPARQL_Results_TSV", "Turtle"} <= formats
    assert (endpoint, SD.feature, SD.UnionDefaultGraph) in g
    dataset = g.value(endpoint, SD.defaultDataset)
    assert isinstance(dataset, BNode) and g.value(dataset, SD.defaultGraph) is not None


# ------------------------------------------------------------------ OpenAPI
# every operation of DESIGN.md's HTTP table ({...} stands for any path parameter)
CONTRACT = [
    ("get", "/health"), ("get", "/ontology/classes/{}"), ("get", "/similarity"),
    ("get", "/repertoire"), ("post", "/dialog"), ("post", "/dialog/{}"),
    ("get", "/activities/{}"), ("get", "/activities/{}/description"),
    ("delete", "/activities/{}"), ("post", "/run"), ("post", "/taskmaps"),
    ("post", "/taskmaps/{}/plan"), ("post", "/graphs/{}/demonstrations"), ("get", "/graphs/{}"),
    ("post", "/graphs/{}/infer"), ("post", "/networks"), ("get", "/sparql"), ("post", "/sparql"),
]


def _shape(path: str) -> str:
    import re
    return re.sub(r"\{[^}]*\}", "{}", path)


def _routes(routes):
    """(path, methods) of every route, looking inside included routers."""
    for r in routes:
        inner = getattr(r, "original_router", None)
        if inner is not None:
            yield from _routes(inner.routes)
        elif getattr(r, "methods", None):
            yield r.path, r.methods


def test_openapi_lists_every_contract_operation(reader):
    doc = reader.get("/openapi.json").json()
    listed = {(m, _shape(p)): op for p, ops in doc["paths"].items() for m, op in ops.items()}
    routed = {(m.lower(), _shape(path)) for path, methods in _routes(reader.app.routes)
              for m in methods}
    missing = [op for op in CONTRACT if op in routed and op not in listed]
    assert not missing
    assert [op for op in CONTRACT if op not in routed] == []  # the whole contract is served
    for op in CONTRACT:
        assert listed[op].get("summary"), op


def test_openapi_documents_sparql_formats_and_errors(reader):
    doc = reader.get("/openapi.json").json()
    post = doc["paths"]["/sparql"]["post"]
    assert set(post["requestBody"]["content"]) == {"application/x-www-form-urlencoded",
                                                   "application/sparql-query",
                                                   "application/sparql-update"}
    assert {"200", "204", "400", "401", "406", "413", "415", "503"} <= set(post["responses"])
    assert {"application/sparql-results+json", "application/sparql-results+xml", "text/csv",
            "text/tab-separated-values", "text/turtle"} <= set(post["responses"]["200"]["content"])
    get = doc["paths"]["/sparql"]["get"]
    assert [p["name"] for p in get["parameters"]] == ["query", "timeout"]
    assert "422" not in get["responses"]  # protocol mistakes are 400, as the protocol says


def test_openapi_errors_have_the_string_detail_shape(reader):
    """Where a route documents its errors, the schema is the one the service sends."""
    doc = reader.get("/openapi.json").json()
    assert doc["components"]["schemas"]["ErrorDetail"]["properties"]["detail"]["type"] == \
        "string"
    for path in ("/health", "/ontology/classes/{name}", "/similarity", "/repertoire",
                 "/activities/{label}", "/graphs/{name}", "/graphs/{name}/infer", "/sparql"):
        for method, op in doc["paths"][path].items():
            for code, answer in op["responses"].items():
                if code.startswith(("4", "5")):
                    text = json.dumps(answer)
                    assert "HTTPValidationError" not in text, (method, path, code)
                    assert "ErrorDetail" in text or '"detail"' in text, (method, path, code)
    similarity = doc["paths"]["/similarity"]["get"]["responses"]["200"]
    assert "SimilarityOut" in json.dumps(similarity)


# ------------------------------------------------------------------ docs/service.md
def test_docs_curl_examples_work(live):
    """Every curl line of docs/service.md, run against the real server, succeeds (curl -f)."""
    import re
    import shutil
    import subprocess
    from pathlib import Path
    if shutil.which("curl") is None:
        pytest.skip("curl is not installed")
    doc = (Path(__file__).parents[2] / "docs" / "service.md").read_text()
    blocks = re.findall(r"```(\w+)\n(.*?)```", doc, re.DOTALL)
    commands = [line for lang, body in blocks if lang == "sh" for line in body.splitlines()
                if line.startswith("curl ")]
    assert len(commands) >= 7
    outputs = []
    for command in commands:
        r = subprocess.run(["bash", "-c", command.replace("http://127.0.0.1:8000", live.url)],
                           capture_output=True, text=True, timeout=60,
                           env={"PATH": "/usr/bin:/bin", "TOKEN": LIVE_TOKEN})
        assert r.returncode == 0, (command, r.stderr)
        outputs.append(r.stdout)
    shown = json.loads(next(body for lang, body in blocks if lang == "json"))
    got = json.loads(outputs[0])

    def key(b):
        return b["c"]["value"]
    assert got["head"] == shown["head"]
    assert sorted(got["results"]["bindings"], key=key) == \
        sorted(shown["results"]["bindings"], key=key)
    assert outputs[1].split() == ["c", str(TK.Sweep), str(TK.Wipe)]
    assert json.loads(outputs[2]) == {"head": {}, "boolean": True}
    assert any("sd:Service" in out for out in outputs)


def test_openapi_document_is_valid(reader):
    """One coherent document: valid OpenAPI, one operation id per operation."""
    validator = pytest.importorskip("openapi_spec_validator")
    doc = reader.get("/openapi.json").json()
    validator.validate(doc)
    ids = [op["operationId"] for ops in doc["paths"].values() for op in ops.values()]
    assert len(ids) == len(set(ids))
