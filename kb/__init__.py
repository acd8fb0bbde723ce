"""The store: one RDF dataset in Oxigraph (embedded on disk, or a SPARQL 1.1 server) holding
everything the robot learns.

``KnowledgeBase.open(path=None, ontology=None)`` is the entry point; the structures it stores are
the plain dataclasses of :mod:`kb.structures`.
"""

from kb.store import ActivityInfo, ClassInfo, KnowledgeBase
from kb.structures import (KINDS, BehaviorNetwork, Condition, Contingency, NetworkLink,
                           NetworkNode, ObjectState, Step, Task, TaskGraph, TaskItem, TaskMap,
                           Todolist, TodoItem, Transition, TransitionProperty, ZoneState)

__all__ = ["KnowledgeBase", "ActivityInfo", "ClassInfo", "KINDS", "Task", "TaskItem", "Condition",
           "Contingency", "Todolist", "TodoItem", "TaskGraph", "Transition",
           "TransitionProperty", "BehaviorNetwork", "NetworkNode", "NetworkLink", "TaskMap",
           "Step", "ZoneState", "ObjectState"]
