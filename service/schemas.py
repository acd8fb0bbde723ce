"""The contract's JSON shapes as pydantic models: one schema for each shape (DESIGN.md, "Shapes"
and the HTTP table's request bodies).

The routes take these models as their bodies, so FastAPI validates a request and the OpenAPI
document describes it from the same definition. What a model checks is the *shape*: types,
required fields, fields a body may not carry, finite numbers, list lengths and the size limits
of a scene. What needs the knowledge base or the world (is ``Box`` an activity class, is
``door`` a location of this world, do two zones hold the same object) stays with the layer that
knows it (``reasoning/``, ``sim/``, ``kb/``), which also checks its own Python inputs.

A model that fails answers 422 with ``{"detail": "..."}`` naming the path of each bad value
the way the lower layers do (``world.people[0].at: missing``): :func:`describe` turns
pydantic's errors into those sentences (``service/errors.py`` calls it).

Models are strict (``"1.5"`` is not a number, ``"true"`` not a boolean); numbers must be
finite unless said otherwise. An optional field is left out rather than sent as ``null``
(``until`` and ``teacher_at`` excepted, where null means "never" and "not given"). A model passes on what it validated with :func:`plain` (the
JSON it was given, by alias, without the fields the client left out), so the lower layer sees
the client's own words and fills its own defaults.
"""

from __future__ import annotations

from typing import Annotated, Any, Optional, Union

from pydantic import (AfterValidator, model_validator, BaseModel, BeforeValidator, ConfigDict, Discriminator,
                      Field, Tag)
from pydantic_core import PydanticCustomError

from service.limits import (MAX_DEMONSTRATION_OBJECTS, MAX_DEMONSTRATION_STEPS, MAX_FRAME_BEHAVIORS,
                            MAX_OBSERVATION_OBJECTS, MAX_OBSERVATION_PROPERTIES, MAX_SNAPSHOTS,
                            MAX_STATE_OBJECTS, MAX_TRACE_FRAMES, MAX_ZONE_OBJECTS, MAX_ZONES)

# --------------------------------------------------------------------------- building blocks

#: the tags of the "LABEL or [x, y]" and "NAME or SCENARIO" unions: they appear in pydantic's
#: error locations and :func:`describe` leaves them out of the path it names
_TAGS = {"~label", "~point", "~name", "~scenario"}


def _kind(v: Any) -> str:
    """How a JSON value is called in an error message."""
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    return {dict: "an object", list: "a list", str: "a string",
            type(None): "null"}.get(type(v), type(v).__name__)


def _non_empty(v: str) -> str:
    if not v.strip():
        raise PydanticCustomError("empty", "must not be empty")
    return v


def _vector(n: int, what: str):
    def check(v: list) -> list:
        if len(v) != n:
            raise PydanticCustomError("vector_length", "expected {n} numbers {what}, got "
                                      "{got}", {"what": what, "n": n, "got": len(v)})
        return v
    return check


def _expect_object(what: str):
    """Refuse anything but a JSON object with a message saying what the object holds."""
    def check(v: Any) -> Any:
        if not isinstance(v, dict):
            raise PydanticCustomError("object_type", "expected {what}, got {kind}",
                                      {"what": what, "kind": _kind(v)})
        return v
    return check


def most(n: int) -> BeforeValidator:
    """At most ``n`` items (a list) or keys (an object), checked *before* the items are: a
    list or object over a size limit is refused at once, however large (pydantic's own
    ``max_length`` checks after validating every item: 1.3 s for 60,000 objects). The field's
    ``Field(max_length=n)`` stays, for the OpenAPI document."""
    def check(v: Any) -> Any:
        if isinstance(v, (list, dict)) and len(v) > n:
            raise PydanticCustomError("too_long", "at most {max_length} allowed",
                                      {"max_length": n})
        return v
    return BeforeValidator(check)


Finite = Annotated[float, Field(allow_inf_nan=False)]
# the length rules below are written into the document only (json_schema_extra) and checked by
# the validators, so that the message says what the value is ("expected [x, y]: 2 numbers")
Text = Annotated[str, AfterValidator(_non_empty),
                 Field(json_schema_extra={"minLength": 1, "pattern": r"\S"})]
#: an object key (a zone, location or door name): non-empty
Key = Annotated[str, AfterValidator(_non_empty)]
Point = Annotated[list[Finite], AfterValidator(_vector(2, "[x, y]")),
                  Field(json_schema_extra={"minItems": 2, "maxItems": 2},
                        examples=[[2.0, 1.5]])]
Vec3 = Annotated[list[Finite], AfterValidator(_vector(3, "[x, y, z]")),
                 Field(json_schema_extra={"minItems": 3, "maxItems": 3})]
Pose = Annotated[list[Finite], AfterValidator(_vector(3, "[x, y, yaw]")),
                 Field(json_schema_extra={"minItems": 3, "maxItems": 3},
                       description="[x, y, yaw] in the world, yaw in radians")]


def _place_tag(v: Any) -> str:
    return "~label" if isinstance(v, str) else "~point"


#: where something is: a location label of the world or [x, y] in metres
Place = Annotated[Union[Annotated[Text, Tag("~label")], Annotated[Point, Tag("~point")]],
                  Discriminator(_place_tag),
                  Field(description="a location label of the world, or [x, y] in metres")]


class _Shape(BaseModel):
    """A contract shape: strict types; fields it does not name are kept (extras welcome)."""

    model_config = ConfigDict(strict=True, extra="allow", populate_by_name=True)


class _Closed(BaseModel):
    """A request body whose fields are all named: an unknown field is refused, so a typo
    (``max_tim``) is not silently ignored."""

    model_config = ConfigDict(strict=True, extra="forbid", populate_by_name=True)


def plain(model: BaseModel) -> dict:
    """What ``model`` validated, as JSON data: by alias, without the fields left out."""
    return model.model_dump(by_alias=True, exclude_unset=True)


# --------------------------------------------------------------------------- ZONE STATE, STEP


class ObjectState(_Shape):
    """One object in a zone of interest, its position in the zone's own frame (seed 001 eq. 2)."""

    id: Text = Field(..., examples=["bowl"])
    type: Text = Field(..., examples=["bowl"])
    pos: Vec3 = Field(..., examples=[[-0.04, 0.01, 0.0]])


class Zone(_Shape):
    """S^i_k: what one zone of interest holds, and optionally where the zone is."""

    pose: Pose = None
    objects: Annotated[list[ObjectState], most(MAX_ZONE_OBJECTS)] = Field(
        ..., max_length=MAX_ZONE_OBJECTS)


def _count(objects: Any) -> int:
    """How many objects a zone holds, validated (a :class:`Zone`) or raw JSON."""
    if isinstance(objects, Zone):
        return len(objects.objects)
    inner = objects.get("objects") if isinstance(objects, dict) else None
    return len(inner) if isinstance(inner, list) else 0


def _state_objects(zones: Any) -> Any:
    """At most :data:`~service.limits.MAX_STATE_OBJECTS` objects over all the zones (counted
    on the raw JSON first, so a huge state is refused before its objects are validated)."""
    if not isinstance(zones, dict) or len(zones) > MAX_ZONES or any(
            _count(z) > MAX_ZONE_OBJECTS for z in zones.values()):
        return zones  # the nearer limit names it (a zone's objects, the zones)
    got = sum(_count(z) for z in zones.values())
    if got > MAX_STATE_OBJECTS:
        raise PydanticCustomError(
            "over_limit", "at most {most} objects allowed in one zone state (all its zones), "
            "got {got}", {"most": MAX_STATE_OBJECTS, "got": got})
    return zones


#: ZONE STATE: ``{ZONE: {"pose" (optional), "objects": [...]}}``, bounded in zones, objects a
#: zone and objects in all (``service/limits.py``)
ZoneState = Annotated[
    Annotated[dict[Key, Zone], Field(max_length=MAX_ZONES)],
    BeforeValidator(_state_objects), most(MAX_ZONES),
    BeforeValidator(_expect_object("an object of zones {ZONE: {objects}}")),
    Field(description=f"at most {MAX_ZONES} zones, {MAX_ZONE_OBJECTS} objects a zone and "
          f"{MAX_STATE_OBJECTS} objects in all",
          json_schema_extra={"x-max-objects": MAX_STATE_OBJECTS},
          examples=[{"table": {"objects": [
              {"id": "bowl", "type": "bowl", "pos": [0.0, 0.0, 0.0]}]}}])]


class Step(_Shape):
    """STEP: one Pick or Place of one object in one zone (seed 001 section III)."""

    primitive: str = Field(..., pattern="^(pick|place)$", examples=["pick"])
    object: Text = Field(..., examples=["bowl"])
    zone: Text = Field(..., examples=["sink"])
    pos: Vec3 = Field(..., examples=[[0.0, 0.0, 0.0]])


# --------------------------------------------------------------------------- SCENARIO


class Obstacle(_Closed):
    from_: Point = Field(..., alias="from")
    to: Point


class Robot(_Closed):
    at: Place = None
    yaw: Finite = Field(None, description="heading in radians")


class Waypoint(_Closed):
    t: Finite = Field(..., ge=0, description="sim seconds when the person reaches `at`")
    at: Place


class Person(_Closed):
    name: Text = Field(..., examples=["Kevin"])
    at: Place
    from_: Finite = Field(None, alias="from", ge=0,
                                    description="present from this sim second (default 0)")
    until: Optional[Finite] = Field(None, description="gone from this sim second (default: "
                                    "never)")
    talk: Finite = Field(None, ge=0, description="seconds they talk when asked "
                                   "(default 10)")
    walk: list[Waypoint] = Field(None, description="places they walk to, in time "
                                           "order")


class Target(_Closed):
    name: Text = Field(..., examples=["light-green"])
    color: Text = Field(None, description="default: the name")
    at: Point


class Door(_Closed):
    """A door's state; a door the world does not have needs its panel's hinge and end."""

    open: bool = None
    from_: Point = Field(None, alias="from", description="the hinge (a new door)")
    to: Point = Field(None, description="the panel's free end (a new door)")


Probability = Annotated[float, Field(ge=0, le=1)]


class Faults(_Closed):
    """How often each fault happens, as a probability per attempt (seeded by ``seed``)."""

    crowded_grasp: Probability = None
    drop: Probability = None
    slip: Probability = None


class Scenario(_Closed):
    """SCENARIO: the world a run happens in. With ``world`` it changes only what it gives of
    that built-in world (a zone given without a pose keeps the world's pose)."""

    world: Text = Field(None, description="a built-in world: lab, kitchen, arena, "
                                  "sorting", examples=["lab"])
    locations: Annotated[dict[Key, Point], most(500)] = Field(None, max_length=500)
    obstacles: Annotated[list[Obstacle], most(300)] = Field(None, max_length=300)
    robot: Robot = None
    people: Annotated[list[Person], most(100)] = Field(None, max_length=100)
    #: a scenario's zones are bounded like any ZONE STATE (and sim/scenario.py holds each zone
    #: to the simulator's own MAX_ZONE_OBJECTS)
    zones: Annotated[dict[Key, Zone], Field(max_length=MAX_ZONES), most(MAX_ZONES),
                     BeforeValidator(_expect_object("an object of zones {ZONE: {objects}}"))
                     ] = None
    targets: Annotated[list[Target], most(200)] = Field(None, max_length=200)
    doors: Annotated[dict[Key, Door], most(100)] = Field(None, max_length=100)
    faults: Faults = None
    seed: int = Field(None, ge=0, le=2**32 - 1)
    #: loose bodies (boxes, posts); their shapes are checked by sim/scenario.py, which names
    #: the field (world.props[0].shape)
    props: Annotated[list[dict[str, Any]], most(100)] = Field(None, max_length=100)


def _world_tag(v: Any) -> str:
    return "~name" if isinstance(v, str) else "~scenario"


#: a built-in world's name or a SCENARIO
World = Annotated[Union[Annotated[Text, Tag("~name")], Annotated[Scenario, Tag("~scenario")]],
                  Discriminator(_world_tag),
                  Field(description="a built-in world's name (lab, kitchen, arena, sorting) or "
                        "a SCENARIO")]


# --------------------------------------------------------------------------- EVENT, OBSERVATION, TRACE


class Event(_Shape):
    """EVENT: one line of a run's transcript, in time order."""

    t: float = Field(..., description="sim seconds", examples=[3.2])
    event: str = Field(..., description="a behavior (goto, say, pick, ...) or a control event "
                       "(task_start, task_end, interrupt, resume, retry, replan)",
                       examples=["goto"])


class Observation(_Shape):
    """OBSERVATION: one step of a task-graph demonstration (seed 003 section III)."""

    activity: Text = Field(..., examples=["Reach"])
    properties: Annotated[dict[Key, Any], most(MAX_OBSERVATION_PROPERTIES)] = Field(
        None, max_length=MAX_OBSERVATION_PROPERTIES,
                                       examples=[{"IsInHand": True}])
    objects: Annotated[list[Text], most(MAX_OBSERVATION_OBJECTS)] = Field(
        None, max_length=MAX_OBSERVATION_OBJECTS, examples=[["Orange"]])


class Frame(_Shape):
    t: Finite = Field(..., description="sim seconds; frames in increasing time")
    effects: Annotated[dict[Key, bool], most(MAX_FRAME_BEHAVIORS)] = Field(
        None, max_length=MAX_FRAME_BEHAVIORS,
                                     description="BEHAVIOR_ID: whether its effect holds",
                                     examples=[{"Track(green)": True}])
    params: dict[Key, dict[str, Any]] = Field(
        None, examples=[{"Track(green)": {"angle": 90, "distance": 0.4}}])
    salient: bool = None


class Trace(_Shape):
    """TRACE: a behavior-network demonstration as the learner observed it (seed 002 section 3.2)."""

    dt: Finite = Field(..., gt=0, description="seconds between frames")
    frames: Annotated[list[Frame], most(MAX_TRACE_FRAMES)] = Field(
        ..., min_length=1, max_length=MAX_TRACE_FRAMES)


# --------------------------------------------------------------------------- request bodies


class DialogOpen(_Closed):
    """``POST /dialog``: ``{}``, or the world whose map grounds "come here" (default lab)."""

    world: World = None


MAX_UTTERANCE = 1000  # reasoning.dialog.MAX_UTTERANCE, checked there too


class Utterance(_Closed):
    """``POST /dialog/{ID}``: one utterance, where the teacher stands, and whether to run what
    it asks for at once."""

    text: Text = Field(..., max_length=MAX_UTTERANCE, examples=["When I say sound the alert"])
    teacher_at: Optional[Place] = None
    execute: bool = None
    max_time: float = Field(None, gt=0, description="sim seconds (capped at 600)")


class RunRequest(_Closed):
    """``POST /run``: an activity, the world, and the sim-time limit."""

    activity: Text = Field(..., examples=["give the QRIO tour"])
    world: World = None
    max_time: float = Field(None, gt=0, description="sim seconds (default 300, "
                                      "capped at 600)")
    params: dict[str, Any] = Field(None, description="a primitive behavior's "
                                             "parameters", examples=[{"location": "door"}])
    picture: bool = Field(None, description="also answer a PNG of the robot's path")


def _demonstration_objects(snapshots: Any) -> Any:
    if not isinstance(snapshots, list):
        return snapshots
    counts = [sum(_count(z) for z in snap.values()) if isinstance(snap, dict) else 0
              for snap in snapshots]
    if any(n > MAX_STATE_OBJECTS for n in counts):
        return snapshots  # the nearer limit names it (that snapshot's objects)
    got = sum(counts)
    if got > MAX_DEMONSTRATION_OBJECTS:
        raise PydanticCustomError(
            "over_limit", "at most {most} objects allowed over all the snapshots of one "
            "demonstration, got {got}", {"most": MAX_DEMONSTRATION_OBJECTS, "got": got})
    return snapshots


class TaskMapRequest(_Shape):
    """``POST /taskmaps``: the zone states observed during one demonstration, in order."""

    label: Text = Field(..., examples=["set the table"])
    snapshots: Annotated[list[ZoneState], BeforeValidator(_demonstration_objects),
                         most(MAX_SNAPSHOTS)] = Field(
        ..., max_length=MAX_SNAPSHOTS,
        description=f"at most {MAX_SNAPSHOTS} snapshots and {MAX_DEMONSTRATION_OBJECTS} "
        "objects over all of them", json_schema_extra={"x-max-objects": MAX_DEMONSTRATION_OBJECTS})


class PlanRequest(_Shape):
    """``POST /taskmaps/{label}/plan``: the zone states observed now."""

    initial: ZoneState


class TaskMapOut(_Shape):
    label: str = Field(..., examples=["set the table"])
    steps: list[Step]
    final: ZoneState


class PlanOut(_Shape):
    steps: list[Step]


class Demonstration(_Shape):
    """``POST /graphs/{name}/demonstrations``: one demonstration, step by step."""

    steps: Annotated[list[Observation], most(MAX_DEMONSTRATION_STEPS)] = Field(
        ..., min_length=1, max_length=MAX_DEMONSTRATION_STEPS,
                                     examples=[[
        {"activity": "Reach", "objects": ["Orange"]},
        {"activity": "Take", "properties": {"IsInHand": True}}]])


class InferRequest(_Shape):
    """``POST /graphs/{name}/infer``: the key activity and where to stop (seed 003 Algorithm 2)."""

    key: Text = Field(..., examples=["Wipe"])
    stop: Text = Field(..., examples=["Release"])
    start: Text = None
    properties: dict[Key, Any] = None
    objects: list[Text] = Field(None, description="what the sensors see now "
                                          "(candidates)")


class Value(_Shape):
    activity: Text = None
    property: Text = Field(..., examples=["HasDestination"])
    value: Any = Field(..., examples=["Trash"])
    position: int = Field(None, ge=0)


class SaveRequest(_Shape):
    """``POST /graphs/{name}/tasks``: an inferred task, with its variables filled (fig. 5b)."""

    label: Text = Field(..., examples=["put the orange into the trash"])
    activities: list[Text] = Field(..., min_length=1, examples=[[
        "Reach", "Take", "PutSomethingSomewhere", "Release"]])
    values: list[Value] = None
    learn: bool = True
    object: Text = Field(None, description="what the task acts on, e.g. Orange")


class Teacher(_Closed):
    """Robot-to-robot teaching (seed 002 section 5): the stored network a teacher robot runs."""

    network: Text = Field(..., examples=["deliver the box"])
    world: World = None
    seed: int = Field(None, ge=0, le=2**32 - 1)
    max_time: float = Field(None, gt=0, allow_inf_nan=False,
                            description="sim seconds the teacher robot may run")


class NetworkRequest(_Closed):
    """``POST /networks``: learn a behavior network from a TRACE (or from a teacher robot)."""

    label: Text = Field(..., examples=["deliver the box"])
    trace: Trace = None
    teacher: Teacher = None
    epsilon: float = Field(None, ge=0, allow_inf_nan=False)
    min_duration: float = Field(None, ge=0, allow_inf_nan=False)
    max_distance: float = Field(None, gt=0, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _trace_or_teacher(cls, data: Any) -> Any:
        if isinstance(data, dict) and "trace" in data and "teacher" in data:
            raise PydanticCustomError("trace_or_teacher",
                                      "give a trace or a teacher, not both")
        return data


# --------------------------------------------------------------------------- error messages


def where(loc: tuple) -> str:
    """A pydantic location as the path the lower layers name: ``world.people[0].at``."""
    out = ""
    for part in loc:
        if part in ("body", "query", "path", "header") and not out or part in _TAGS:
            continue
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "body"


_PHRASES = {
    "missing": "missing",
    "extra_forbidden": "unknown field",
    "string_type": "expected a string, got {kind}",
    "float_type": "expected a number, got {kind}",
    "int_type": "expected a whole number, got {kind}",
    "bool_type": "expected true or false, got {kind}",
    "list_type": "expected a list, got {kind}",
    "dict_type": "expected a JSON object, got {kind}",
    "model_type": "expected a JSON object, got {kind}",
    "model_attributes_type": "expected a JSON object, got {kind}",
    "finite_number": "expected a finite number, got {input!r:.40}",
    "int_from_float": "expected a whole number, got {input!r:.40}",
    "string_pattern_mismatch": "{input!r:.40} is not allowed here",
}


def message(err: dict) -> str:
    """One pydantic error as ``path: what was wrong``."""
    kind, ctx, value = err.get("type", ""), err.get("ctx") or {}, err.get("input")
    path = where(tuple(err.get("loc", ())))
    if kind in _PHRASES:
        text = _PHRASES[kind].format(kind=_kind(value), input=value)
        if kind == "string_pattern_mismatch" and ctx.get("pattern") == "^(pick|place)$":
            text = f"{value!r:.40} is not pick or place"
    elif kind in ("too_long", "string_too_long") and isinstance(value, str):
        text = f"longer than {ctx.get('max_length')} characters ({len(value)})"
    elif kind == "too_long":
        text = f"at most {ctx.get('max_length')} allowed, got {len(value)}"
    elif kind == "too_short":
        text = ("expected a non-empty list" if ctx.get("min_length") == 1 else
                f"expected at least {ctx.get('min_length')} items, got {len(value)}")
    elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        bound = next(iter(ctx.values()), None)
        bound = f"{bound:g}" if isinstance(bound, (int, float)) else bound
        rel = {"greater_than": "more than", "greater_than_equal": "at least",
               "less_than": "less than", "less_than_equal": "at most"}[kind]
        text = f"must be {rel} {bound}, got {value!r:.40}"
    elif kind == "json_invalid":
        return f"body is not valid JSON ({ctx.get('error', err.get('msg'))})"
    else:
        text = err.get("msg", "invalid")
    return f"{path}: {text}"


def describe(errors: list[dict]) -> str:
    """Every error of a failed validation, one sentence each, joined by ``; ``."""
    seen: list[str] = []
    for err in errors:
        text = message(err)
        if text not in seen:
            seen.append(text)
    return "; ".join(seen) or "invalid request"
