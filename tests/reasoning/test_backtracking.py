"""Sibling and backtracking analysis (seed 003): which present class stands in, and why."""

import pytest

from kb import KnowledgeBase
from reasoning import taxonomy
from reasoning.backtracking import find_analogue
from tests.conftest import FIXTURES

SANDWICH = ["Reach", "Take", "Unwrap", "PutSomethingSomewhere", "Release", "Cut", "Spread"]


def test_wipe_climbs_to_the_unwrapping_structure(kb):
    a = find_analogue(taxonomy(kb), "Wipe", SANDWICH)
    assert (a.match, a.method, a.path) == ("Unwrap", "backtrack",
                                           ("Wipe", "Clean", "RemoveSomething"))
    assert a.similarity == pytest.approx(0.4)


def test_sibling_first(kb):
    a = find_analogue(taxonomy(kb), "Wipe", SANDWICH + ["Sweep"])
    assert (a.match, a.method, a.path) == ("Sweep", "sibling", ("Wipe", "Clean"))


def test_exact_and_nothing_below_the_root(kb):
    tax = taxonomy(kb)
    assert find_analogue(tax, "Take", SANDWICH).method == "exact"
    assert find_analogue(tax, "Wipe", ["Reach", "Take"]) is None  # only the root is shared


def test_objects_tree_and_fixture_taxonomy(tmp_path):
    with KnowledgeBase.open(tmp_path / "v.sqlite3", ontology=FIXTURES / "vehicles.ttl") as kb:
        tax = taxonomy(kb)
        a = find_analogue(tax, "SportsCar", ["Sailboat", "Truck"])
        assert (a.match, a.method, a.path) == ("Truck", "backtrack",
                                               ("SportsCar", "Car", "LandVehicle"))
        a = find_analogue(tax, "Amphibian", ["Sailboat", "Truck"])
        assert a.match == "Sailboat"  # via Boat (depth 2) beats via LandVehicle (depth 1)
    with KnowledgeBase.open() as kb:
        a = find_analogue(taxonomy(kb), "Orange", ["Cheese", "Box"])
        assert (a.match, a.method) == ("Cheese", "backtrack")
        assert a.path == ("Orange", "Fruit", "Food")
