"""The TBox vocabulary: every term of ``ontology/taskkb.owl`` named once.

A closed namespace in the spirit of rdflib's ``DefinedNamespace``: ``TK.Wipe`` is the IRI of
``tk:Wipe`` and ``TK.Wpie`` raises ``AttributeError`` instead of minting a new IRI.
``tests/ontology/test_vocab.py`` holds this list against the OWL file, both ways.
"""

from __future__ import annotations

NAMESPACE = "http://taskkb.org/ontology#"
ONTOLOGY_IRI = "http://taskkb.org/ontology"
#: namespace of everything the KB stores (the ABox); kept apart from the TBox namespace
KB_NAMESPACE = "http://taskkb.org/kb/"

CLASSES: tuple[str, ...] = (
    "Activity", "Behavior", "Goto", "Say", "Ask", "Follow", "StateChecker", "TaskTrain",
    "TodolistTrain", "Track", "PickUp", "Drop", "Push", "OpenDoor", "Init", "ActionPrimitive",
    "Pick", "Place", "SupportPrimitive", "LocateDemonstrator", "AnalyzeEnvironment", "Task",
    "InferredTask", "Todolist", "TaskMap", "BehaviorNetwork", "Idle", "Reach", "Take", "Release",
    "PutSomethingSomewhere", "Cut", "Pour", "Spread", "Sprinkle", "Open", "Close", "Stir", "Flip",
    "Squeeze", "RemoveSomething", "Clean", "Wipe", "Sweep", "Unwrap", "Property", "IsInHand",
    "HasPosition", "ObjectActedOn", "HandMotion", "IsOnTopOf", "IsInside", "IsWrapped", "IsClean",
    "HasColor", "UserDefinedProperty", "HasDestination", "HasTexture", "PhysicalObject", "Food",
    "Fruit", "Orange", "Apple", "Bread", "Cheese", "Ham", "Butter", "Wrap", "Container", "Box",
    "Trash", "Bowl", "Glass", "Cup", "Plate", "Tool", "Sponge", "Knife", "Spoon", "CuttingBoard",
    "Furniture", "Table", "Sink", "Target", "Door", "Agent", "Person", "Robot", "Location",
    "MapLocation", "ZoneOfInterest", "SqueezeArea", "StructureElement", "TaskItem", "IfItem",
    "WhileItem", "ExitItem", "FailItem", "Condition", "SeesCondition", "PresenceCondition",
    "DoorCondition", "ZoneCondition", "HoldingCondition", "Contingency", "TodoItem", "TaskGraph",
    "GraphVertex", "Transition", "TransitionProperty", "NetworkNode", "NetworkLink",
    "PermanentLink", "EnablingLink", "OrderingLink", "TaskMapStep", "ZoneState", "ObjectPlacement",
    "DemonstrationRecord", "ArchivedVersion",
)

OBJECT_PROPERTIES: tuple[str, ...] = (
    "hasItem", "firstItem", "onSuccess", "onFailure", "enablingPrecondition",
    "permanentPrecondition", "checks", "hasContingency", "event", "hasTodoItem", "hasVertex",
    "hasTransition", "fromVertex", "toVertex", "hasTransitionProperty", "hasNode", "hasLink",
    "linkFrom", "linkTo", "hasStep", "hasInitialState", "hasFinalState", "hasPlacement",
    "versionOf",
)

DATA_PROPERTIES: tuple[str, ...] = (
    "resume", "predicate", "subject", "negated", "text", "activityLabel", "params", "itemId",
    "position", "maxNumTries", "weight", "fromValue", "toValue", "isVariable", "demonstrations",
    "behaviorType", "target", "intervalStart", "intervalEnd", "salient", "primitive", "objectId",
    "objectType", "zone", "x", "y", "z", "yaw", "hasPose", "fromGraph", "createdAt",
    "learnedBy", "stepCount", "versionNumber", "archiveReason", "snapshot",
)

ANNOTATION_PROPERTIES: tuple[str, ...] = (
    "activityClass", "propertyClass", "objectClass", "graphProperty", "valueClass",
)

TERMS: frozenset[str] = frozenset(CLASSES + OBJECT_PROPERTIES + DATA_PROPERTIES + ANNOTATION_PROPERTIES)


class _ClosedNamespace:
    """Attribute access to TBox IRIs that refuses names the TBox does not define."""

    __slots__ = ()

    def __getattr__(self, name: str) -> str:
        if name in TERMS:
            return NAMESPACE + name
        raise AttributeError(f"tk:{name} is not a term of the taskkb TBox")

    def __getitem__(self, name: str) -> str:
        return self.__getattr__(name)

    def __contains__(self, name: object) -> bool:
        return name in TERMS

    def __dir__(self):
        return sorted(TERMS)


TK = _ClosedNamespace()

# Well-known non-tk IRIs used across the layers.
RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
RDFS_LABEL = "http://www.w3.org/2000/01/rdf-schema#label"
RDFS_COMMENT = "http://www.w3.org/2000/01/rdf-schema#comment"
RDFS_SUBCLASSOF = "http://www.w3.org/2000/01/rdf-schema#subClassOf"
OWL_CLASS = "http://www.w3.org/2002/07/owl#Class"
OWL_THING = "http://www.w3.org/2002/07/owl#Thing"
OWL_NAMED_INDIVIDUAL = "http://www.w3.org/2002/07/owl#NamedIndividual"

#: prefixes every SPARQL query may use without declaring them
PREFIXES: dict[str, str] = {
    "tk": NAMESPACE,
    "kb": KB_NAMESPACE,
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "owl": "http://www.w3.org/2002/07/owl#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    # W3C PROV-O: who taught a stored structure, when, and from what (kb/provenance.py)
    "prov": "http://www.w3.org/ns/prov#",
}
