"""Task graphs (seed 003): learn from demonstrations, infer tasks, save inferred tasks."""

from __future__ import annotations

from fastapi import APIRouter

from reasoning.task_graph import learn_demonstrations
from reasoning.task_inference import infer_task, save_inferred_task
from service.deps import KB, Writer
from service.openapi import GraphOut, GraphSummary, InferOut, errors
from service.schemas import Demonstration, InferRequest, SaveRequest, plain

router = APIRouter(tags=["task graphs"])


@router.get("/graphs", summary="Every stored task graph",
            responses={200: {"model": list[GraphSummary]}})
def list_graphs(kb: KB) -> list[dict]:
    return [{"name": a.label, "iri": a.iri} for a in kb.structures("graph")]


@router.get("/graphs/{name}", summary="A task graph learned from demonstrations",
            responses={200: {"model": GraphOut}, **errors(404, 422)})
def get_graph(name: str, kb: KB) -> dict:
    return kb.load(name, kind="graph").to_dict()


@router.post("/graphs/{name}/demonstrations", dependencies=[Writer],
             summary="Learn one demonstration into the graph (seed 003, Algorithm 1)",
             responses={200: {"model": GraphOut}, **errors(401, 404, 422, e404="an "
                        "activity, property or object class the ontology does not have")})
def post_demonstration(name: str, body: Demonstration, kb: KB) -> dict:
    return learn_demonstrations(kb, name, [plain(body)["steps"]]).to_dict()


@router.post("/graphs/{name}/infer", summary="Infer a task (seed 003, Algorithm 2)",
             responses={200: {"model": InferOut}, **errors(404, 422, e404="no graph of that "
                        "name, or a key/stop class the ontology does not have")})
def post_infer(name: str, body: InferRequest, kb: KB) -> dict:
    return infer_task(kb, name, body.key, body.stop, body.start, body.properties,
                      body.objects).to_dict()


@router.post("/graphs/{name}/tasks", dependencies=[Writer], status_code=201,
             summary="Save an inferred task with its variables filled (seed 003, fig. 5b)",
             responses=errors(401, 404, 409, 422))
def post_task(name: str, body: SaveRequest, kb: KB) -> dict:
    given = plain(body)
    return save_inferred_task(kb, name, body.label, body.activities, given.get("values"),
                              body.learn, body.object).to_dict()
