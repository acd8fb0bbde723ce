"""The pictures (``sim/pictures/``): each kind drawn from a real run or a stored seed case, in
PNG and SVG, with what a reader needs on it (axes in metres, a time scale, labels, a legend);
the structure layouts keep edge labels off the boxes and edges out of boxes they do not join."""

from __future__ import annotations

import io
import json
import re

import numpy as np
import pytest
from matplotlib.image import imread

from kb import KnowledgeBase, examples
from kb.structures import Task, TaskItem
from reasoning.execution_map import plan
from sim.pictures import render_dot
from sim.pictures.path import path_bytes, path_picture
from sim.pictures.scene import scene_bytes, scene_image
from sim.pictures.structure import structure_bytes
from sim.pictures.task import task_dot, todolist_dot, task_map_dot
from sim.pictures.task_graph import task_graph_dot
from sim.pictures.network import network_dot
from sim.pictures.task_map import plan_picture
from sim.runner import run
from sim.scenario import scenario_from
from sim.world import World

WALLED = {"locations": {"a": [0.0, 0.0], "b": [4.0, 0.0]}, "robot": {"at": "a"},
          "obstacles": [{"from": [2.0, -1.5], "to": [2.0, 1.5]}],
          "people": [{"name": "Kevin", "at": [3.0, 1.0], "from": 0, "until": 20}]}


@pytest.fixture(scope="module")
def walled_run(tmp_path_factory):
    with KnowledgeBase.open(tmp_path_factory.mktemp("pics") / "kb.sqlite3") as kb:
        yield run(kb, "go to", WALLED, params={"location": "b"}, max_time=60)


def svg_texts(svg: bytes) -> list[str]:
    return [re.sub(r"<[^>]+>", "", t) for t in
            re.findall(r"<text[^>]*>(.*?)</text>", svg.decode(), re.S)]


def test_path_picture_has_metres_time_scale_places_and_people(walled_run, tmp_path):
    texts = " ".join(svg_texts(path_bytes(walled_run, "svg")))
    for wanted in ("x (m)", "y (m)", "sim time (s)", "Kevin (0\u201320 s)", "start", "end",
                   "go to: success"):
        assert wanted in texts, wanted
    assert re.search(r"\ba\b", texts) and re.search(r"\bb\b", texts)
    png = path_picture(walled_run, tmp_path / "p.png")
    img = imread(io.BytesIO(png.read_bytes()))[:, :, :3]
    assert img.shape[0] > 300 and img.shape[1] > 500
    wall = np.all(np.abs(img - np.array([0x7a, 0x6e, 0x64]) / 255) < 0.02, axis=2).sum()
    assert wall > 200  # the wall is drawn thick, in its colour


def test_interrupts_are_marked_where_they_fired(tmp_path):
    with KnowledgeBase.open(None) as kb:
        for make in (examples.patrol_the_lab, examples.drive_around_the_lab,
                     examples.sound_the_alert):
            kb.save(make())
        r = run(kb, "patrol the lab", {"world": "lab", "robot": {"at": "lab center"},
                                       "people": [{"name": "Paul", "at": "door", "from": 3,
                                                   "until": 30}]}, max_time=25)
    fired = r.events("interrupt")
    assert fired
    texts = svg_texts(path_bytes(r, "svg"))
    assert "interrupt" in texts
    assert any(t.startswith(f"{fired[0]['t']:.0f} s sound the alert") for t in texts)


def test_scene_is_the_camera_image_framed(tmp_path):
    with World(scenario_from("lab")) as w:
        rgb = scene_image(w, 96, 72)
    assert rgb.shape == (72, 96, 3) and rgb.std() > 5  # a picture, not a blank
    png = scene_bytes(rgb, "png", "the lab")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert "the lab" in svg_texts(scene_bytes(rgb, "svg", "the lab"))


def test_task_map_beside_its_execution_map(tmp_path):
    tm = examples.set_the_table()
    kitchen = scenario_from({"world": "kitchen", "zones": {
        "table": {"objects": [{"id": "bowl", "type": "bowl", "pos": [-0.0432, 0.0075, 0]}]},
        "sink": {"objects": [{"id": "glass", "type": "glass", "pos": [-0.05, 0.1, 0]}]}}})
    em = plan(tm, kitchen.zones)
    assert em.pruned
    svg = tmp_path / "plan.svg"
    plan_picture(tm, em, svg)
    texts = svg_texts(svg.read_bytes())
    assert "task map" in texts and "execution map" in texts and "pruned (already so)" in texts
    assert texts.count("Pick") == len(tm.steps) // 2 + len(em.steps) // 2
    assert plan_picture(tm, em, tmp_path / "plan.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("name", list(examples.ALL))
def test_every_seed_structure_draws_in_both_formats(name):
    s = examples.ALL[name]()
    svg = structure_bytes(s, "svg")
    assert svg.lstrip().startswith(b"<?xml") and b"DejaVu Sans" in svg
    assert structure_bytes(s, "png")[:8] == b"\x89PNG\r\n\x1a\n"
    label = getattr(s, "label", None) or s.name
    assert label in " ".join(svg_texts(svg))


def test_network_picture_has_link_types_in_a_legend():
    net = examples.deliver_the_box()
    svg = structure_bytes(net, "svg").decode()
    texts = svg_texts(svg.encode())
    assert {"link types", "permanent", "enabling", "ordering"} <= set(texts)
    # each link is drawn in its type's colour
    for kind in {lk.type for lk in net.links}:
        assert re.search(rf'class="edge link {kind}"', svg), kind


def test_task_graph_picture_has_weights_and_the_inferred_path():
    graph = examples.cooking_graph()
    svg = structure_bytes(graph, "svg", highlight=["Reach", "Take", "Unwrap"]).decode()
    texts = svg_texts(svg.encode())
    for t in graph.transitions:
        assert any(x.startswith(str(t.weight)) for x in texts)
    assert "#d62828" in svg  # the highlighted path
    assert "HasDestination?" in " ".join(texts)  # a variable property is marked


def _boxes_and_edges(g):
    """The node boxes, edge-label boxes and sampled edge curves of a laid-out graph (points)."""
    d = json.loads(render_dot(g, "svg") and g.pipe(format="json0", engine="dot"))
    nodes = {}
    for o in d.get("objects", []):
        if "pos" not in o or o["name"].startswith("legend_"):
            continue
        x, y = map(float, o["pos"].split(","))
        w, h = float(o["width"]) * 72 / 2, float(o["height"]) * 72 / 2
        nodes[o["_gvid"]] = (x - w, y - h, x + w, y + h)
    labels, curves = [], []
    for e in d.get("edges", []):
        if e["tail"] not in nodes or e["head"] not in nodes:
            continue
        if e.get("lp") and e.get("label"):
            x, y = map(float, e["lp"].split(","))
            lines = e["label"].split("\\n")
            w = max(map(len, lines)) * 9 * 0.5 / 2
            h = len(lines) * 11 / 2
            labels.append((x - w, y - h, x + w, y + h))
        pts = [tuple(map(float, p.split(","))) for p in e["pos"].split()
               if not p.startswith(("e,", "s,"))]
        samples = []
        for i in range(0, len(pts) - 3, 3):  # cubic Bezier pieces
            p0, p1, p2, p3 = map(np.array, pts[i:i + 4])
            for t in np.linspace(0, 1, 12):
                samples.append((1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1
                               + 3 * (1 - t) * t ** 2 * p2 + t ** 3 * p3)
        curves.append((e["tail"], e["head"], samples))
    return nodes, labels, curves


def _overlap(a, b, slack=1.0):
    return a[0] + slack < b[2] and b[0] + slack < a[2] and a[1] + slack < b[3] and \
        b[1] + slack < a[3]


def _inside(p, box, margin=3.0):
    return box[0] + margin < p[0] < box[2] - margin and box[1] + margin < p[1] < box[3] - margin


def _structures():
    from reasoning.task_graph import learn_demonstrations
    from tests.reasoning.test_task_inference import PICK_AND_PLACE, UNWRAP
    with KnowledgeBase.open(None) as kb:
        sandwich = learn_demonstrations(kb, "sandwich", [PICK_AND_PLACE, UNWRAP, PICK_AND_PLACE])
    return [task_graph_dot(examples.cooking_graph()), task_graph_dot(sandwich),
            network_dot(examples.deliver_the_box()), task_dot(examples.patrol_the_lab()),
            task_dot(examples.give_the_qrio_tour()),
            todolist_dot(examples.talk_about_the_robots()),
            task_map_dot(examples.set_the_table())]


@pytest.mark.parametrize("index", range(7))
def test_layout_keeps_labels_off_boxes_and_edges_out_of_boxes(index):
    """The console's hand layout put a task graph's edge labels over each other and ran an edge
    through a box (issue 15); dot's layout does neither."""
    g = _structures()[index]
    nodes, labels, curves = _boxes_and_edges(g)
    for i, a in enumerate(labels):
        assert not any(_overlap(a, box) for box in nodes.values()), (g.name, a)
        assert not any(_overlap(a, b) for b in labels[i + 1:]), (g.name, a)
    for tail, head, samples in curves:
        for gid, box in nodes.items():
            if gid in (tail, head):
                continue
            assert not any(_inside(p, box) for p in samples), (g.name, tail, head, gid)


def test_a_label_with_backslashes_and_quotes_draws_as_written():
    t = Task('say "hi" \\n there', [TaskItem("1", activity="say", params={"text": 'a "b" \\ c'})])
    texts = " ".join(svg_texts(structure_bytes(t, "svg")))
    assert 'task \u201csay &quot;hi&quot; \\n there\u201d' in texts
    assert 'say a &quot;b&quot; \\ c' in texts


def test_network_picture_leaves_out_implied_orderings_and_inits_arrows():
    from kb.structures import BehaviorNetwork, NetworkLink, NetworkNode
    from sim.pictures.network import implied_orderings
    nodes = [NetworkNode(i, b) for i, b in (("A", "Track(a)"), ("B", "Track(b)"),
                                            ("C", "Track(c)"), ("Init", "Init"))]
    links = [NetworkLink("A", "B", "ordering"), NetworkLink("B", "C", "enabling"),
             NetworkLink("A", "C", "ordering"), NetworkLink("C", "A", "permanent")] + \
        [NetworkLink(x, "Init", "ordering") for x in "ABC"]
    net = BehaviorNetwork("abc", nodes, links)
    # A before C follows from A before B before C; nothing else is implied (the cycle through
    # the permanent C -> A link does not make A -> B redundant: A -> C -> ... needs A -> B)
    assert implied_orderings(net) == {("A", "C")}
    svg = structure_bytes(net, "svg").decode()
    assert svg.count('class="edge link') == 3  # A->B, B->C, C->A; none to Init, not A->C
    texts = " ".join(svg_texts(svg.encode()))
    assert "1 implied ordering links not drawn" in texts and "every behavior precedes it" in texts
