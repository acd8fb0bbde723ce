"""Task graphs (seed 003): learn from demonstrations, infer tasks, save inferred tasks."""

from __future__ import annotations

from typing import Any, Optional

from fastapi import APIRouter
from pydantic import BaseModel, Field

from reasoning.task_graph import learn_demonstrations
from reasoning.task_inference import infer_task, save_inferred_task
from service.deps import KB, Writer
from service.openapi import GraphOut, GraphSummary, InferOut, errors

router = APIRouter(tags=["task graphs"])


class Demonstration(BaseModel):
    steps: Any = Field(..., description="[OBSERVATION]: {activity, properties, objects}",
                       examples=[[{"activity": "Reach", "objects": ["Orange"]},
                                  {"activity": "Take", "properties": {"IsInHand": True}}]])


class InferRequest(BaseModel):
    key: Any = Field(..., examples=["Wipe"])
    stop: Any = Field(..., examples=["Release"])
    start: Optional[Any] = None
    properties: Optional[Any] = None
    objects: Optional[Any] = Field(None, description="what the sensors see now (candidates)")


class SaveRequest(BaseModel):
    label: Any = Field(..., examples=["put the orange into the trash"])
    activities: Any = Field(..., examples=[["Reach", "Take", "PutSomethingSomewhere",
                                            "Release"]])
    values: Optional[Any] = Field(None, examples=[[{"activity": "PutSomethingSomewhere",
                                                    "property": "HasDestination",
                                                    "value": "Trash"}]])
    learn: bool = True
    object: Optional[Any] = Field(None, description="what the task acts on, e.g. Orange",
                                  examples=["Orange"])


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
    return learn_demonstrations(kb, name, [body.steps]).to_dict()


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
    return save_inferred_task(kb, name, body.label, body.activities, body.values,
                              body.learn, body.object).to_dict()
