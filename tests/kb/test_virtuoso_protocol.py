"""What OpenLink Virtuoso 7.2 does with the SPARQL 1.1 Protocol and Graph Store Protocol.

The facts a remote backend on Virtuoso depends on (issue #12, "Two real servers"; written down
in docs/service.md, "Virtuoso"), asserted on a real ``virtuoso-t`` started by tests/virtuoso.py.
Where Virtuoso departs from the standard the test says so in its name: these are the places a
backend must work around, and the test fails when a Virtuoso release changes one of them.
"""

from __future__ import annotations

import threading
import time

import httpx
import pytest

from tests.virtuoso import SYSTEM_GRAPHS, VirtuosoServer, virtuoso_binaries

pytestmark = pytest.mark.remote

JSON = "application/sparql-results+json"
EX = "http://example.org/"
BIG_DATA = "define sql:big-data-const 1 "  # see test_insert_data_size_needs_big_data_const


@pytest.fixture
def v(virtuoso_server, virtuoso_url):
    """The emptied server."""
    return virtuoso_server


def query(v, text: str, accept: str = JSON, **params) -> httpx.Response:
    return httpx.post(v.query_url, data={"query": text, **params}, headers={"Accept": accept},
                      timeout=30)


def update(v, text: str, **params) -> httpx.Response:
    return httpx.post(v.update_url, data={"update": text, **params}, timeout=30)


def rows(r: httpx.Response) -> list[dict]:
    assert r.status_code == 200, r.text[:300]
    return r.json()["results"]["bindings"]


def ask(v, text: str) -> bool:
    r = query(v, text)
    assert r.status_code == 200, r.text[:300]
    return r.json()["boolean"]


def triples(n: int, start: int = 0) -> str:
    return "\n".join(f"<{EX}n{i}> <{EX}next> <{EX}n{i + 1}> ." for i in range(start, start + n))


# ---------------------------------------------------------------------- endpoints
def test_queries_and_updates_share_the_sparql_endpoint(v):
    """One URL for both: a form ``update=``, an ``application/sparql-update`` body, a form
    ``query=`` (POST or GET)."""
    assert update(v, f'INSERT DATA {{ GRAPH <{EX}g> {{ <{EX}a> <{EX}p> "form" }} }}').status_code \
        == 200
    body = f'INSERT DATA {{ GRAPH <{EX}g> {{ <{EX}a> <{EX}p> "body" }} }}'
    r = httpx.post(v.update_url, content=body,
                   headers={"Content-Type": "application/sparql-update"}, timeout=30)
    assert r.status_code == 200
    got = rows(query(v, f"SELECT ?o WHERE {{ GRAPH <{EX}g> {{ ?s ?p ?o }} }}"))
    assert sorted(b["o"]["value"] for b in got) == ["body", "form"]
    r = httpx.get(v.query_url, params={"query": f"ASK {{ <{EX}a> ?p ?o }}"},
                  headers={"Accept": JSON}, timeout=30)
    assert r.status_code == 200 and r.json()["boolean"] is True


def test_a_sparql_query_body_gets_no_answer(v):
    """Departure: ``Content-Type: application/sparql-query`` is never answered (7.2 spins a
    core until the client hangs up), so a client must send queries as a form."""
    with pytest.raises(httpx.ReadTimeout):
        httpx.post(v.query_url, content="ASK {}", timeout=1.5,
                   headers={"Content-Type": "application/sparql-query", "Accept": JSON})


def test_updates_need_the_grant_the_harness_gives(v):
    """The anonymous ``SPARQL`` user may update only with the ``SPARQL_UPDATE`` role, which
    tests/virtuoso.py grants with isql-vt (a second grant is refused, and tolerated)."""
    out = v.isql("select count(*) from DB.DBA.SYS_ROLE_GRANTS where GI_SUPER = "
                 "(select U_ID from DB.DBA.SYS_USERS where U_NAME = 'SPARQL') and GI_SUB = "
                 "(select U_ID from DB.DBA.SYS_USERS where U_NAME = 'SPARQL_UPDATE');")
    assert "\n1\n" in out
    v.grant_update()


def test_a_fresh_server_holds_only_its_system_graphs(v):
    """``GRAPH ?g`` shows Virtuoso's own graphs: a backend listing graphs filters them."""
    assert v.graphs() == SYSTEM_GRAPHS
    update(v, f'INSERT DATA {{ GRAPH <{EX}g> {{ <{EX}a> <{EX}p> "x" }} }}')
    assert v.graphs() == SYSTEM_GRAPHS | {f"{EX}g"}
    v.clear()
    assert v.graphs() == SYSTEM_GRAPHS


# ---------------------------------------------------------------------- the dataset
def _two_graphs(v) -> None:
    r = update(v, f'INSERT DATA {{ GRAPH <{EX}A> {{ <{EX}a> <{EX}p> "inA" }} '
                  f'GRAPH <{EX}B> {{ <{EX}b> <{EX}p> "inB" }} }}')
    assert r.status_code == 200, r.text


def test_the_default_graph_is_the_union_of_all_graphs(v):
    """A query with no dataset sees every graph, Virtuoso's own ~2,500 system triples too."""
    _two_graphs(v)
    got = rows(query(v, f"SELECT ?o WHERE {{ ?s <{EX}p> ?o }}"))
    assert sorted(b["o"]["value"] for b in got) == ["inA", "inB"]
    n = int(rows(query(v, "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }"))[0]["n"]["value"])
    assert n > 2 + 1000  # the system graphs' triples are in the union


def test_from_and_the_protocol_dataset_parameters(v):
    _two_graphs(v)
    sel = f"SELECT ?o WHERE {{ ?s <{EX}p> ?o }}"

    def objects(r):
        return sorted(b["o"]["value"] for b in rows(r))
    assert objects(query(v, sel.replace("WHERE", f"FROM <{EX}A> WHERE"))) == ["inA"]
    assert objects(query(v, sel, **{"default-graph-uri": f"{EX}A"})) == ["inA"]
    names = f"SELECT ?g WHERE {{ GRAPH ?g {{ ?s <{EX}p> ?o }} }}"
    got = rows(query(v, names, **{"named-graph-uri": f"{EX}B"}))
    assert [b["g"]["value"] for b in got] == [f"{EX}B"]
    got = rows(query(v, names.replace("WHERE", f"FROM NAMED <{EX}A> WHERE")))
    assert [b["g"]["value"] for b in got] == [f"{EX}A"]


def test_from_alone_leaves_every_graph_named(v):
    """Departure: with ``FROM`` and no ``FROM NAMED`` the named graphs should be none; Virtuoso
    keeps all of them for ``GRAPH ?g``."""
    _two_graphs(v)
    got = rows(query(v, f"SELECT ?g FROM <{EX}A> WHERE {{ GRAPH ?g {{ ?s <{EX}p> ?o }} }}"))
    assert sorted(b["g"]["value"] for b in got) == [f"{EX}A", f"{EX}B"]


def test_with_using_and_using_graph_uri(v):
    _two_graphs(v)
    assert update(v, f'WITH <{EX}A> INSERT {{ ?s <{EX}q> "with" }} WHERE {{ ?s <{EX}p> ?o }}'
                  ).status_code == 200
    assert ask(v, f'ASK {{ GRAPH <{EX}A> {{ <{EX}a> <{EX}q> "with" }} }}')
    assert update(v, f'INSERT {{ GRAPH <{EX}C> {{ ?s <{EX}q> "using" }} }} USING <{EX}B> '
                     f'WHERE {{ ?s <{EX}p> ?o }}').status_code == 200
    assert rows(query(v, f"SELECT ?s WHERE {{ GRAPH <{EX}C> {{ ?s ?p ?o }} }}")) == [
        {"s": {"type": "uri", "value": f"{EX}b"}}]
    assert update(v, f'INSERT {{ GRAPH <{EX}D> {{ ?s <{EX}q> "ugu" }} }} WHERE {{ ?s <{EX}p> ?o }}',
                  **{"using-graph-uri": f"{EX}A"}).status_code == 200
    assert rows(query(v, f"SELECT ?s WHERE {{ GRAPH <{EX}D> {{ ?s ?p ?o }} }}")) == [
        {"s": {"type": "uri", "value": f"{EX}a"}}]


def test_an_update_without_graph_is_refused(v):
    """Departure: there is no default graph to write to; an update without ``GRAPH`` (and
    without ``WITH``/``default-graph-uri``) is a 400, and with ``default-graph-uri`` it writes
    into that graph."""
    r = update(v, f'INSERT DATA {{ <{EX}a> <{EX}p> "nowhere" }}')
    assert r.status_code == 400 and "No plain default graph" in r.text
    r = update(v, f'INSERT DATA {{ <{EX}a> <{EX}p> "there" }}', **{"default-graph-uri": f"{EX}F"})
    assert r.status_code == 200
    assert ask(v, f'ASK {{ GRAPH <{EX}F> {{ <{EX}a> <{EX}p> "there" }} }}')


# ---------------------------------------------------------------------- transactions
def test_a_failing_operation_leaves_the_earlier_ones_applied(v):
    """Departure: a request is not all-or-nothing. When its second operation fails at run
    time, the first stays done (and the answer is a 500). A syntax error anywhere refuses the
    whole request before anything runs (400)."""
    r = update(v, f'INSERT DATA {{ GRAPH <{EX}first> {{ <{EX}a> <{EX}p> "done" }} }} ;\n'
                  f'DROP GRAPH <{EX}never-created>')
    assert r.status_code == 500 and "SPARUL_DROP() failed" in r.text
    assert ask(v, f"ASK {{ GRAPH <{EX}first> {{ ?s ?p ?o }} }}")  # not rolled back
    r = update(v, f'INSERT DATA {{ GRAPH <{EX}second> {{ <{EX}a> <{EX}p> "x" }} }} ;\n'
                  f'INSERT DATA {{ GRAPH <{EX}second> {{ <{EX}a> <{EX}p> }} }}')
    assert r.status_code == 400 and r.headers["content-type"].startswith("text/plain")
    assert r.text.startswith("Virtuoso 37000 Error SP030: SPARQL compiler, line 2: syntax error")
    assert not ask(v, f"ASK {{ GRAPH <{EX}second> {{ ?s ?p ?o }} }}")


def test_insert_data_size_needs_big_data_const(v):
    """Departure: the endpoint prefixes every request with ``define sql:big-data-const 0``,
    under which an INSERT DATA of ~1,500 triples is refused (and 1,000 take seconds to
    compile). A request that starts with ``define sql:big-data-const 1`` takes 2,000 in one
    operation; ~5,000 exhaust the parser in any case, so a large write is split into several
    INSERT DATA operations of one request."""
    body = f"INSERT DATA {{ GRAPH <{EX}big> {{\n{triples(2000)}\n}} }}"
    r = update(v, body)
    assert r.status_code == 400 and "exceeded 10000 lines" in r.text
    assert update(v, BIG_DATA + body).status_code == 200
    r = update(v, BIG_DATA + f"INSERT DATA {{ GRAPH <{EX}huge> {{\n{triples(5000)}\n}} }}")
    assert r.status_code == 400 and "memory exhausted" in r.text
    ops = " ;\n".join(f"INSERT DATA {{ GRAPH <{EX}huge> {{\n{triples(1000, k)}\n}} }}"
                      for k in range(0, 5000, 1000))
    assert update(v, BIG_DATA + ops).status_code == 200
    n = rows(query(v, f"SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH <{EX}huge> {{ ?s ?p ?o }} }}"))
    assert n[0]["n"]["value"] == "5000"


def test_insert_data_refuses_blank_nodes(v):
    """Departure: ``INSERT DATA`` with a blank node is a 400; ``INSERT { ... } WHERE {}``
    takes it, and a result names it ``nodeID://b...`` (N-Triples: ``_:b...``)."""
    r = update(v, f'INSERT DATA {{ GRAPH <{EX}bn> {{ <{EX}s> <{EX}p> _:x . _:x <{EX}q> "in" }} }}')
    assert r.status_code == 400 and "is not allowed in a constant clause" in r.text
    r = update(v, f'INSERT {{ GRAPH <{EX}bn> {{ <{EX}s> <{EX}p> _:x . _:x <{EX}q> "in" }} }} '
                  "WHERE {}")
    assert r.status_code == 200
    got = rows(query(v, f"SELECT ?o WHERE {{ GRAPH <{EX}bn> {{ <{EX}s> <{EX}p> ?o }} }}"))
    assert got[0]["o"]["type"] == "bnode" and got[0]["o"]["value"].startswith("nodeID://")
    nt = query(v, f"CONSTRUCT {{ ?s ?p ?o }} WHERE {{ GRAPH <{EX}bn> {{ ?s ?p ?o }} }}",
               "application/n-triples").text
    assert f'<{EX}q>\t"in" .' in nt and "_:b" in nt


# ---------------------------------------------------------------------- terms in results
def test_how_literals_come_back(v):
    """Departures: a language tag comes back lower-cased; a stored boolean's JSON value is
    ``"1"``; an expression's boolean is an xsd:integer; a plain literal and the same string
    typed xsd:string are different terms (RDF 1.1 makes them one)."""
    r = update(v, f'''INSERT DATA {{ GRAPH <{EX}lit> {{
        <{EX}s> <{EX}plain> "plain" ; <{EX}xs> "typed"^^<http://www.w3.org/2001/XMLSchema#string> ;
            <{EX}int> 42 ; <{EX}dec> 1.50 ; <{EX}bool> true ; <{EX}lang> "color"@en-US }} }}''')
    assert r.status_code == 200, r.text
    got = {b["p"]["value"][len(EX):]: b["o"] for b in rows(query(
        v, f"SELECT ?p ?o WHERE {{ GRAPH <{EX}lit> {{ <{EX}s> ?p ?o }} }}"))}
    xsd = "http://www.w3.org/2001/XMLSchema#"
    assert got["plain"] == {"type": "literal", "value": "plain"}
    assert got["xs"] == {"type": "typed-literal", "datatype": xsd + "string", "value": "typed"}
    assert got["int"] == {"type": "typed-literal", "datatype": xsd + "integer", "value": "42"}
    assert got["dec"] == {"type": "typed-literal", "datatype": xsd + "decimal", "value": "1.5"}
    assert got["bool"] == {"type": "typed-literal", "datatype": xsd + "boolean", "value": "1"}
    assert got["lang"] == {"type": "literal", "xml:lang": "en-us", "value": "color"}
    assert not ask(v, f'ASK {{ <{EX}s> <{EX}xs> "typed" }}')
    assert ask(v, f'ASK {{ <{EX}s> <{EX}lang> "color"@en-US }}')  # matching ignores case
    (b,) = rows(query(v, "SELECT (1 < 2 AS ?t) WHERE {}"))
    assert b["t"] == {"type": "typed-literal", "datatype": xsd + "integer", "value": "1"}
    nt = query(v, f"CONSTRUCT {{ ?s ?p ?o }} WHERE {{ GRAPH <{EX}lit> {{ ?s ?p ?o }} }}",
               "application/n-triples")
    assert nt.headers["content-type"].startswith("application/n-triples")
    assert f'<{EX}bool>\t"true"^^<{xsd}boolean> .' in nt.text


def test_errors_are_plain_text(v):
    r = query(v, "SELECT ?x WHERE { ?x ?y }")
    assert r.status_code == 400 and r.headers["content-type"].startswith("text/plain")
    assert r.text.startswith("Virtuoso 37000 Error SP030: SPARQL compiler, line 1: syntax error")


def test_a_per_request_timeout_answers_200_with_what_it_has(v):
    """Departure: the ``timeout`` parameter (ms) makes an "anytime" query: past it the answer
    is a 200 holding a partial result (an empty one, or a count far below the true 400
    million: 1,350,000 in one run), marked only by the header
    ``X-SQL-State: S1TAT``. A backend must not send it, or must check that header. (The ini's
    ``MaxQueryExecutionTime`` instead fails the query: 500 ``SR171: Transaction timed out``.)"""
    r = httpx.put(v.store_url, params={"graph": f"{EX}big"}, content=triples(20000).encode(),
                  headers={"Content-Type": "application/n-triples"}, timeout=60)
    assert r.status_code == 201
    # the FILTER makes every pair be looked at: without it a warm server may answer the count
    # of a plain cross product from its statistics, in full and within the limit
    r = query(v, f"SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH <{EX}big> {{ ?a ?p ?b . ?c ?q ?d }} "
                 f"FILTER (STR(?b) != STR(?c)) }}", timeout="500")
    assert r.status_code == 200 and r.headers.get("x-sql-state") == "S1TAT", (dict(r.headers), r.text)
    got = r.json()["results"]["bindings"]
    assert got == [] or int(got[0]["n"]["value"]) < 20000 * 20000


# ---------------------------------------------------------------------- Graph Store Protocol
def test_graph_store_put_get_post_delete(v):
    url, g = v.store_url, {"graph": f"{EX}gsp"}
    nt = {"Content-Type": "application/n-triples"}
    body = f'<{EX}x> <{EX}p> "one" .\n<{EX}x> <{EX}p> "two"@en .\n'
    assert httpx.put(url, params=g, content=body, headers=nt).status_code == 201  # created
    r = httpx.get(url, params=g, headers={"Accept": "application/n-triples"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/n-triples")
    assert sorted(r.text.strip().splitlines()) == [f'<{EX}x>\t<{EX}p>\t"one" .',
                                                   f'<{EX}x>\t<{EX}p>\t"two"@en .']
    assert httpx.put(url, params=g, content=f'<{EX}x> <{EX}p> "three" .\n',
                     headers=nt).status_code == 200  # replaced
    ttl = f'@prefix e: <{EX}> .\ne:x e:p "four" .\n'
    assert httpx.post(url, params=g, content=ttl,
                      headers={"Content-Type": "text/turtle"}).status_code == 200  # merged
    got = rows(query(v, f"SELECT ?o WHERE {{ GRAPH <{EX}gsp> {{ ?s ?p ?o }} }}"))
    assert sorted(b["o"]["value"] for b in got) == ["four", "three"]
    assert httpx.delete(url, params=g).status_code == 200
    assert httpx.get(url, params=g).status_code == 404
    assert httpx.delete(url, params=g).status_code == 404


def test_graph_store_put_of_a_malformed_body_changes_nothing(v):
    url, g = v.store_url, {"graph": f"{EX}gsp"}
    nt = {"Content-Type": "application/n-triples"}
    httpx.put(url, params=g, content=f'<{EX}x> <{EX}p> "kept" .\n', headers=nt)
    r = httpx.put(url, params=g, content=f'<{EX}x> <{EX}p> "new" .\n<{EX}x> <{EX}p> .\n',
                  headers=nt)
    assert r.status_code == 500 and "text/html" in r.headers["content-type"]
    got = rows(query(v, f"SELECT ?o WHERE {{ GRAPH <{EX}gsp> {{ ?s ?p ?o }} }}"))
    assert [b["o"]["value"] for b in got] == ["kept"]


def test_graph_store_auth_endpoint_wants_digest_as_dba(v):
    url, g = v.url + "/sparql-graph-crud-auth", {"graph": f"{EX}auth"}
    nt = {"Content-Type": "application/n-triples"}
    body = f'<{EX}x> <{EX}p> "a" .\n'
    r = httpx.put(url, params=g, content=body, headers=nt)
    assert r.status_code == 401 and r.headers["www-authenticate"].startswith("Digest")
    assert httpx.put(url, params=g, content=body, headers=nt,
                     auth=httpx.BasicAuth("dba", "dba")).status_code == 401
    assert httpx.put(url, params=g, content=body, headers=nt,
                     auth=httpx.DigestAuth("dba", "dba")).status_code == 201


# ---------------------------------------------------------------------- a crash
def test_a_request_cut_by_a_crash_leaves_nothing_and_the_earlier_writes_stay(tmp_path):
    """SIGKILL of the server mid-request, restart on the same database: the acknowledged
    writes are there, nothing of the cut request is (its first operation included), and a
    reader in the middle saw none of it. (Own server: ~2 starts, 20-50 s on a busy machine.)

    The cut request is small and slow: a first INSERT DATA, then a cross product of an
    acknowledged 1,500-triple graph (2.25 million triples to write). A request of many INSERT
    DATA operations cannot be made slow enough on a quiet machine: Virtuoso refuses a request
    over 10 MB at once (``SR0??: The requested string session is longer than 10Mb``)."""
    if virtuoso_binaries() is None:
        pytest.skip("Virtuoso is not installed (virtuoso-t, isql-vt)")
    server = VirtuosoServer(directory=tmp_path / "db").start()
    try:
        assert update(server, f'INSERT DATA {{ GRAPH <{EX}acked> {{ <{EX}a> <{EX}p> "kept" }} }}'
                      ).status_code == 200
        assert update(server, BIG_DATA + f"INSERT DATA {{ GRAPH <{EX}seed> {{\n"
                      f"{triples(1500)}\n}} }}").status_code == 200
        body = (f'INSERT DATA {{ GRAPH <{EX}first> {{ <{EX}a> <{EX}p> "cut" }} }} ;\n'
                f"INSERT {{ GRAPH <{EX}big> {{ ?a <{EX}to> ?d }} }} WHERE {{ GRAPH <{EX}seed> "
                f"{{ ?a ?p ?b . ?c ?q ?d }} }}")
        answer: list = []

        def send():
            try:
                answer.append(httpx.post(server.update_url, data={"update": body}, timeout=120))
            except httpx.HTTPError as exc:
                answer.append(exc)
        writer = threading.Thread(target=send)
        writer.start()
        time.sleep(1.0)
        assert not answer, ("the request finished within 1 s: make it bigger",
                            [getattr(a, "text", str(a))[:300] for a in answer])
        assert not ask(server, f"ASK {{ GRAPH <{EX}first> {{ ?s ?p ?o }} }}")  # isolated
        server.proc.kill()
        server.proc.wait(10)
        server.proc = None
        writer.join(30)
        assert isinstance(answer[0], httpx.HTTPError)
        server.start()  # the same directory: the database recovers from its log
        assert ask(server, f'ASK {{ GRAPH <{EX}acked> {{ <{EX}a> <{EX}p> "kept" }} }}')
        assert ask(server, f"ASK {{ GRAPH <{EX}seed> {{ <{EX}n0> ?p ?o }} }}")
        assert not ask(server, f"ASK {{ GRAPH <{EX}first> {{ ?s ?p ?o }} }}")
        assert not ask(server, f"ASK {{ GRAPH <{EX}big> {{ ?s ?p ?o }} }}")
    finally:
        server.stop()
