"""Wu-Palmer similarity (seed 003 eq. 1): the paper's figures, and the fast path held against a
literal evaluation of the formula over explicitly enumerated paths."""

import itertools

import pytest

from kb import KnowledgeBase
from reasoning import similarity, taxonomy, wu_palmer
from tests.conftest import FIXTURES


def paths_up(parents, c):
    """Every path from c up to a root, as lists of classes (c first)."""
    if not parents[c]:
        return [[c]]
    return [[c] + p for parent in parents[c] for p in paths_up(parents, parent)]


def literal_wu_palmer(parents, a, b):
    """Eq. 1 read literally: for every common class on some path of a and of b, D_i and D_j are
    edge counts along those paths and D_ij the edges from the common class to the root; keep the
    best. No precomputed tables."""
    if a == b:
        return 1.0
    best = 0.0
    for pa in paths_up(parents, a):
        for pb in paths_up(parents, b):
            for c in set(pa) & set(pb):
                di, dj = pa.index(c), pb.index(c)
                dc = min(len(p) - 1 for p in paths_up(parents, c))
                if dc:
                    best = max(best, 2 * dc / (di + dj + 2 * dc))
    return best


def test_paper_figures(kb):
    assert round(wu_palmer(kb, "Sweep", "Wipe"), 2) == 0.67
    assert round(wu_palmer(kb, "Unwrap", "Wipe"), 2) == 0.4
    assert wu_palmer(kb, "Take", "Take") == 1.0
    s = similarity(kb, "Sweep", "Wipe")
    assert s.common == "Clean"
    assert similarity(kb, "Unwrap", "Wipe").common == "RemoveSomething"


def test_wipe_is_closest_to_sweep_among_graph_activities(kb):
    """Seed 003 III-D: Wipe matches Sweep in the graph of fig. 3c."""
    from reasoning import most_similar
    ranked = most_similar(kb, "Wipe", ["Reach", "Take", "Unwrap", "Sweep", "Release"])
    assert [r.a for r in ranked[:2]] == ["Sweep", "Unwrap"]


def test_share_only_the_root_is_zero(kb):
    assert wu_palmer(kb, "Wipe", "Reach") == 0.0  # both directly below Activity
    assert wu_palmer(kb, "Wipe", "Orange") == 0.0  # different trees


def test_unknown_class_raises(kb):
    from ontology.errors import UnknownTermError
    with pytest.raises(UnknownTermError, match="Wpie"):
        wu_palmer(kb, "Wpie", "Wipe")


def test_fast_path_matches_literal_formula_on_the_tbox(kb):
    tax = taxonomy(kb)
    names = sorted(c for c in tax.parents if tax.is_a(c, "Activity") or tax.is_a(c, "Property")
                   or tax.is_a(c, "PhysicalObject"))
    for a, b in itertools.combinations(names, 2):
        assert wu_palmer(kb, a, b) == pytest.approx(literal_wu_palmer(tax.parents, a, b)), (a, b)


def test_fixture_only_taxonomy_with_multiple_inheritance(tmp_path):
    """A taxonomy with no tk: terms at all, loaded from a test fixture."""
    with KnowledgeBase.open(tmp_path / "v.sqlite3", ontology=FIXTURES / "vehicles.ttl") as kb:
        tax = taxonomy(kb)
        assert tax.depth["Vehicle"] == 0 and tax.depth["Amphibian"] == 3
        # Amphibian meets Sailboat through Boat (depth 2): 2*2/(1+1+4)
        assert wu_palmer(kb, "Amphibian", "Sailboat") == pytest.approx(4 / 6)
        assert similarity(kb, "Amphibian", "Sailboat").common == "Boat"
        # and SportsCar through Car
        assert similarity(kb, "Amphibian", "SportsCar").common == "Car"
        names = sorted(tax.descendants("Vehicle"))
        for a, b in itertools.combinations(names, 2):
            assert wu_palmer(kb, a, b) == pytest.approx(literal_wu_palmer(tax.parents, a, b))


def test_extension_classes_are_seen_and_tables_rebuilt(tmp_path):
    path = tmp_path / "x.sqlite3"
    with KnowledgeBase.open(path) as kb:
        assert "Mop" not in taxonomy(kb)
        kb.sparql("INSERT DATA { tk:Scrub a owl:Class ; rdfs:subClassOf tk:Clean }")
        assert wu_palmer(kb, "Scrub", "Wipe") == pytest.approx(4 / 6)  # rebuilt after update
    with KnowledgeBase.open(path, ontology=FIXTURES / "extension.ttl") as kb:
        assert wu_palmer(kb, "Mop", "Wipe") == pytest.approx(4 / 6)
        assert taxonomy(kb).is_a("HasSurface", "UserDefinedProperty")


def test_batch_path_matches_single_queries(kb):
    from reasoning.similarity import similarity_values
    tax = taxonomy(kb)
    names = sorted(tax.descendants("Activity"))
    for a in ("Wipe", "Take", "Activity", "Pick"):
        assert similarity_values(tax, a, names) == pytest.approx(
            [literal_wu_palmer(tax.parents, a, b) for b in names])


def random_dag(n, seed, two=0.4):
    """A seeded taxonomy of ``n`` classes under two roots, each class with one earlier parent or
    (with probability ``two``) two: multiple inheritance, diamonds, unequal depths; with
    ``two=0`` a forest, where every pair goes through the constant-time LCA path."""
    import random
    rng = random.Random(seed)
    parents = {"R0": (), "R1": ()}
    names = ["R0", "R1"]
    for i in range(n):
        k = 2 if rng.random() < two else 1
        ps = tuple(sorted(set(rng.choice(names) for _ in range(k))))
        name = f"C{i}"
        parents[name] = ps
        names.append(name)
    return parents


@pytest.mark.parametrize("seed,two", [(3, 0.4), (11, 0.4), (29, 0.2), (5, 0.0), (17, 0.0)])
def test_fast_path_matches_literal_formula_on_random_dags(seed, two):
    """The table-driven eq. 1 (ancestor distances and depths precomputed once) gives the literal
    formula's value on every pair, and names a common class that attains it."""
    from reasoning.similarity import similarity_in
    from reasoning.taxonomy import build_taxonomy
    parents = random_dag(40, seed, two)
    tax = build_taxonomy(parents)
    for a, b in itertools.combinations(sorted(parents), 2):
        expected = literal_wu_palmer(parents, a, b)
        got = similarity_in(tax, a, b)
        assert got.value == pytest.approx(expected), (a, b)
        assert got == similarity_in(tax, b, a)._replace(a=a, b=b), (a, b)
        if got.common is not None and got.value > 0:
            dc = tax.depth[got.common]
            da, db = tax.ancestors[a][got.common], tax.ancestors[b][got.common]
            assert 2 * dc / (da + db + 2 * dc) == pytest.approx(expected)
    if two == 0:
        assert all(tax.lca.meet(a, "R0") is not None for a in parents)  # all on the fast path


def test_similarity_is_an_immutable_value(kb):
    s = similarity(kb, "tk:Sweep", "Wipe")
    assert (s.a, s.common) == ("Sweep", "Clean")
    assert s.to_dict() == {"a": "Sweep", "b": "Wipe", "similarity": s.value, "common": "Clean"}
    with pytest.raises(AttributeError):
        s.value = 1.0
