"""Executing dialog-trained tasks and todolists (seed 000 sections IV-B and IV-C, figs. 2-3).

:class:`TaskActivity` walks a :class:`~kb.structures.Task`'s item graph, one running child at
a time; :class:`TodolistActivity` runs a :class:`~kb.structures.Todolist` round robin. Both
are registered as the executors of kinds ``task`` and ``todolist``.

What the paper fixes:

* enabling preconditions are checked once, before the item's activity starts; permanent
  ones on every tick while it runs, and the activity is halted the tick one turns false;
* ``if``/``while`` nodes evaluate their condition with StateChecker: SUCCESS follows the
  success link (True branch), FAILURE the failure link (False branch / "after that");
* ``exit`` ends the task with SUCCESS, ``fail`` with FAILURE, and a task whose flow runs out
  (a link to nothing) ends with SUCCESS ("exits with a success flag by default");
* contingencies (event k -> (activity a, resume r)) are checked throughout the task and take
  priority over its items: the running item is suspended (not ticked, not reset) while ``a``
  runs; ``a`` runs until it completes or ``k`` is no longer true; then the task resumes the
  suspended item if ``r``, else it ends;
* a todolist attempts its items in a loop until each has succeeded or failed
  ``max_num_tries`` times.

Where the paper is silent (``docs/executor.md`` has the full list):

* contingencies are edge-triggered: one fires when its event *becomes* true, and cannot fire
  again until the event has been false on some tick -- except that an event about "someone"
  also fires when a person comes into view who was not in view on the previous tick (each
  newcomer is a new event). Only one contingency runs at a time;
  the first listed wins on a tie; a contingency event checked while another runs only updates
  its edge state;
* a failed precondition inside a loop exits the loop: the item's flow goes to the ``while``
  node whose condition is that precondition (which then takes its False branch); otherwise to
  the item's failure link; otherwise the task fails;
* an activity that fails with no failure link fails the task (so the failure reaches a
  todolist, which retries it);
* a label unknown at run time, or parameters its activity rejects, make that item fail (an
  ``error`` event says why); it is not an exception;
* ``resume=False``: the task ends when the contingency activity ends -- FAILURE if it
  failed, else SUCCESS;
* a todolist succeeds when every item succeeded, and fails as soon as no item is left to try
  and at least one has used up its tries (the remaining items have all been attempted).
"""

from __future__ import annotations

from kb.structures import Condition, Task, TaskItem, Todolist
from ontology.errors import TaskKBError
from sim.activity import Activity, Command, Sensors
from sim.behaviors import StateChecker
from sim.executors import Resolver, register
from sim.perception import describe, holds, witnesses
from sim.status import Status

#: control nodes (if/while/exit/fail) processed in one tick at most; a loop with no activity
#: in it yields after this many so it cannot hang the simulation
MAX_CONTROL_STEPS = 50


def _same(a: Condition, b: Condition) -> bool:
    return (a.predicate, a.subject.casefold(), a.negated, a.zone.casefold()) == (
        b.predicate, b.subject.casefold(), b.negated, b.zone.casefold())


class TaskActivity(Activity):
    """Runs a :class:`Task` (see the module docstring for the semantics)."""

    name = "task"

    def __init__(self, task: Task, params: dict, resolve: Resolver) -> None:
        super().__init__(task.label)
        self.task = task
        self.params = params
        self.resolve = resolve
        self._items = {it.id: it for it in task.items}

    def initialise(self) -> None:
        self.current: str | None = self.task.first or (self.task.items[0].id
                                                       if self.task.items else None)
        self.child: Activity | None = None
        self.child_item: TaskItem | None = None
        self.started = False
        self.edge: list[frozenset] = [frozenset()] * len(self.task.contingencies)
        self.interrupt: Activity | None = None
        self.interrupt_index: int | None = None
        self.result: Status | None = None

    # ------------------------------------------------------------------ helpers
    def _end(self, command: Command, status: Status, **extra) -> Status:
        command.emit("task_end", label=self.label, kind=self.task.kind, status=status.word,
                     **extra)
        return status

    def _start_child(self, item: TaskItem, command: Command) -> Activity | None:
        try:
            return self.resolve(item.activity, item.params)
        except TaskKBError as exc:  # unknown label, bad params: the item fails
            command.emit("error", label=self.label, item=item.id, activity=item.activity,
                         detail=str(exc))
            return None

    def _after_precondition(self, item: TaskItem, failed: Condition) -> str | None | Status:
        for other in self.task.items:
            if other.kind == "while" and other.condition is not None and \
                    _same(other.condition, failed):
                return other.id
        if item.on_failure is not None:
            return item.on_failure
        return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        for a in (self.child, self.interrupt):
            if a is not None:
                a.halt()
        self.child = self.interrupt = None

    # ------------------------------------------------------------------ contingencies
    def _contingencies(self, sensors: Sensors, command: Command) -> Status | None:
        """Fire, run and finish contingencies; a status when the task must end, or RUNNING
        when an interrupt used this tick, or None when the items may run."""
        fire = None
        for i, cont in enumerate(self.task.contingencies):
            value = witnesses(cont.event, sensors)
            if value - self.edge[i] and self.interrupt is None and fire is None:
                fire = i
            self.edge[i] = value
        if fire is not None:
            cont = self.task.contingencies[fire]
            command.emit("interrupt", label=self.label, condition=describe(cont.event),
                         activity=cont.activity, suspended=self.child_item.id
                         if self.child_item else None)
            try:
                self.interrupt = self.resolve(cont.activity, cont.params)
                self.interrupt_index = fire
            except TaskKBError as exc:  # unknown label, bad params: the item fails
                command.emit("error", label=self.label, activity=cont.activity,
                             detail=str(exc))
                return None
        if self.interrupt is None:
            return None
        cont = self.task.contingencies[self.interrupt_index]
        if not holds(cont.event, sensors):
            self.interrupt.halt()
            status = Status.SUCCESS  # the event is over: the contingency is done
        else:
            status, command = self.interrupt(sensors, command)
            if status == Status.RUNNING:
                return Status.RUNNING
        self.interrupt = None
        if cont.resume:
            command.emit("resume", label=self.label, activity=cont.activity,
                         item=self.child_item.id if self.child_item else None)
            return Status.RUNNING
        return self._end(command, Status.FAILURE if status == Status.FAILURE else
                         Status.SUCCESS, reason=f"contingency {cont.activity!r} without resume")

    # ------------------------------------------------------------------ the tick
    def update(self, sensors: Sensors, command: Command) -> Status:
        if not self.started:
            self.started = True
            command.emit("task_start", label=self.label, kind=self.task.kind)
        interrupted = self._contingencies(sensors, command)
        if interrupted is not None:
            return interrupted
        for _ in range(MAX_CONTROL_STEPS):
            if self.child is not None:
                item = self.child_item
                failed = next((c for c in item.permanent if not holds(c, sensors)), None)
                if failed is not None:
                    self.child.halt()
                    self.child = None
                    command.emit("precondition", label=self.label, item=item.id,
                                 condition=describe(failed), kind="permanent")
                    nxt = self._after_precondition(item, failed)
                    if isinstance(nxt, Status):
                        return self._end(command, nxt)
                    self.current = nxt
                    continue
                status, command = self.child(sensors, command)
                if status == Status.RUNNING:
                    return Status.RUNNING
                self.child, self.child_item = None, None
                if status == Status.SUCCESS:
                    self.current = item.on_success
                elif item.on_failure is not None:
                    self.current = item.on_failure
                else:
                    return self._end(command, Status.FAILURE, item=item.id)
                return Status.RUNNING  # the next item starts on the next tick
            if self.current is None:
                return self._end(command, Status.SUCCESS)
            item = self._items[self.current]
            failed = next((c for c in item.enabling if not holds(c, sensors)), None)
            if failed is not None:
                command.emit("precondition", label=self.label, item=item.id,
                             condition=describe(failed), kind="enabling")
                nxt = self._after_precondition(item, failed)
                if isinstance(nxt, Status):
                    return self._end(command, nxt)
                self.current = nxt
                continue
            if item.kind == "exit":
                return self._end(command, Status.SUCCESS)
            if item.kind == "fail":
                return self._end(command, Status.FAILURE)
            if item.kind in ("if", "while"):
                check = StateChecker(condition=item.condition)
                status, command = check(sensors, command)
                self.current = item.on_success if status == Status.SUCCESS else item.on_failure
                continue
            child = self._start_child(item, command)
            if child is None:
                if item.on_failure is not None:
                    self.current = item.on_failure
                    continue
                return self._end(command, Status.FAILURE, item=item.id)
            self.child, self.child_item = child, item
        return Status.RUNNING


class TodolistActivity(Activity):
    """Runs a :class:`Todolist`: round robin until each item succeeded or ran out of tries."""

    name = "todolist"

    def __init__(self, todolist: Todolist, params: dict, resolve: Resolver) -> None:
        super().__init__(todolist.label)
        self.todolist = todolist
        self.resolve = resolve

    def initialise(self) -> None:
        n = len(self.todolist.items)
        self.tries = [0] * n
        self.done = [False] * n
        self.next = 0
        self.child: Activity | None = None
        self.child_index: int | None = None
        self.started = False

    def terminate(self, new_status: Status) -> None:
        if self.child is not None:
            self.child.halt()
        self.child = None

    def _pick(self) -> int | None:
        n = len(self.todolist.items)
        for k in range(n):
            i = (self.next + k) % n
            if not self.done[i] and self.tries[i] < self.todolist.max_num_tries:
                return i
        return None

    def update(self, sensors: Sensors, command: Command) -> Status:
        if not self.started:
            self.started = True
            command.emit("task_start", label=self.label, kind="todolist")
        if self.child is None:
            i = self._pick()
            if i is None:
                ok = all(self.done)
                failed = [self.todolist.items[k].activity for k, d in enumerate(self.done)
                          if not d]
                command.emit("task_end", label=self.label, kind="todolist",
                             status="success" if ok else "fail",
                             **({} if ok else {"failed": failed}))
                return Status.SUCCESS if ok else Status.FAILURE
            item = self.todolist.items[i]
            self.tries[i] += 1
            if self.tries[i] > 1:
                command.emit("retry", label=self.label, activity=item.activity,
                             attempt=self.tries[i])
            try:
                self.child, self.child_index = self.resolve(item.activity, item.params), i
            except TaskKBError as exc:  # unknown label, bad params: the item fails
                command.emit("error", label=self.label, activity=item.activity,
                             detail=str(exc))
                self.next = i + 1
                return Status.RUNNING
        status, command = self.child(sensors, command)
        if status == Status.RUNNING:
            return Status.RUNNING
        i = self.child_index
        self.done[i] = status == Status.SUCCESS
        self.child, self.child_index = None, None
        self.next = i + 1
        return Status.RUNNING


register("task", TaskActivity)
register("todolist", TodolistActivity)
