"""A private OpenLink Virtuoso server (Debian's ``virtuoso-opensource`` 7.2) on loopback.

The second real SPARQL server the remote backend is tested on (issue #12, "Two real servers"):
``virtuoso-t -f -c INI`` with an ini file of its own in a temporary directory (database, log and
transaction files there; the SQL port and the HTTP port on free loopback ports, nothing else
listening; buffers sized for a small shared machine), started from an empty database each time.

Where things are on it (measured on 7.2.5, docs/service.md, "Virtuoso"):

* queries and updates both go to ``<url>/sparql`` (form fields ``query=`` and ``update=``, or an
  ``application/sparql-update`` body; never an ``application/sparql-query`` body, which 7.2 does
  not answer while it spins a core);
* the Graph Store Protocol is at ``<url>/sparql-graph-crud`` (``?graph=IRI``); it accepts writes
  without credentials once the ``SPARQL`` user may update, which :meth:`VirtuosoServer.start`
  grants (``/sparql-graph-crud-auth`` wants HTTP digest auth as ``dba``).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import httpx

from service.oxigraph_server import free_port

#: graphs a fresh Virtuoso 7.2 database holds by itself; :meth:`VirtuosoServer.clear` keeps them,
#: and a query with no dataset sees their triples too (its default graph is the union of all)
SYSTEM_GRAPHS = frozenset({
    "http://www.openlinksw.com/schemas/virtrdf#",  # the RDF views' metadata, ~2,500 triples
    "http://www.w3.org/ns/ldp#",
    "http://localuriqaserver/sparql",  # the endpoint's service description ([URIQA] DefaultHost)
})

_INI = """\
[Database]
DatabaseFile       = {d}/virtuoso.db
ErrorLogFile       = {d}/virtuoso.log
LockFile           = {d}/virtuoso.lck
TransactionFile    = {d}/virtuoso.trx
xa_persistent_file = {d}/virtuoso.pxa
ErrorLogLevel      = 7
FileExtend         = 200
MaxCheckpointRemap = 2000
Striping           = 0
TempStorage        = TempDatabase

[TempDatabase]
DatabaseFile       = {d}/virtuoso-temp.db
TransactionFile    = {d}/virtuoso-temp.trx
MaxCheckpointRemap = 2000
Striping           = 0

[Parameters]
ServerPort           = 127.0.0.1:{sql_port}
DisableUnixSocket    = 1
DisableTcpSocket     = 0
MaxClientConnections = 20
CheckpointInterval   = 60
O_DIRECT             = 0
CaseMode             = 2
DirsAllowed          = {d}
ThreadsPerQuery      = 2
AsyncQueueMaxThreads = 4
MaxQueryMem          = 512M
NumberOfBuffers      = 10000
MaxDirtyBuffers      = 6000
VADInstallDir        = {d}

[HTTPServer]
ServerPort           = 127.0.0.1:{http_port}
ServerRoot           = {d}
MaxClientConnections = 20
ServerThreads        = 20
MaxKeepAlives        = 20
KeepAliveTimeout     = 10
EnabledDavVSP        = 0
HTTPProxyEnabled     = 0
Charset              = UTF-8
EnabledGzipContent   = 0

[SPARQL]
ResultSetMaxRows           = {max_rows}
MaxQueryExecutionTime      = {timeout_s}
MaxQueryCostEstimationTime = {cost_s}
"""


def virtuoso_binaries() -> tuple[str, str] | None:
    """``(virtuoso-t, isql-vt)`` when both are installed, else None."""
    server, isql = shutil.which("virtuoso-t"), shutil.which("isql-vt")
    return (server, isql) if server and isql else None


class VirtuosoServer:
    """``with VirtuosoServer() as v: RemoteKnowledgeBase.open(v.url, **v.endpoints)``.

    ``timeout_s`` is Virtuoso's ``MaxQueryExecutionTime`` and ``cost_s`` its
    ``MaxQueryCostEstimationTime`` (a query the optimiser expects to run longer is refused before
    it starts). ``max_rows`` is ``ResultSetMaxRows``: Virtuoso cuts a longer SELECT answer there
    without saying so (the packaged ini has 10,000), so the default is high.
    """

    def __init__(self, directory: Path | None = None, port: int | None = None,
                 sql_port: int | None = None, timeout_s: int = 20, cost_s: int = 400,
                 max_rows: int = 10_000_000, startup_s: float = 90) -> None:
        self.keep = directory is not None  # a given directory outlives the server
        self.dir: Path | None = Path(directory) if directory is not None else None
        self.port, self.sql_port = port or free_port(), sql_port or free_port()
        self.timeout_s, self.cost_s, self.max_rows = timeout_s, cost_s, max_rows
        self.startup_s = startup_s
        self.url = f"http://127.0.0.1:{self.port}"
        self.query_url = self.update_url = self.url + "/sparql"
        self.store_url = self.url + "/sparql-graph-crud"
        self.proc: subprocess.Popen | None = None
        self.startup_time: float | None = None  # seconds from exec to the first answer

    @property
    def endpoints(self) -> dict[str, str]:
        """The keywords that point the remote backend at this server:
        ``RemoteKnowledgeBase.open(v.url, **v.endpoints)``."""
        return {"query_url": self.query_url, "update_url": self.update_url,
                "store_url": self.store_url}

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> VirtuosoServer:
        found = virtuoso_binaries()
        if found is None:
            raise RuntimeError("Virtuoso is not installed "
                               "(apt-get install virtuoso-opensource-7-bin)")
        server, _ = found
        if self.dir is None:
            self.dir = Path(tempfile.mkdtemp(prefix="taskkb-virtuoso-"))
        self.dir.mkdir(parents=True, exist_ok=True)
        ini = self.dir / "virtuoso.ini"
        ini.write_text(_INI.format(d=self.dir, sql_port=self.sql_port, http_port=self.port,
                                   max_rows=self.max_rows, timeout_s=self.timeout_s,
                                   cost_s=self.cost_s))
        began = time.monotonic()
        self.proc = subprocess.Popen([server, "-f", "-c", str(ini)], cwd=self.dir,
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.STDOUT)
        try:
            self._wait_until_answering(began)
            self.grant_update()
        except BaseException:
            self.stop()
            raise
        return self

    def _wait_until_answering(self, began: float) -> None:
        deadline = began + self.startup_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"virtuoso-t exited ({self.proc.returncode}): {self.log()}")
            try:
                r = httpx.get(self.query_url, params={"query": "ASK {}"}, timeout=2,
                              headers={"Accept": "application/sparql-results+json"})
                if r.status_code == 200:
                    self.startup_time = time.monotonic() - began
                    return
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        raise RuntimeError(f"Virtuoso did not answer on {self.url} within {self.startup_s:g} s: "
                           f"{self.log()}")

    def log(self, tail: int = 1500) -> str:
        """The end of the server's own log file (what it says when it refuses to start)."""
        try:
            return (self.dir / "virtuoso.log").read_text(errors="replace")[-tail:]
        except (OSError, TypeError):
            return ""

    def grant_update(self) -> None:
        """Let the anonymous ``SPARQL`` user (every request to ``/sparql`` and
        ``/sparql-graph-crud``) update: without it an update answers 500 ``SR186: No permission
        to execute procedure DB.DBA.SPARQL_INSERT_DICT_CONTENT`` and a Graph Store write 403."""
        try:
            self.isql('grant SPARQL_UPDATE to "SPARQL";')
        except RuntimeError as exc:
            if "already have role" not in str(exc):  # a restart on a kept directory
                raise

    def isql(self, sql: str, timeout: float = 30) -> str:
        """Run SQL as ``dba`` through ``isql-vt`` on the SQL port."""
        _, isql = virtuoso_binaries()
        r = subprocess.run([isql, str(self.sql_port), "dba", "dba", f"exec={sql}"],
                           capture_output=True, text=True, timeout=timeout,
                           stdin=subprocess.DEVNULL)
        out = r.stdout + r.stderr
        if r.returncode != 0 or "*** Error" in out:
            raise RuntimeError(f"isql-vt {sql!r} failed: {out.strip()[-500:]}")
        return out

    def stop(self) -> None:
        """Kill the server (SIGKILL: the database is throw-away, or recovers from its
        transaction log when a ``directory`` was given) and remove a temporary directory."""
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait(10)
            self.proc = None
        if self.dir is not None and not self.keep:
            shutil.rmtree(self.dir, ignore_errors=True)
            self.dir = None

    def __enter__(self) -> VirtuosoServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # ------------------------------------------------------------------ contents
    def graphs(self) -> set[str]:
        """The IRIs of every graph holding a triple (Virtuoso's own included)."""
        # GROUP BY, not DISTINCT: 7.2 runs ``SELECT DISTINCT ?g WHERE { GRAPH ?g { ?s ?p ?o } }``
        # into its time limit at ~25k triples, and this in milliseconds
        r = httpx.post(self.query_url, data={"query": "SELECT ?g WHERE { GRAPH ?g { ?s ?p ?o } } "
                                                      "GROUP BY ?g"},
                       headers={"Accept": "application/sparql-results+json"}, timeout=30)
        if r.status_code != 200:
            raise RuntimeError(f"Virtuoso did not list its graphs ({r.status_code}): "
                               f"{r.text[:500]}")
        return {b["g"]["value"] for b in r.json()["results"]["bindings"]}

    def clear(self) -> None:
        """Drop every graph but Virtuoso's own (a fresh KB for the next test).

        One request a graph, in row-autocommit mode (``define sql:log-enable 3``); the time
        limit bounds updates too, and dropping 20,000 triples took 1-7 s on this machine at load
        11, so a graph the endpoint cannot drop in time is dropped through isql-vt, which has
        no limit."""
        for g in sorted(self.graphs() - SYSTEM_GRAPHS):
            r = httpx.post(self.update_url, timeout=120, data={
                "update": f"define sql:log-enable 3 DROP SILENT GRAPH <{g}>"})
            if r.status_code != 200:
                self.isql(f"log_enable(3,1); SPARQL DROP SILENT GRAPH <{g}>;", timeout=300)
