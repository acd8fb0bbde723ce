"""The execution-map planner and the execution monitor (seed 001 section IV, figs. 2-4, 7, V-B)."""

from __future__ import annotations

import copy

import pytest

from kb import examples
from kb.structures import ObjectState as O
from kb.structures import Step, ZoneState as Z
from ontology.errors import ValidationError
from kb.structures import TaskMap
from reasoning.execution_map import (FreeSpace, Monitor, UnreachableError, final_reached, free_spot,
                                     plan, step_achieved)
from reasoning.task_map import learn_task_map

BOWL_T, GLASS_T = (-0.0432, 0.0075, -0.0212), (-0.2226, 0.0148, -0.0164)


def brief(steps):
    return [(s.primitive, s.object, s.zone) for s in steps]


@pytest.fixture
def table_map():
    return examples.set_the_table()


# --------------------------------------------------------------------------- section V-B


def test_first_perform_test_all_on_the_sink_copies_the_task_map(table_map):
    """V-B first test: objects on the sink at other positions -> the 4 primitives, same order."""
    start = {"table": Z([]), "sink": Z([O("bowl", "bowl", (0.10, -0.05, 0.01)),
                                        O("glass", "glass", (0.20, 0.05, 0.0))])}
    em = plan(table_map, start)
    assert brief(em.steps) == brief(table_map.steps)
    assert em.steps[0].pos == (0.10, -0.05, 0.01)  # picked where it is now
    assert em.steps[1].pos == BOWL_T and em.steps[3].pos == GLASS_T
    assert em.pruned == []


def test_fig7_bowl_already_in_place_keeps_only_the_glass_steps(table_map):
    """V-B second test as the text tells it: the bowl already on the table at its final spot,
    so its two primitives are pruned and only the glass is moved."""
    start = {"table": Z([O("bowl", "bowl", (BOWL_T[0] + 0.01, BOWL_T[1], BOWL_T[2]))]),
             "sink": Z([O("glass", "glass", (0.0, 0.0, 0.0))])}
    em = plan(table_map, start)
    assert brief(em.steps) == [("pick", "glass", "sink"), ("place", "glass", "table")]
    assert {s.object for s, _ in em.pruned} == {"bowl"}
    assert all("phase 1" in why for _, why in em.pruned)


def test_fig7_caption_glass_already_in_place_keeps_the_first_two_primitives(table_map):
    """Fig. 7's caption (and "the third and fourth primitives are removed"): the glass steps go."""
    start = {"table": Z([O("glass", "glass", GLASS_T)]),
             "sink": Z([O("bowl", "bowl", (0.0, 0.0, 0.0))])}
    em = plan(table_map, start)
    assert em.steps == [Step("pick", "bowl", "sink", (0.0, 0.0, 0.0)), table_map.steps[1]]


def test_fig5_bowl_on_the_table_in_the_wrong_position_is_shifted(table_map):
    """Fig. 5: the bowl is on the table but elsewhere: it is shifted there, then the glass."""
    start = {"table": Z([O("bowl", "bowl", (0.15, 0.10, -0.02))]),
             "sink": Z([O("glass", "glass", (0.0, 0.0, 0.0))])}
    em = plan(table_map, start)
    assert brief(em.steps) == [("pick", "bowl", "table"), ("place", "bowl", "table"),
                               ("pick", "glass", "sink"), ("place", "glass", "table")]


def test_objects_with_other_ids_are_matched_by_type(table_map):
    start = {"table": Z([]), "sink": Z([O("obj-7", "glass", (0, 0, 0)),
                                        O("obj-3", "bowl", (0.1, 0, 0))])}
    em = plan(table_map, start)
    assert brief(em.steps) == [("pick", "obj-3", "sink"), ("place", "obj-3", "table"),
                               ("pick", "obj-7", "sink"), ("place", "obj-7", "table")]
    assert em.binding == {"bowl": "obj-3", "glass": "obj-7"}


def test_type_matching_prefers_the_object_already_in_place():
    tm = learn_task_map("two cups", [
        {"t": Z([]), "s": Z([O("c1", "cup", (0, 0, 0)), O("c2", "cup", (0.2, 0, 0))])},
        {"t": Z([O("c1", "cup", (0.1, 0.1, 0))]), "s": Z([O("c2", "cup", (0.2, 0, 0))])}])
    start = {"t": Z([O("x", "cup", (0.1, 0.1, 0))]), "s": Z([O("y", "cup", (0.2, 0, 0))])}
    assert plan(tm, start).steps == []


# --------------------------------------------------------------------------- fig. 4


A, B, C = (0.0, 0.0, 0.0), (0.20, 0.0, 0.0), (0.10, 0.15, 0.0)


@pytest.fixture
def fig4_map():
    """One zone, three objects: A placed, C placed, C taken away, B placed (B and C brought in
    from outside the zone of interest)."""
    return learn_task_map("fig 4", [
        {"table": Z([])},
        {"table": Z([O("A", "A", A)])},
        {"table": Z([O("A", "A", A), O("C", "C", C)])},
        {"table": Z([O("A", "A", A), O("B", "B", B)])},
    ])


def test_fig4_learned_map(fig4_map):
    assert brief(fig4_map.steps) == [("place", "A", "table"), ("place", "C", "table"),
                                     ("pick", "C", "table"), ("place", "B", "table")]
    assert sorted(o.id for o in fig4_map.final["table"].objects) == ["A", "B"]


def test_fig4_planner_prunes_a_and_c_and_first_takes_the_obstruction_away(fig4_map):
    """Fig. 4: Place(A) pruned (phase 1), the steps on C pruned (phase 2), a Pick of the
    obstructing object D added before Place(B) (phase 4; one zone, so it is set aside)."""
    start = {"table": Z([O("A", "A", A), O("D", "D", (B[0] + 0.02, B[1] + 0.01, 0.0))])}
    em = plan(fig4_map, start)
    assert brief(em.steps) == [("pick", "D", "table"), ("place", "B", "table")]
    reasons = {(s.primitive, s.object): why for s, why in em.pruned}
    assert "phase 1" in reasons[("place", "A")]
    assert "phase 2" in reasons[("place", "C")] and "phase 2" in reasons[("pick", "C")]
    assert [(s.object, why.split(":")[0]) for s, why in em.added] == [("D", "phase 4")]


def test_fig4_with_b_in_the_zone_at_the_wrong_spot(fig4_map):
    start = {"table": Z([O("A", "A", A), O("B", "B", (-0.2, -0.1, 0.0)),
                         O("D", "D", (B[0], B[1] + 0.03, 0.0))])}
    em = plan(fig4_map, start)
    assert brief(em.steps) == [("pick", "D", "table"), ("pick", "B", "table"),
                               ("place", "B", "table")]


def test_obstruction_goes_to_free_space_in_another_zone(table_map):
    """Section IV, third case: an object not in the final configuration blocks the bowl's spot;
    it is moved first to free space on the sink, clear of every object there."""
    start = {"table": Z([O("plate", "plate", (BOWL_T[0] + 0.03, BOWL_T[1], BOWL_T[2]))]),
             "sink": Z([O("bowl", "bowl", (0.0, 0.0, 0.0)), O("glass", "glass", (0.1, 0.0, 0.0))])}
    em = plan(table_map, start)
    assert brief(em.steps) == [("pick", "plate", "table"), ("place", "plate", "sink"),
                               ("pick", "bowl", "sink"), ("place", "bowl", "table"),
                               ("pick", "glass", "sink"), ("place", "glass", "table")]
    spot = em.steps[1].pos
    for pos in ((0.0, 0.0), (0.1, 0.0)):
        assert ((spot[0] - pos[0]) ** 2 + (spot[1] - pos[1]) ** 2) ** 0.5 > 0.08


def test_an_object_in_place_never_counts_as_an_obstruction(table_map):
    close = (BOWL_T[0], BOWL_T[1] + 0.05, BOWL_T[2])
    tm = copy.deepcopy(table_map)
    tm.final["table"].objects[1].pos = close  # the glass's final spot next to the bowl's
    tm.steps[3].pos = close
    start = {"table": Z([O("glass", "glass", close)]), "sink": Z([O("bowl", "bowl", (0, 0, 0))])}
    assert brief(plan(tm, start).steps) == [("pick", "bowl", "sink"), ("place", "bowl", "table")]


def test_object_only_in_the_demo_is_taken_away_when_present():
    tm = learn_task_map("clear", [{"t": Z([O("c", "cup", (0, 0, 0))])}, {"t": Z([])}])
    assert brief(plan(tm, {"t": Z([O("c", "cup", (0.1, 0, 0))])}).steps) == [("pick", "c", "t")]
    assert plan(tm, {"t": Z([])}).steps == []


def test_free_spot_respects_objects_and_reserved_spots():
    state = {"z": Z([O("a", "x", (0.0, 0.0, 0.0))])}
    spot = free_spot(state, "z", keep_clear=[(0.1, 0.0, 0.0)], extent=(0.2, 0.2))
    assert spot is not None
    assert ((spot[0]) ** 2 + spot[1] ** 2) ** 0.5 > 0.08
    assert ((spot[0] - 0.1) ** 2 + spot[1] ** 2) ** 0.5 > 0.08
    assert free_spot(state, "z", extent=(0.02, 0.02)) is None


# --------------------------------------------------------------------------- bad input


def test_unreachable_final_state_names_the_object(table_map):
    start = {"table": Z([]), "sink": Z([O("bowl", "bowl", (0, 0, 0))])}
    with pytest.raises(UnreachableError, match="glass 'glass'.*'table'"):
        plan(table_map, start)


def test_unknown_zone_in_the_initial_state(table_map):
    with pytest.raises(ValidationError, match="unknown zone 'fridge'"):
        plan(table_map, {"fridge": Z([])})


def test_duplicate_ids_across_zones(table_map):
    start = {"table": Z([O("bowl", "bowl", (0, 0, 0))]),
             "sink": Z([O("bowl", "bowl", (0, 0, 0)), O("glass", "glass", (0, 0, 0))])}
    with pytest.raises(ValidationError, match="also in zone"):
        plan(table_map, start)


# --------------------------------------------------------------------------- the monitor


def _after(state, step, holding):
    """What a perfect robot leaves after ``step``."""
    state = copy.deepcopy(state)
    for zs in state.values():
        zs.objects = [o for o in zs.objects if o.id != step.object]
    if step.primitive == "place":
        state[step.zone].objects.append(O(step.object, step.object, step.pos))
        return state, None
    return state, step.object


def test_monitor_runs_a_perfect_execution_to_the_final_state(table_map):
    state = copy.deepcopy(table_map.initial)
    m = Monitor(table_map, state)
    holding = None
    while m.current is not None:
        state, holding = _after(state, m.current, holding)
        assert m.report(state, holding) in ("next", "done")
    assert m.events == [] and final_reached(table_map, state)


def test_monitor_retries_a_failed_grasp_then_goes_on(table_map):
    state = copy.deepcopy(table_map.initial)
    m = Monitor(table_map, state, max_retries=2)
    assert m.report(state, None) == "retry"  # the grasp missed: the bowl is still on the sink
    assert m.events[-1]["event"] == "retry" and m.events[-1]["object"] == "bowl"
    state, holding = _after(state, m.current, None)
    assert m.report(state, holding) == "next"


def test_monitor_replans_when_the_object_slipped_while_driving(table_map):
    state = copy.deepcopy(table_map.initial)
    m = Monitor(table_map, state)
    state, holding = _after(state, m.current, None)
    m.report(state, holding)
    # the bowl fell back onto the sink at another spot on the way: the Place did not happen
    state["sink"].objects.append(O("bowl", "bowl", (0.15, 0.1, 0.0)))
    assert m.report(state, None) == "replan"
    assert m.events[-1]["event"] == "replan"
    assert m.current == Step("pick", "bowl", "sink", (0.15, 0.1, 0.0))


def test_monitor_fails_naming_the_lost_object(table_map):
    state = copy.deepcopy(table_map.initial)
    m = Monitor(table_map, state)
    state, holding = _after(state, m.current, None)
    m.report(state, holding)
    assert m.report(state, None) == "fail"  # lost on the floor: in no zone any more
    assert "bowl" in m.reason


def test_step_achieved_needs_the_right_zone_and_position():
    step = Step("place", "b", "t", (0.0, 0.0, 0.0))
    assert step_achieved(step, {"t": Z([O("b", "bowl", (0.01, 0, 0))])}, None)
    assert not step_achieved(step, {"t": Z([O("b", "bowl", (0.2, 0, 0))])}, None)
    assert not step_achieved(step, {"t": Z([]), "s": Z([O("b", "bowl", (0, 0, 0))])}, None)
    assert step_achieved(Step("pick", "b", "t"), {"t": Z([])}, "b")
    assert not step_achieved(Step("pick", "b", "t"), {"t": Z([O("b", "bowl", (0, 0, 0))])}, None)


def test_an_object_placed_earlier_in_the_map_is_not_moved_away_again():
    """Two final spots 6 cm apart (closer than the clearance): the second Place must not
    treat the first object, already placed, as an obstruction."""
    tm = learn_task_map("close pair", [
        {"t": Z([]), "s": Z([O("a", "cup", (0, 0, 0)), O("b", "cup", (0.2, 0, 0))])},
        {"t": Z([O("a", "cup", (0.0, 0.0, 0)), O("b", "cup", (0.06, 0.0, 0))]), "s": Z([])}])
    em = plan(tm, copy.deepcopy(tm.initial))
    assert brief(em.steps) == [("pick", "a", "s"), ("place", "a", "t"),
                               ("pick", "b", "s"), ("place", "b", "t")]
    assert em.added == []


def _free_spot_reference(state, zone, keep_clear, clearance, extent):
    """The obvious version: every grid point, nearest the centre first, against every blocker."""
    import math as m
    from reasoning.execution_map import GRID
    hx, hy = extent
    pts = []
    i = 0
    while -hx + i * GRID <= hx + 1e-9:
        j = 0
        while -hy + j * GRID <= hy + 1e-9:
            pts.append((-hx + i * GRID, -hy + j * GRID))
            j += 1
        i += 1
    pts.sort(key=lambda q: (q[0] ** 2 + q[1] ** 2, q[0], q[1]))
    blockers = [o.pos for o in state[zone].objects] + list(keep_clear)
    for x, y in pts:
        if all(m.hypot(x - b[0], y - b[1]) > clearance for b in blockers):
            return (round(x, 4), round(y, 4))
    return None


@pytest.mark.parametrize("seed", range(8))
def test_free_spot_fast_path_matches_the_reference(seed):
    import random
    rng = random.Random(seed)
    objs = [O(f"o{i}", "x", (rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), 0.0))
            for i in range(rng.randint(0, 25))]
    state = {"z": Z(objs)}
    keep = [(rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), 0.0) for _ in range(3)]
    fast = free_spot(state, "z", keep, clearance=0.08, extent=(0.35, 0.25))
    slow = _free_spot_reference(state, "z", keep, 0.08, (0.35, 0.25))
    assert (fast[:2] if fast else None) == slow


@pytest.mark.parametrize("seed", range(6))
def test_free_space_kept_while_objects_come_and_go_matches_the_reference(seed):
    """The planner's :class:`FreeSpace` answers, after every add and remove, what the literal
    definition answers for the zone as it is then."""
    import random
    rng = random.Random(seed)
    keep = [(rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), 0.0) for _ in range(4)]
    here = [O(f"o{i}", "x", (rng.uniform(-0.35, 0.35), rng.uniform(-0.25, 0.25), 0.0))
            for i in range(rng.randint(0, 10))]
    space = FreeSpace((0.35, 0.25), 0.12, here, keep)
    for k in range(60):
        if here and rng.random() < 0.4:
            gone = here.pop(rng.randrange(len(here)))
            space.remove(gone.pos)
        else:
            obj = O(f"n{k}", "x", (round(rng.uniform(-0.35, 0.35), 2),
                                   round(rng.uniform(-0.25, 0.25), 2), rng.choice([0.0, 0.01])))
            here.append(obj)
            space.add(obj.pos)
        fast = space.spot()
        slow = _free_spot_reference({"z": Z(list(here))}, "z", keep, 0.12, (0.35, 0.25))
        assert (fast[:2] if fast else None) == slow, k
        if fast is not None:
            assert fast[2] == min((o.pos[2] for o in here), default=0.0)


def _random_scene(rng):
    """A task map and an observed scene on a coarse lattice, so that final spots are often
    taken and zones fill up: every planner phase, obstructions moved and set aside."""
    zones = [f"z{i}" for i in range(rng.randint(1, 4))]
    lattice = [(round(-0.3 + 0.1 * i, 2), round(-0.2 + 0.1 * j, 2), 0.0)
               for i in range(7) for j in range(5)]
    initial, final, observed = ({z: [] for z in zones} for _ in range(3))
    steps, free = [], {z: list(lattice) for z in zones}
    goal = {z: list(lattice) for z in zones}
    for z in zones:
        rng.shuffle(free[z])
        rng.shuffle(goal[z])
    for i in range(rng.randint(3, 40)):
        oid, otype = f"o{i}", rng.choice(["bowl", "cup", "plate"])
        src, dst, z = rng.choice(zones), rng.choice(zones), rng.choice(zones)
        if not goal[dst] or not free[z]:
            break
        s_pos, g_pos = rng.choice(lattice), goal[dst].pop()
        initial[src].append(O(oid, otype, s_pos))
        final[dst].append(O(oid, otype, g_pos))
        steps += [Step("pick", oid, src, s_pos), Step("place", oid, dst, g_pos)]
        observed[z].append(O(oid, otype, free[z].pop()))  # seen somewhere
    for k in range(rng.randint(0, 20)):  # foreign objects, often on a final spot
        z = rng.choice(zones)
        spot = rng.choice(lattice)
        if all(o.pos[:2] != spot[:2] for o in observed[z]):
            observed[z].append(O(f"junk{k}", "box", spot))
    tm = TaskMap("random", steps, {z: Z(v) for z, v in final.items()},
                 {z: Z(v) for z, v in initial.items()})
    return tm, {z: Z(v) for z, v in observed.items()}


@pytest.mark.parametrize("seed", range(40))
def test_obstructions_go_where_the_literal_free_spot_says(seed):
    """Seeded random scenes: replaying the plan, every obstruction moved to free space lands on
    the point the literal definition picks in the scene as it is then (inside the zone's area,
    clear of every object and final spot), and one set aside had no free point in any other
    zone. (The plans were also checked equal, step for step, to those of the planner before
    :class:`FreeSpace` on 400 such scenes and the benchmark's: docs/performance.md.)"""
    import random
    from reasoning.execution_map import CLEARANCE, DEFAULT_EXTENT, FREE_FACTOR, _apply
    rng = random.Random(seed)
    tm, observed = _random_scene(rng)
    em = plan(tm, observed)
    freed = {id(s) for s, why in em.added if "free space" in why}
    spots = {z: [o.pos for o in zs.objects] for z, zs in tm.final.items()}
    state, hand = copy.deepcopy(observed), []
    for n, step in enumerate(em.steps):
        if step.primitive == "place" and id(step) in freed:
            want = _free_spot_reference(state, step.zone, spots.get(step.zone, []),
                                        FREE_FACTOR * CLEARANCE, DEFAULT_EXTENT)
            assert want == step.pos[:2], (n, step)
            assert abs(step.pos[0]) <= DEFAULT_EXTENT[0] and abs(step.pos[1]) <= DEFAULT_EXTENT[1]
        _apply(state, step, hand)
        aside = (step.primitive == "pick" and hand and
                 (n + 1 == len(em.steps) or em.steps[n + 1].object != step.object))
        if aside and any(id(step) == id(s) and why.startswith("phase 4") for s, why in em.added):
            for other in state:
                if other != step.zone:
                    assert _free_spot_reference(state, other, spots.get(other, []),
                                                FREE_FACTOR * CLEARANCE, DEFAULT_EXTENT) is None
            hand.clear()


def test_clearing_the_table_learned_and_planned():
    """Section V's other benchmark: clearing the table back into the sink, learned from one
    demonstration and planned from a set table and from a half-cleared one."""
    sink_b, sink_g = (-0.13, 0.0, 0.0), (-0.05, 0.1, 0.0)
    set_table = {"table": Z([O("bowl", "bowl", BOWL_T), O("glass", "glass", GLASS_T)]),
                 "sink": Z([])}
    tm = learn_task_map("clear the table", [
        set_table,
        {"table": Z([O("glass", "glass", GLASS_T)]), "sink": Z([O("bowl", "bowl", sink_b)])},
        {"table": Z([]), "sink": Z([O("bowl", "bowl", sink_b), O("glass", "glass", sink_g)])}])
    assert brief(tm.steps) == [("pick", "bowl", "table"), ("place", "bowl", "sink"),
                               ("pick", "glass", "table"), ("place", "glass", "sink")]
    assert brief(plan(tm, copy.deepcopy(set_table)).steps) == brief(tm.steps)
    half = {"table": Z([O("b", "bowl", (0.0, 0.1, 0.0))]),
            "sink": Z([O("g", "glass", sink_g)])}
    assert brief(plan(tm, half).steps) == [("pick", "b", "table"), ("place", "b", "sink")]
