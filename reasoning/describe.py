""""Describe T": any stored activity read back in plain words (seed 000 Table II, fig. 7).

The words come from the stored structure, not from what was said when it was taught, so a task
saved through the API reads back as well as one taught by dialog. A task is a graph (fig. 3);
it is read back as the blocks the teacher would have dictated:

* a chain of activities: "You said go to the door. Go to the QRIOs. Go to the AIBOs." (the
  readback of fig. 7, verbatim);
* an ``if``: "If you see Kevin, say hi Kevin. Otherwise, say intruder alert."; the branches'
  join (the if's immediate post-dominator, computed with networkx on the reversed graph) is
  read as "Then, ..." -- what the teacher said after "before";
* a ``while``: "While Kevin is not here, drive around the lab. After that, ...";
* ``exit`` / ``fail``: "Exit the task." / "The task has failed.";
* contingencies: "Meanwhile, if you see someone, sound the alert, then resume patrol the lab."

A graph that is not made of such blocks (a back link that is not a while loop) still reads back:
the walk says "go back to ..." at a link to an item already read and stops there.
Conditions are read as the teacher phrased them when the stored ``text`` still parses to the
same assertion, else in the canonical words ("you see P", "P is (not) here").
"""

from __future__ import annotations

import networkx as nx

from kb.structures import (BehaviorNetwork, Condition, InferredTask, Task, TaskGraph, TaskItem,
                           TaskMap, Todolist)
from reasoning.utterance import condition_place_word, parse_condition

_WH = ("what", "where", "when", "who", "whom", "why", "how", "whether", "if", "is", "are", "do",
       "does", "can", "could", "would", "will")


def condition_phrase(cond: Condition, negate: bool = False) -> str:
    """"you see Kevin", "Kevin is not there"; ``negate`` gives the opposite assertion."""
    neg = cond.negated != negate
    said = parse_condition(cond.text) if cond.text else None
    if not negate and said is not None and (said.predicate, said.subject.casefold(),
                                            said.negated, said.zone.casefold()) == (
            cond.predicate, cond.subject.casefold(), cond.negated, cond.zone.casefold()):
        return cond.text
    who = cond.subject
    if cond.predicate == "door_open":
        return f"the {who} is {'closed' if neg else 'open'}"
    if cond.predicate == "in_zone":
        thing = who.casefold()
        if thing in ("anything", "something"):
            return f"the {cond.zone} is empty" if neg else f"there is something on the {cond.zone}"
        plural = thing.endswith("s") and not thing.endswith("ss")
        if plural:
            return (f"there are no {who} in the {cond.zone}" if neg else
                    f"there are {who} in the {cond.zone}")
        return f"the {who} is {'not ' if neg else ''}on the {cond.zone}"
    if cond.predicate == "holding":
        if who.casefold() == "anything":
            return "you are not holding anything" if neg else "you are holding something"
        return f"you are {'not ' if neg else ''}holding the {who}"
    if cond.predicate == "sees":
        return f"you do not see {who}" if neg else f"you see {who}"
    where = condition_place_word(cond) if cond.text else "here"
    if who == "someone":
        return f"nobody is {where}" if neg else f"someone is {where}"
    return f"{who} is not {where}" if neg else f"{who} is {where}"


def _place(location) -> str:
    if isinstance(location, (list, tuple)):
        return "(" + ", ".join(f"{float(v):g}" for v in location) + ")"
    loc = str(location)
    low = loc.casefold()
    if low.startswith(("the ", "a ", "an ")) or "'s " in low or low.endswith("'s"):
        return loc
    return f"the {loc}"


def place_phrase(location) -> str:
    """A grounded place as said back: "the QRIOs", "(3.5, 2)"."""
    return _place(location)


def commands_phrase(commands) -> str:
    """A reading of an utterance (``reasoning.utterance.Utterance`` list) in plain words, for
    asking which of two readings the teacher meant."""
    out = []
    for u in commands:
        if u.kind == "activity":
            times = "" if u.count == 1 else f" {u.count} times"
            out.append(activity_phrase(u.activity or "", u.params) + times)
        elif u.kind == "flow" and u.condition is not None:
            word = {"if": "if", "while": "while", "meanwhile": "whenever"}.get(u.command, "if")
            out.append(f"{word} {condition_phrase(u.condition)}")
        elif u.kind == "flow":
            out.append({"after_that": "after that", "exit": "exit the task",
                        "fail": "the task has failed"}.get(u.command, u.command or ""))
        elif u.kind == "unrecognised":
            out.append(u.text)
        else:
            out.append(u.text or (u.command or ""))
    return ", ".join(p for p in out if p)


def activity_phrase(activity: str, params: dict | None = None) -> str:
    """The command that runs ``activity`` with ``params``: "go to the door", "say hi Kevin"."""
    p = params or {}
    a = activity
    low = a.casefold()
    if low == "go to" and "location" in p:
        return f"go to {_place(p['location'])}"
    if low == "say" and "text" in p:
        return f"say {p['text']}"
    if low == "ask" and "person" in p:
        text = str(p.get("text", "")).strip()
        if not text:
            return f"ask {p['person']}"
        joiner = " " if text.split()[0].casefold() in _WH or text[0] in "'\"" else " to "
        return f"ask {p['person']}{joiner}{text}"
    if low == "follow" and "person" in p:
        return f"follow {p['person']}"
    if p:
        values = " ".join(str(v) for v in p.values() if not isinstance(v, (dict, list)))
        return f"{a} {values}".strip()
    return a


def item_phrase(item: TaskItem) -> str:
    """One task item as a command: "while Kevin is not here", "say hi Kevin"."""
    if item.kind == "activity":
        return activity_phrase(item.activity or "", item.params)
    if item.kind in ("if", "while") and item.condition is not None:
        return f"{item.kind} {condition_phrase(item.condition)}"
    if item.kind == "exit":
        return "exit the task"
    if item.kind == "fail":
        return "the task has failed"
    return item.kind


def _sentence(s: str) -> str:
    s = s.strip()
    if not s:
        return s
    s = s[:1].upper() + s[1:]
    return s if s.endswith((".", "?", "!")) else s + "."


_END = "\x00end"


def _join_points(task: Task) -> dict[str, str | None]:
    """Each item's immediate post-dominator (None: the task's end)."""
    g = nx.DiGraph()
    g.add_node(_END)
    ids = {it.id for it in task.items}
    for it in task.items:
        g.add_node(it.id)
        links = []
        if it.kind in ("if", "while"):
            links = [it.on_success, it.on_failure]
        elif it.kind == "activity":
            links = [it.on_success] + ([it.on_failure] if it.on_failure else [])
        else:
            links = [None]
        for target in links:
            g.add_edge(it.id, target if target in ids else _END)
    try:
        dom = nx.immediate_dominators(g.reverse(copy=True), _END)
    except nx.NetworkXException:
        return {}
    return {n: (None if d == _END else d) for n, d in dom.items() if n != _END}


class _Reader:
    def __init__(self, task: Task) -> None:
        self.task = task
        self.by_id = {it.id: it for it in task.items}
        self.join = _join_points(task)
        self.seen: set[str] = set()

    def clauses(self, start: str | None, stop: str | None) -> list[str]:
        out: list[str] = []
        node, after_loop = start, False
        while node is not None and node != stop and node in self.by_id:
            it = self.by_id[node]
            if node in self.seen:
                out.append(f"go back to {item_phrase(it)}")
                break
            self.seen.add(node)
            prefix = "after that, " if after_loop else ""
            after_loop = False
            extra = self._extra_conditions(it)
            if it.kind == "activity":
                phrase = item_phrase(it) + extra
                nxt = it.on_success
                if it.on_failure:
                    fail = self.clauses(it.on_failure, self.join.get(node, stop))
                    phrase += ", and if that fails, " + _then(fail or ["nothing"])
                    nxt = self.join.get(node) if self.join.get(node) != stop else None
                out.append(prefix + phrase)
                node = nxt
            elif it.kind in ("exit", "fail"):
                out.append(prefix + item_phrase(it))
                break
            elif it.kind == "if":
                join = self.join.get(node)
                end = join if join is not None else stop
                true = self.clauses(it.on_success, end)
                false = self.clauses(it.on_failure, end) if it.on_failure != end else []
                phrase = prefix + item_phrase(it) + extra + ", " + \
                    _then(true or ["do nothing"])
                if len(false) > 1 and join is None and stop is None and not _ends(true) \
                        and not _ends(false):
                    # each branch runs to the end: say so, or "Otherwise, B, then D" is
                    # heard as D after both branches
                    phrase += ", and the task ends"
                if false:
                    phrase += ". Otherwise, " + _then(false)
                out.append(phrase)
                if join is None or join == stop:
                    break
                rest = self.clauses(join, stop)
                if rest:
                    rest[0] = "then, in either case, " + rest[0]
                out.extend(rest)
                break
            elif it.kind == "while":
                body = self.clauses(it.on_success, node)
                out.append(prefix + item_phrase(it) + extra + ", " +
                           _then(body or ["wait"]))
                node, after_loop = it.on_failure, True
            else:
                break
        return out

    def _extra_conditions(self, it: TaskItem) -> str:
        loops = {(c.predicate, c.subject, c.negated) for c in self._enclosing_conditions(it)}
        parts = [f" as long as {condition_phrase(c)}" for c in it.permanent
                 if (c.predicate, c.subject, c.negated) not in loops]
        parts += [f" provided that {condition_phrase(c)}" for c in it.enabling]
        return "".join(parts)

    def _enclosing_conditions(self, it: TaskItem) -> list[Condition]:
        # conditions of every while item whose body could hold this item: the permanents a
        # taught loop applies; any while condition counts
        return [w.condition for w in self.task.items if w.kind == "while" and w.condition]


def _ends(clauses: list[str]) -> bool:
    return bool(clauses) and clauses[-1].endswith(("exit the task", "the task has failed"))


def _words(name: str) -> str:
    """A class name as words: "PutSomethingSomewhere" -> "put something somewhere"."""
    import re
    return " ".join(w.casefold() for w in re.findall(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+|\d+",
                                                      str(name))) or str(name)


def inferred_phrase(item: TaskItem) -> str:
    """An inferred task's item (seed 003): "put something somewhere: the orange, destination
    the trash" -- its label once, then the object and the filled-in values as words."""
    p = dict(item.params)
    p.pop("class", None)
    head = item.activity or ""
    obj = p.pop("object", None)
    parts = [f"the {_words(obj)}"] if obj else []
    for prop, value in p.items():
        name = _words(prop)
        name = name[4:] if name.startswith("has ") else name
        parts.append(f"{name} the {_words(value)}" if isinstance(value, str) else
                     f"{name} {value}")
    return head + (": " + ", ".join(parts) if parts else "")


def task_sentences(task: Task) -> list[str]:
    """The task's blocks as sentences, without the "You said" lead."""
    reader = _Reader(task)
    first = task.first if task.first is not None else (task.items[0].id if task.items else None)
    out = [_sentence(c) for c in reader.clauses(first, None) if c]
    for c in task.contingencies:
        phrase = (f"meanwhile, if {condition_phrase(c.event)}, "
                  f"{activity_phrase(c.activity, c.params)}, then "
                  f"{'resume ' if c.resume else 'do not resume '}{task.label}")
        out.append(_sentence(phrase))
    return out


def _then(clauses: list[str]) -> str:
    """Clauses of one branch or loop body: "a, then b, after that, c"."""
    out = ""
    for n, c in enumerate(clauses):
        if n == 0:
            out = c
        elif c.startswith("after that, "):
            out += ", " + c
        else:
            out += ", then " + c
    return out


def _you_said(sentences: list[str]) -> str:
    if not sentences:
        return ""
    first = sentences[0]
    return " ".join(["You said " + first[:1].lower() + first[1:]] + sentences[1:])


def describe(structure) -> str:
    """What "Describe T" says about a stored structure of any kind."""
    if isinstance(structure, InferredTask):
        steps = [inferred_phrase(it) for it in structure.items if it.kind == "activity"]
        src = f" from the task graph {structure.graph}" if structure.graph else ""
        if not steps:
            return f"{structure.label} is an inferred task{src} with no steps."
        return (f"{structure.label} is a task inferred{src}: " + "; then ".join(steps) + ".")
    if isinstance(structure, Task):
        sentences = task_sentences(structure)
        if not sentences:
            return f"{structure.label} has nothing in it yet."
        return _you_said(sentences)
    if isinstance(structure, Todolist):
        return describe_todolist(structure, with_tries=True)
    if isinstance(structure, TaskMap):
        steps = [f"{s.primitive} the {s.object} {'from' if s.primitive == 'pick' else 'onto'} "
                 f"the {s.zone}" for s in structure.steps]
        head = f"{structure.label} is a task map learned from a demonstration"
        return head + (": " + ", then ".join(steps) + "." if steps else ", with no steps.")
    if isinstance(structure, BehaviorNetwork):
        order = sorted(structure.nodes, key=lambda n: n.interval[0])
        return (f"{structure.label} is a behavior network of {len(structure.nodes)} behaviors, "
                "learned from a demonstration; in the order they were seen: "
                + ", then ".join(_behavior_words(n.behavior) for n in order) + ".")
    if isinstance(structure, TaskGraph):
        return (f"{structure.name} is a task graph of {len(structure.vertices)} activities "
                f"learned from {getattr(structure, 'demonstrations', 0)} demonstrations.")
    label = getattr(structure, "label", "it")
    return f"{label} is a {getattr(structure, 'kind', 'stored activity')}."


def _behavior_words(behavior: str) -> str:
    """ "PickUp(box)" -> "pick up the box"; "Track(light-green)" -> "track the light-green"."""
    name, _, arg = behavior.partition("(")
    arg = arg.rstrip(")")
    return _words(name) + (f" the {arg}" if arg else "")


def describe_todolist(todo: Todolist, with_tries: bool = True) -> str:
    """"You said give the QRIO tour. Give the AIBO tour." (fig. 12) and how often each is tried."""
    items = [_sentence(activity_phrase(i.activity, i.params)) for i in todo.items]
    if not items:
        return f"{todo.label} has nothing in it yet."
    text = _you_said(items)
    if with_tries:
        n = todo.max_num_tries
        text += f" I attempt each item at most {'once' if n == 1 else f'{n} times'}."
    return text


def describe_behavior(label: str) -> str:
    return f"{label[:1].upper()}{label[1:]} is one of my behaviors: I knew it before anyone taught me anything."


def describe_label(kb, label: str) -> str:
    """Describe the activity ``kb`` stores under ``label`` (or a primitive behavior).

    Raises :class:`ontology.errors.NotFoundError` naming the label when there is neither.
    """
    from ontology.errors import NotFoundError
    from reasoning.repertoire import repertoire
    if kb.exists(label):
        return describe(kb.load(label))
    hit = repertoire(kb).exact(label)
    if hit is not None and hit.kind == "behavior":
        return describe_behavior(hit.label)
    if hit is not None:
        return describe(kb.load(hit.label))
    raise NotFoundError(f"no stored activity or behavior with label {label!r}")
