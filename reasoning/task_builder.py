"""The Task-building behavior's construction state (seed 000 section V-A, fig. 4, Table I).

A task under construction is the list of task items made so far plus *where the next item
goes*: a set of dangling links (``(item id, "on_success" | "on_failure")``) that the next item
appended closes, and a stack of open ``if`` and ``while`` blocks. Table I's flow commands only
move these:

* ``If <condition>`` appends an ``if`` item; what follows goes on its True branch
  (``on_success``).
* ``Otherwise`` parks the True branch's dangling ends and continues on the False branch
  (``on_failure``) of the innermost ``if`` still on its True branch.
* ``before`` joins both branches of the innermost ``if``: the next item is linked from the
  ends of both (fig. 3b). An ``if`` closed without ``Otherwise`` has its False branch skip
  straight to that item; it is *unspecified* and the verification dialog asks about it.
* ``While <condition>`` appends a ``while`` item; what follows goes on its True branch and gets
  the condition as a permanent precondition, for every while it is inside (fig. 3c: "applying
  the while-condition as a permanent precondition on all task items inside the loop").
* ``After that`` links the loop body's ends back to the ``while`` item and continues on its
  False branch.
* ``Meanwhile if <condition>`` + an activity is a contingency on the task (not a node).
* ``Exit task`` / ``The task has failed`` append ``exit`` / ``fail`` items, which end a branch.

Readings chosen where the paper is silent (see ``docs/dialog.md``):

* Blocks still open when training ends are closed as if "before"/"After that" were said
  last: an open ``if``'s branches end the task, an open ``while`` loops until its condition
  fails and then ends the task (fig. 7 ends inside its while loop).
* A flow command that closes a block reaches past inner open blocks, closing them first:
  "If A ... If B ... Otherwise" is B's otherwise, and a second "Otherwise" closes B and is A's
  (the usual dangling-else reading). "Otherwise" with no ``if`` on its True branch, "before"
  with no open ``if`` and "After that" with no open ``while`` are refused with a
  :class:`FlowError` and change nothing.
* Item ids are "1", "2", ... in the order the items were said; an activity item's
  ``on_failure`` stays empty (the executor's default for a failed activity applies).
* Items after an ``exit``/``fail`` on the same branch are unreachable; they are kept (what was
  said is stored) and the readback shows they are never reached by not reading them.
"""

from __future__ import annotations

import copy
import pickle
from dataclasses import dataclass, field

from kb.structures import Condition, Contingency, Task, TaskItem, Todolist, TodoItem
from ontology.errors import ValidationError


def clone(obj):
    """A deep copy of plain data (dataclasses, lists, dicts) by a pickle round trip: the same
    copy as :func:`copy.deepcopy` (shared references stay shared), done in C, about four times
    faster on a builder -- the dialog copies one on every utterance."""
    return pickle.loads(pickle.dumps(obj, pickle.HIGHEST_PROTOCOL))


class FlowError(ValidationError):
    """A flow command that does not fit where the task under construction stands."""


Link = tuple[str, str]  # (item id, "on_success" | "on_failure")


@dataclass
class _Block:
    kind: str  # "if" | "while"
    item: str
    condition: Condition
    branch: str = "true"  # for an if: "true" or "false"
    true_ends: list[Link] = field(default_factory=list)


class TaskBuilder:
    """Builds a :class:`kb.structures.Task` one flow command or activity at a time."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.items: list[TaskItem] = []
        self._by_id: dict[str, TaskItem] = {}
        self.first: str | None = None
        self.contingencies: list[Contingency] = []
        self.pending: list[Link] = []
        self.blocks: list[_Block] = []
        #: ids of if items closed without an "Otherwise" (asked about in verification)
        self.unspecified: list[str] = []
        self._next = 1
        #: the builder as it was before the last thing taught ("No, I meant ..." goes back)
        self._undo: TaskBuilder | None = None

    # ------------------------------------------------------------------ appending
    def _new_id(self) -> str:
        n = self._next
        self._next += 1
        return str(n)

    def _item(self, item_id: str) -> TaskItem:
        return self._by_id[item_id]

    def _permanent(self) -> list[Condition]:
        return [copy.deepcopy(b.condition) for b in self.blocks if b.kind == "while"]

    def _keep_undo(self) -> None:
        self._undo = None
        self._undo = pickle.dumps(self, pickle.HIGHEST_PROTOCOL)

    def undo_last(self) -> bool:
        """Go back to before the last item or contingency; False when there is none."""
        if self._undo is None:
            return False
        self.__dict__.update(pickle.loads(self._undo).__dict__)
        self._undo = None
        return True

    def _append(self, item: TaskItem, ends: list[Link]) -> TaskItem:
        self._keep_undo()
        item.permanent = self._permanent() + item.permanent
        if self.first is None:
            self.first = item.id
        for src, link in self.pending:
            setattr(self._item(src), link, item.id)
        self.items.append(item)
        self._by_id[item.id] = item
        self.pending = ends
        return item

    def add_activity(self, activity: str, params: dict | None = None, text: str = "") -> TaskItem:
        """Append a task item running ``activity`` (any kind, by label) with ``params``."""
        item = TaskItem(self._new_id(), "activity", activity=activity, params=dict(params or {}),
                        text=text)
        return self._append(item, [(item.id, "on_success")])

    def add_if(self, condition: Condition, text: str = "") -> TaskItem:
        item = TaskItem(self._new_id(), "if", condition=condition, text=text)
        self._append(item, [(item.id, "on_success")])
        self.blocks.append(_Block("if", item.id, condition))
        return item

    def add_while(self, condition: Condition, text: str = "") -> TaskItem:
        item = TaskItem(self._new_id(), "while", condition=condition, text=text)
        self._append(item, [(item.id, "on_success")])
        self.blocks.append(_Block("while", item.id, condition))
        return item

    def add_exit(self, text: str = "") -> TaskItem:
        return self._append(TaskItem(self._new_id(), "exit", text=text), [])

    def add_fail(self, text: str = "") -> TaskItem:
        return self._append(TaskItem(self._new_id(), "fail", text=text), [])

    def add_contingency(self, event: Condition, activity: str, params: dict | None = None,
                        resume: bool = True) -> Contingency:
        """"Meanwhile if <event>, <activity>" (section IV-B: event k -> (a, r))."""
        c = Contingency(event, activity, dict(params or {}), resume)
        self._keep_undo()
        self.contingencies.append(c)
        return c

    # ------------------------------------------------------------------ flow commands
    def _find(self, want) -> int:
        for n in range(len(self.blocks) - 1, -1, -1):
            if want(self.blocks[n]):
                return n
        return -1

    def _close_top(self) -> None:
        b = self.blocks.pop()
        if b.kind == "if":
            if b.branch == "true":
                self.pending = self.pending + [(b.item, "on_failure")]
                self.unspecified.append(b.item)
            else:
                self.pending = b.true_ends + self.pending
        else:
            for src, link in self.pending:
                setattr(self._item(src), link, b.item)
            self.pending = [(b.item, "on_failure")]

    def otherwise(self) -> None:
        n = self._find(lambda b: b.kind == "if" and b.branch == "true")
        if n < 0:
            raise FlowError("there is no if to add an otherwise to" if not any(
                b.kind == "if" for b in self.blocks) else
                "the if already has its otherwise; say before to end it first")
        while len(self.blocks) > n + 1:
            self._close_top()
        b = self.blocks[n]
        b.true_ends, b.branch = self.pending, "false"
        self.pending = [(b.item, "on_failure")]

    def before(self, strict: bool = True) -> None:
        """Join the innermost if's branches (Table I); with no open if, plain sequencing
        unless ``strict``."""
        n = self._find(lambda b: b.kind == "if")
        if n < 0 and not strict:
            return
        if n < 0:
            raise FlowError("there is no open if for before to end")
        while len(self.blocks) > n:
            self._close_top()

    def after_that(self, strict: bool = True) -> None:
        """End the innermost while loop (Table I); with no open loop, plain sequencing unless
        ``strict``."""
        n = self._find(lambda b: b.kind == "while")
        if n < 0 and not strict:
            return
        if n < 0:
            raise FlowError("there is no open while loop for after that to end")
        while len(self.blocks) > n:
            self._close_top()

    # ------------------------------------------------------------------ reading
    @property
    def empty(self) -> bool:
        return not self.items and not self.contingencies

    def last_items(self, n: int = 2) -> list[TaskItem]:
        return self.items[-n:]

    def finish(self) -> list[str]:
        """Close every open block (training has ended); the ids of unspecified ifs."""
        while self.blocks:
            self._close_top()
        self.pending = []
        return list(self.unspecified)

    def build(self) -> Task:
        """The task as it would be stored now (open blocks closed), without changing ``self``."""
        undo, self._undo = self._undo, None
        twin = clone(self)
        self._undo = undo
        twin.finish()
        return Task(twin.label, twin.items, twin.first, twin.contingencies)

    def restart(self) -> None:
        """Forget everything taught (verification answered "No")."""
        self.__init__(self.label)

    # ------------------------------------------------------------------ otherwise answers
    def fill_otherwise(self, if_id: str, make) -> None:
        """Put items on the False branch of the finished ``if`` ``if_id``.

        ``make(builder)`` appends them as usual; their ends rejoin where the False branch
        used to lead (the item after the if, the enclosing loop, or the task's end).
        """
        if self.blocks:
            raise FlowError("finish the task before filling in otherwise cases")
        it = self._item(if_id)
        target = it.on_failure
        saved_blocks = self.blocks
        # items on the False branch sit inside the same loops as the if itself
        self.blocks = [_Block("while", "", c) for c in it.permanent]
        self.pending = [(if_id, "on_failure")]
        it.on_failure = None
        make(self)
        for src, link in self.pending:
            setattr(self._item(src), link, target)
        self.pending = []
        self.blocks = saved_blocks
        if if_id in self.unspecified:
            self.unspecified.remove(if_id)

    def if_item(self, if_id: str) -> TaskItem:
        return self._item(if_id)


class TodolistBuilder:
    """Builds a :class:`kb.structures.Todolist` (section V-B): items in the order said."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.items: list[TodoItem] = []
        self.max_num_tries = 1

    @property
    def empty(self) -> bool:
        return not self.items

    def add_activity(self, activity: str, params: dict | None = None, text: str = "") -> TodoItem:
        item = TodoItem(activity, dict(params or {}))
        self.items.append(item)
        return item

    def undo_last(self) -> bool:
        if not self.items:
            return False
        self.items.pop()
        return True

    def last_items(self, n: int = 2) -> list[TodoItem]:
        return self.items[-n:]

    def build(self) -> Todolist:
        return Todolist(self.label, copy.deepcopy(self.items), self.max_num_tries)

    def restart(self) -> None:
        self.__init__(self.label)
