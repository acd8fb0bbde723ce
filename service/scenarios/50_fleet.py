"""Demo scenario: a fleet on one knowledge base (issue 6) -- two robots' services on one
Oxigraph SPARQL server; what one robot is taught the other runs at once, and a behavior network
one robot learns by watching the other (seed 002, robot-to-robot teaching) is there for both."""

from __future__ import annotations

import tempfile
from pathlib import Path

from fastapi.testclient import TestClient

from service.app import create_app
from service.oxigraph_server import OxigraphServer, oxigraph_binary

TITLE = "A fleet on one knowledge base: two robots share an Oxigraph SPARQL server"

TEACHING = ("When I say sound the alert", "If you see Kevin", "say hi Kevin", "Otherwise",
            "say intruder alert", "Thank you")


def run(kb, say, output) -> None:
    if oxigraph_binary() is None:
        say("Skipped: the `oxigraph` server is not installed (pip install oxigraph).")
        return
    from reasoning.network_structure import steps
    from sim.human_teacher import human_teaches, visiting_script
    from sim.robot_teacher import ROBOT_EPSILON, robot_teaches
    from sim.worlds import arena

    with tempfile.TemporaryDirectory(prefix="taskkb-fleet-") as tmp, \
            OxigraphServer(location=Path(tmp) / "oxigraph") as server:
        say(f"Oxigraph server on {server.url}; robots A and B each run the taskkb service on it "
            "with their own token.")
        dump = Path(tmp) / "demo.ttl"
        dump.write_bytes(kb.export("turtle"))
        apps = {name: TestClient(create_app(server.url, token=f"token-{name}"))
                for name in ("A", "B")}
        with apps["A"] as a, apps["B"] as b:
            auth = {n: {"Authorization": f"Bearer token-{n}"} for n in ("A", "B")}
            sid = a.post("/dialog", json={}, headers=auth["A"]).json()["session"]
            for text in TEACHING:
                replies = a.post(f"/dialog/{sid}", json={"text": text},
                                 headers=auth["A"]).json()["replies"]
                say(f"  teacher -> robot A: {text!r}; robot A: {' / '.join(replies)}")
            run = b.post("/run", json={"activity": "sound the alert", "max_time": 20, "world": {
                "world": "lab", "people": [{"name": "Kevin", "at": "QRIOs"}]}}).json()
            says = [e["text"] for e in run["transcript"] if e["event"] == "say"]
            say(f"Robot B runs 'sound the alert' with Kevin in sight: {run['status']}, says "
                f"{says} ({run['sim_time']:.1f} s sim)")
            # what the demo KB holds goes to the fleet too (an import into the server)
            added = b.app.state.kb.import_file(dump)
            say(f"Imported the demo KB into the shared server ({added} triples); robot A now "
                f"lists {len(a.get('/activities').json())} activities.")
            # robot A learns 'visit the targets' from a person (seed 002, fig. 6) ...
            human = human_teaches(dict(arena.VISITING, robot=arena.VISITING_LEARNER),
                                  visiting_script(), "visit the targets", props=False)
            r = a.post("/networks", json={"label": "visit the targets", "trace": human.trace},
                       headers=auth["A"])
            say(f"Robot A learned 'visit the targets' from a person: "
                f"{len(r.json()['nodes'])} behaviors, {len(r.json()['links'])} links.")
            # ... robot B follows robot A and learns it from the robot (seed 002, section V)
            network = b.app.state.kb.load("visit the targets")  # stored by A, read by B
            ep = robot_teaches(network, arena.VISITING, "visit the targets", seed=1)
            r = b.post("/networks", json={"label": "visit the targets, from robot A",
                                          "trace": ep.trace, "epsilon": ROBOT_EPSILON},
                       headers=auth["B"])
            say(f"Robot B watched robot A ({ep.status}) and stored 'visit the targets, from "
                f"robot A': steps {steps(ep.network)}.")
            run = a.post("/run", json={"activity": "visit the targets, from robot A",
                                       "world": arena.VISITING, "max_time": 120}).json()
            visited = [e["node"] for e in run["transcript"] if e["event"] == "signal"]
            say(f"Robot A runs what robot B learned from it: {run['status']}, visiting "
                f"{', '.join(visited)} ({run['sim_time']:.1f} s sim).")
            count = a.post("/sparql", data={"query": "SELECT (COUNT(DISTINCT ?g) AS ?n) WHERE "
                                            "{ GRAPH ?g { ?g a ?k } FILTER(REGEX(STR(?g), "
                                            "'^http://taskkb.org/kb/(activity|graph)/')) }"},
                           headers={"Accept": "application/sparql-results+json"}).json()
            n = count["results"]["bindings"][0]["n"]["value"]
            say(f"The server holds {n} structures, each in its own named graph (docs/service.md, "
                "'The remote backend').")
