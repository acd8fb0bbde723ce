"""The teaching dialog: one session's modes, questions and replies (seed 000 sections V-VII).

A :class:`Session` hears one utterance at a time and answers with the robot's replies; it
keeps the trainings in progress as a stack (training "on the fly" nests to any depth), the
question it is waiting on, where the teacher stands and what it said last. It never writes:
each :class:`Turn` lists the structures to store (``saves``) and the labels to forget
(``deletes``), and the caller applies them to the KB (``service/`` does), so this module stays
pure -- it only reads the KB (the repertoire, stored activities to describe).

The state machine (``docs/dialog.md`` draws it):

* **execution mode** (no training open): a known activity is acknowledged ("Ok, I will patrol
  the lab.") and returned as ``Turn.run``; "When I say T" / "Let me show you what to do when I
  say T" / "Let's make a to-do list called L" open a training; "Describe T" and "What did you
  say?" work; anything else: "I did not understand. Could you please repeat that?" (Table II).
* **training a task** (fig. 4): special command, else flow command (Table I, via
  :class:`reasoning.task_builder.TaskBuilder`), else activity from the repertoire, else the
  offer to teach the words as a new task "on the fly". Questions the robot asks -- "Did you
  want to teach me X?", "When I'm finished with that shall I resume T?", "Is this correct?",
  "What shall I do if <not condition>?", "How many times shall I attempt each item before
  giving up?" -- wait for their answer in the same frame.
* **ending**: "Thank you" stores the task as is; "Is that understood?" reads it back; "Yes"
  asks every unspecified otherwise case in item order, "No" restarts the training.

Readings chosen where the paper is silent:

* The robot answers every utterance; a plain acknowledgement is the reply "Ok." (section V:
  "responds with an affirmative 'ok' after every user utterance"; the transcripts omit it).
  Replies that say more carry their own "Ok" where the transcripts print one.
* What is being trained is stored after every utterance that changed it (``saves``), so a
  task is runnable at once even when the teacher never says "Thank you" (the transcripts of
  figs. 7 and 13 end without it, and fig. 9 runs fig. 7's task). "No" to the readback puts
  back what the label held before this training (or forgets it).
* An utterance is all or nothing: when any of its commands is refused ("Otherwise" with no
  open if, a condition the robot cannot check, "say" with nothing to say) the robot says why
  and the session is exactly as before.
* An unrecognised utterance close to a stored activity's label (similarity >= 0.8) first
  gets "I don't understand. Did you mean L?"; "No" then offers to teach the words.
* A new task taught on the fly is trained in the mode of the training it interrupts; once
  it ends, it becomes the interrupted training's next item (or the contingency's activity, or
  the answer to an otherwise question), and the robot says "Thank you. Let's continue training
  T." Starting another training by its keyphrase while one is open is refused.
* A question that is not answered ("Is this correct?" followed by more teaching) is dropped
  and the utterance is handled as usual; the resume and tries questions insist on an answer.
* A to-do list ended by "Thank you" attempts each item once (max_num_tries 1).
* An ambiguous utterance is asked about ("I am not sure what you meant: A; or B?"); "the
  first" / "the second" or "I meant X" answers it. A correction said to an offer stands in for
  the words offered. An offer the teacher talks past is dropped, even when what they said is
  refused. A slip of a keyphrase ("thnak you") is asked about before it is offered as new.
* A step said where no run reaches it (after "if C, stop" on the True branch) is refused with
  how to go on ("Say otherwise ..., or before ..."), not stored.
* The same answer or closer twice in a row in one utterance counts once ("Thanks, that's all").
"""

from __future__ import annotations

import math
import pickle
import re
from dataclasses import dataclass, field
from typing import Any

from kb.provenance import DEFAULT_AGENT
from kb.structures import Condition, Structure, Todolist, normalize_label
from ontology.errors import NotFoundError, ValidationError
from reasoning import describe as desc
from reasoning.task_builder import FlowError, TaskBuilder, TodolistBuilder
from reasoning.grammar import HELP
from reasoning.utterance import (MAX_COUNT, Utterance, ground_label, interpret, is_nothing,
                                 nearest_label, parse_number, task_label, tidy)

#: longest utterance a session accepts (characters)
MAX_UTTERANCE = 1000
#: longest name a training accepts (the store's limit on labels)
MAX_LABEL = 200
#: how close an unrecognised utterance must be to a label for "Did you mean ...?"
DID_YOU_MEAN = 0.8

OK = "Ok."
BEGIN = "Ok, let's begin."
TASK_DONE = "Task training is complete. Thank you."
TODO_DONE = "To-do list training is complete. Thank you."
TRIES_Q = "How many times shall I attempt each item before giving up?"
NOT_UNDERSTOOD = "I did not understand. Could you please repeat that?"
NOT_TRAINING = "We are not training anything right now."
HOW_MANY = "How many times exactly? Please say one number, like say hello 3 times."
WHERE_ARE_YOU = ("I do not know where you are standing yet. Show me where you are (click the "
                 "map in the console, or type @ and the place in the terminal), or say go to "
                 "and the place.")


#: what a teacher may put before a label to say what it is ("describe the task T")
_KIND_WORDS = re.compile(r"^(?:the |my |your )?(?:task map|behavior network|task|to-?do ?list|"
                         r"list|activity)\s+(?:called |named )?", re.I)
#: the kinds of stored activity, as the robot names them
KIND_NAMES = {"task": "task", "todolist": "to-do list", "taskmap": "task map",
              "network": "behavior network", "inferred": "inferred task", "graph": "task graph"}

#: answers to "I am not sure what you meant: A; or B?" -> which reading
_WHICH = {f"{pre}{word}{post}": n for n, words in enumerate((("first", "former"),
                                                             ("second", "latter")))
          for word in words for pre in ("", "the ") for post in ("", " one", " one please",
                                                                 " please")}

#: a "yes" that thanks ("ok, thanks"): when nothing was asked, it ends the training
_THANKS = re.compile(r"\b(?:thanks|thank you)\b", re.I)


def _times(n: int) -> str:
    return {1: "once", 2: "twice"}.get(n, f"{n} times")


def help_text(mode: str = "training") -> str:
    """What "help" says: the phrases of the grammar, by kind (``reasoning.grammar.HELP``)."""
    parts = [f"{kind.capitalize()}: " + "; ".join(f"'{p}'" for p in phrases)
             for kind, phrases in HELP]
    lead = ("You can say, while teaching:" if mode == "training" else
            "You can ask me to do anything I know, or teach me something new. You can say:")
    return lead + " " + ". ".join(parts) + "."


def closest_phrase(words: str) -> str | None:
    """The known phrase (of ``help``) nearest to ``words``, when one is reasonably close."""
    import difflib
    phrases = [p for _, ps in HELP for p in ps]
    low = {p.casefold(): p for p in phrases}
    hit = difflib.get_close_matches(tidy(words).casefold(), list(low), n=1, cutoff=0.75)
    return low[hit[0]] if hit else None


#: the flow and special commands a typed slip of which is asked about in training ("Did you
#: mean thank you?") before the words are offered as a new task: fixed phrases, nothing taught
#: by them depends on free words
COMMAND_PHRASES = ("thank you", "is that understood", "otherwise", "after that", "before",
                   "exit the task", "the task has failed", "where was I", "what did you say",
                   "come here", "help", "meanwhile")


def closest_command(words: str) -> str | None:
    """The command of :data:`COMMAND_PHRASES` that ``words`` are a slip of, if any."""
    import difflib
    low = tidy(words).casefold()
    hit = difflib.get_close_matches(low, [p.casefold() for p in COMMAND_PHRASES], n=1,
                                    cutoff=0.8)
    return next(p for p in COMMAND_PHRASES if p.casefold() == hit[0]) if hit else None


@dataclass
class Turn:
    """What one utterance produced: the robot's replies and the effects for the caller."""

    replies: list[str]
    mode: str  # "training" | "execution"
    training: str | None
    saves: list[Structure] = field(default_factory=list)
    deletes: list[str] = field(default_factory=list)
    #: in execution mode, the activity the teacher asked for: {"activity", "params"}
    run: dict | None = None
    #: normalised labels of the saves that replace this training's own draft: no earlier
    #: version to keep (a task has one version per time it was taught, not per sentence)
    drafts: frozenset[str] = frozenset()


def apply_turn(kb, turn: Turn) -> None:
    """Store what a turn taught and forget what it undid (what every caller of
    :meth:`Session.hear` does with its effects)."""
    for structure in turn.saves:
        kb.save(structure, archive=normalize_label(structure.label) not in turn.drafts)
    for label in turn.deletes:
        if kb.exists(label):
            kb.delete(label, archive=normalize_label(label) not in turn.drafts)


def runnable(run: dict) -> tuple[Any, dict | None]:
    """What :attr:`Turn.run` asks the robot to do, as :func:`sim.runner.run` takes it:
    ``(activity, params)``.

    A count ("say hello 3 times", ``run["count"]`` = 3) repeats the activity that many times
    in a row, as the same words do in training (``docs/dialog.md``, ``counted``): the activity
    is an unsaved task of N items, built as training builds it.
    """
    count = int(run.get("count", 1))
    if count <= 1:
        return run["activity"], run["params"]
    builder = TaskBuilder(f"{desc.activity_phrase(run['activity'], run['params'])} "
                          f"{_times(count)}")
    for _ in range(count):
        builder.add_activity(run["activity"], run["params"])
    return builder.build(), None


class _Refuse(Exception):
    """An utterance the robot cannot act on: its message is the reply, nothing changes."""


class _Offer(Exception):
    """Words the robot does not know, in training: nothing of the utterance is applied; the
    robot offers to teach them (or asks whether a close label was meant) and keeps the
    commands said before and after them, to apply if the teacher accepts."""

    def __init__(self, reply: str, offer: dict) -> None:
        super().__init__(reply)
        self.offer = offer


@dataclass
class _Frame:
    """One training in progress."""

    builder: Any  # TaskBuilder | TodolistBuilder
    observe: bool = False
    said: str = ""  # the words the training was named with
    state: str = "build"  # build | confirm | otherwise | tries | contingency | resume
    event: Condition | None = None  # "Meanwhile if <event>" waiting for its activity
    reaction: tuple[str, dict] | None = None  # contingency activity waiting for "resume?"
    questions: list[str] = field(default_factory=list)  # unspecified if ids still to ask
    prior: Structure | None = None
    saved: bool = False
    #: commands said after the words this training was offered for, in the same utterance:
    #: applied to the training below once this one ends
    then: list = field(default_factory=list)

    @property
    def label(self) -> str:
        return self.builder.label

    @property
    def kind(self) -> str:
        return "todolist" if isinstance(self.builder, TodolistBuilder) else "task"


class Session:
    """One teaching dialog over ``kb`` (read only), with the semantic map ``locations``
    ({label: [x, y]}) used to ground "come here" and the places of "go to"."""

    def __init__(self, kb, locations: dict | None = None) -> None:
        self.kb = kb
        self.locations = dict(locations) if locations else None
        self.stack: list[_Frame] = []
        #: {"kind": "teach"|"mean"|"phrase"|"replace", "words", "match" | "phrase" | "opener"}
        self.offer: dict | None = None
        self.teacher_at: str | None = None
        self.last_said: list[str] = []
        self.known: dict[str, tuple[str, str]] = {}  # drafts: normalised label -> (label, kind)
        self.emitted: dict[str, Structure] = {}
        self._saves: list[Structure] = []
        self._drafts: set[str] = set()  # see Turn.drafts
        self._deletes: list[str] = []
        self._run: dict | None = None
        #: whether the utterance being heard answers the open offer (a refused one that does
        #: not, drops it)
        self._answering = False
        self._heard = ""  # the words of the utterance being heard
        self._rep = None
        self._rep_tbox = None
        self._rep_labels = 0  # the KB's label version the repertoire was built at
        if kb is not None:
            self._repertoire()

    # ------------------------------------------------------------------ public
    @property
    def mode(self) -> str:
        return "training" if self.stack else "execution"

    @property
    def training(self) -> str | None:
        return self.stack[-1].label if self.stack else None

    def hear(self, text: Any, teacher_at: Any = None) -> Turn:
        """Handle one utterance; raises :class:`ValidationError` (naming ``text`` or
        ``teacher_at``) for input that is not an utterance, before changing anything."""
        if not isinstance(text, str):
            raise ValidationError(f"text: expected a string, got {type(text).__name__}")
        if len(text) > MAX_UTTERANCE:
            raise ValidationError(f"text: longer than {MAX_UTTERANCE} characters "
                                  f"({len(text)})")
        if teacher_at is not None:
            # where the teacher stands is a fact, kept even if the words are refused
            self.teacher_at = self._ground_teacher(teacher_at)
        snapshot = self._snapshot()
        self._saves, self._deletes, self._run, self._drafts = [], [], None, set()
        self._answering = False
        try:
            replies = self._utterance(text)
        except _Refuse as why:
            self._restore(snapshot)
            self._saves, self._deletes, self._run, self._drafts = [], [], None, set()
            if not self._answering:
                # the teacher said something else (which the robot refused): the offer is no
                # longer the question, and a "yes" later must not take it up
                self.offer = None
            replies = [str(why)]
        except _Offer as offer:
            self._restore(snapshot)
            self._saves, self._deletes, self._run, self._drafts = [], [], None, set()
            self.offer = offer.offer
            replies = [str(offer)]
        except Exception:
            self._restore(snapshot)
            raise
        if replies and replies != ["\x00repeat"]:
            self.last_said = list(replies)
        elif replies == ["\x00repeat"]:
            replies = list(self.last_said) or ["I have not said anything yet."]
        self._autosave()
        return Turn(replies, self.mode, self.training, list(self._saves), list(self._deletes),
                    self._run, frozenset(self._drafts))

    def move_teacher(self, teacher_at: Any) -> str:
        """The teacher now stands at ``teacher_at`` (a label or [x, y]); the grounded label."""
        self.teacher_at = self._ground_teacher(teacher_at)
        return self.teacher_at

    # ------------------------------------------------------------------ state
    def _snapshot(self) -> tuple:
        """The session's state before an utterance, for :meth:`_restore` when it is refused.

        Pickled, not deep-copied: the bytes are made in C (about four times faster than
        ``copy.deepcopy`` of the same state) and only read back when an utterance is refused,
        which most are not. ``emitted`` (the stored drafts, built afresh each time: never
        changed in place, only replaced) and ``known`` are copied shallowly."""
        deep = {k: getattr(self, k) for k in ("stack", "offer", "last_said")}
        return (pickle.dumps(deep, pickle.HIGHEST_PROTOCOL), self.teacher_at,
                dict(self.known), dict(self.emitted))

    def _restore(self, snap) -> None:
        deep, self.teacher_at, known, emitted = snap
        for k, v in pickle.loads(deep).items():
            setattr(self, k, v)
        self.known, self.emitted = dict(known), dict(emitted)

    def _ground_teacher(self, at: Any) -> str:
        if isinstance(at, str):
            if not at.strip():
                raise ValidationError("teacher_at: must not be empty")
            label = ground_label(at, self.locations)
            if label is None:
                raise ValidationError(f"teacher_at: {at!r} is not a place on the map "
                                      f"({', '.join(sorted(self.locations, key=str.casefold))})")
            return label
        if isinstance(at, (list, tuple)) and len(at) == 2 and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in at):
            if not self.locations:
                raise ValidationError("teacher_at: there is no map to ground [x, y] on; "
                                      "give a place label")
            return nearest_label(at, self.locations)
        raise ValidationError("teacher_at: expected a place label or [x, y], got "
                              f"{at!r:.60}")

    def _autosave(self) -> None:
        for frame in self.stack:
            if frame.builder.empty:
                continue
            self._emit(frame.builder.build(), frame)

    def _emit(self, structure: Structure, frame: _Frame) -> None:
        k = normalize_label(structure.label)
        if self.emitted.get(k) != structure:  # dataclass equality: field by field
            self._saves.append(structure)
            if frame.saved:  # what is stored under the label is this training's own draft
                self._drafts.add(k)
            self.emitted[k] = structure
        self.known[k] = (structure.label, structure.kind)
        frame.saved = True

    # ------------------------------------------------------------------ lexicon
    def _repertoire(self):
        """The repertoire as it was when the session opened (rebuilt if the TBox changes).

        Rebuilding costs ~0.1 ms per stored activity and every save changes the KB, so the
        session keeps the one it has: its own drafts it knows, and an exact label stored by
        someone else since is found in the KB directly (:meth:`exact`). Only "Did you mean"
        suggestions may miss activities stored after the session opened.
        """
        if self._rep is None or self._rep_tbox != self.kb.tbox_version:
            from reasoning.repertoire import repertoire
            self._rep_labels = self.kb.label_version
            self._rep, self._rep_tbox = repertoire(self.kb), self.kb.tbox_version
        return self._rep

    def _added_since(self, text: str) -> bool:
        """Whether a label ``text`` may have been stored since the repertoire was built: no
        when the KB's label log since then is whole and adds no such label (a query of the
        store saved, ~0.2 ms a word), yes when the log is not whole."""
        from reasoning.repertoire import normalize
        self.kb.label_version  # noqa: B018 -- brings the KB's label log up to date
        changes = self.kb.label_changes(self._rep_labels)
        if changes is None:
            return True
        want = normalize(text)
        return any(op == "add" and normalize(label) == want for op, label, _kind in changes)

    def exact(self, text: str):
        from reasoning.repertoire import Match, normalize
        hit = self._repertoire().exact(text)
        if hit is not None:
            return hit
        for label, kind in self.known.values():
            if normalize(label) == normalize(text):
                return Match(label, kind, 1.0)
        if (self.kb is not None and normalize(text) and self._added_since(text)
                and self.kb.exists(text)):
            stored = self.kb.load(text)
            if stored.kind != "graph":
                return Match(stored.label, stored.kind, 1.0)
        return None

    def prefix(self, text: str):
        return self._repertoire().prefix(text)

    def _is_activity(self, words: str) -> bool:
        return self.exact(words) is not None

    def _close_matches(self, words: str) -> list:
        return [m for m in self._repertoire().lookup(words, limit=3, min_score=DID_YOU_MEAN)
                if m.kind != "behavior"]

    # ------------------------------------------------------------------ one utterance
    def _utterance(self, text: str) -> list[str]:
        if not tidy(text):
            raise _Refuse("I did not hear anything.")
        if self.offer is not None and self.offer["kind"] == "which":
            pick = _WHICH.get(tidy(text).casefold().strip(" .!"))
            if pick is not None:  # "the first" / "the second one" to "I am not sure ..."
                self._answering = True
                readings, self.offer = self.offer["readings"], None
                real = [r for r in self._commands(readings[pick]) if r != OK]
                return real or [OK]
        self._heard = text
        it = interpret(text, self, self.locations)
        if it.refusal:
            raise _Refuse(it.refusal)
        if it.ambiguous:
            a, b = (desc.commands_phrase(r) for r in it.ambiguous[:2])
            raise _Offer(f"I am not sure what you meant: {a}; or {b}? Say the first or the "
                         "second, or say it again in other words.",
                         {"kind": "which", "words": tidy(text), "readings": it.ambiguous[:2]})
        replies = self._commands(it.commands)
        if replies == ["\x00repeat"] * len(replies) and replies:
            return ["\x00repeat"]
        replies = [r for r in replies if r != "\x00repeat"]
        real = [r for r in replies if r != OK]
        return real or [OK]

    def _commands(self, commands: list[Utterance]) -> list[str]:
        replies: list[str] = []
        for n, u in enumerate(commands):
            try:
                replies.extend(self._command(u))
            except _Offer as offer:
                offer.offer["before"] = commands[:n]
                offer.offer["after"] = commands[n + 1:]
                raise
        return replies

    def _command(self, u: Utterance) -> list[str]:
        if u.kind == "special" and u.command == "repeat":
            return ["\x00repeat"]
        if u.kind == "special" and u.command == "describe":
            if u.error or not u.label:
                raise _Refuse("What shall I describe? Say describe and a name.")
            return [self._describe(u.label)]
        if u.kind == "special" and u.command == "help":
            return [help_text(self.mode)]
        if self.offer is not None:
            answered = self._answer_offer(u)
            if answered is not None:
                return answered
        frame = self.stack[-1] if self.stack else None
        if frame is not None and frame.state != "build":
            answered = self._answer_question(frame, u)
            if answered is not None:
                return answered
        if frame is None:
            return self._execution(u)
        return self._training(frame, u)

    # ------------------------------------------------------------------ execution mode
    def _execution(self, u: Utterance) -> list[str]:
        if u.kind == "special":
            if u.command in ("teach", "teach_observe", "todolist"):
                return self._open(u)
            if u.command == "thanks" or u.command == "yes" and _THANKS.search(u.text):
                return ["You are welcome."]
            if u.command in ("where", "understood"):
                return [NOT_TRAINING]
            if u.command in ("yes", "no"):
                return ["I have not asked you anything."]
            if u.command == "come_here":
                if self.teacher_at is None:
                    raise _Refuse(WHERE_ARE_YOU)
                self._run = {"activity": "go to", "params": {"location": self.teacher_at}}
                return [f"Ok, I will go to {desc._place(self.teacher_at)}."]
        if u.kind == "flow":
            raise _Refuse(NOT_TRAINING + " Say when I say and a name to teach me a task.")
        if u.kind == "activity":
            if u.error:
                raise _Refuse(f"Sorry, {u.error}.")
            if self._run is not None:
                raise _Refuse("Please ask me for one thing at a time, or teach me a task that "
                              "does them all.")
            if u.count < 1:
                raise _Refuse(HOW_MANY)
            self._run = {"activity": u.activity, "params": dict(u.params)}
            if u.count > 1:
                self._run["count"] = u.count
            times = "" if u.count == 1 else f" {_times(u.count)}"
            return [f"Ok, I will {desc.activity_phrase(u.activity, u.params)}{times}."]
        if u.kind == "special" and u.command == "correct":
            raise _Refuse(NOT_TRAINING + " There is nothing to correct.")
        if u.kind == "special" and u.command == "again":
            raise _Refuse("Please tell me what to do, and I will do it.")
        if u.kind == "empty":
            raise _Refuse("I did not hear anything.")
        raise _Refuse(self._not_understood(u.text))

    def _open(self, u: Utterance, replace_ok: bool = False) -> list[str]:
        if u.error:
            raise _Refuse(f"Sorry, {u.error}: say what you will call it.")
        if self.stack:
            raise _Refuse(f"We are still training {self.stack[-1].label}. Say thank you to "
                          "finish it first.")
        kind = "todolist" if u.command == "todolist" else "task"
        frame = self._new_frame(u.label, kind, observe=u.command == "teach_observe",
                                said=u.label)
        if frame.prior is not None and not replace_ok:
            raise _Offer(self._replace_question(frame.prior), {"kind": "replace", "opener": u})
        self.stack.append(frame)
        return [BEGIN]

    def _replace_question(self, prior: Structure) -> str:
        """"I already know greet, taught by alice. Shall I replace it?" (who taught it is the
        stored provenance; a label taught in this session is this teacher's own)."""
        who = None
        try:
            prov = self.kb.provenance(prior.label)
            who = prov.agent if prov is not None else None
        except Exception:  # noqa: BLE001 - provenance is a courtesy, never a reason to fail
            who = None
        if who == DEFAULT_AGENT:
            who = None  # nobody said who taught it: "taught by local" names no one
        by = f", taught by {who}" if who else ""
        return f"I already know {prior.label}{by}. Shall I replace it?"

    def _new_frame(self, label: str, kind: str, observe: bool, said: str) -> _Frame:
        from reasoning.repertoire import normalize
        if not normalize(label):
            raise _Refuse(f"Sorry, {label!r} is not a name I can learn.")
        if len(label) > MAX_LABEL:
            raise _Refuse(f"Sorry, that name is too long for me (more than {MAX_LABEL} "
                          "characters). Please choose a shorter one.")
        hit = self._repertoire().exact(label)
        if hit is not None and hit.kind == "behavior":
            raise _Refuse(f"{hit.label} is one of my behaviors. Please choose another name.")
        prior = None
        if self.kb is not None and self.kb.exists(label):
            prior = self.kb.load(label)
            if prior.kind != kind:
                what = KIND_NAMES.get(prior.kind, prior.kind)
                article = "an" if what[:1] in "aeiou" else "a"
                raise _Refuse(f"{prior.label} is already {article} {what}. Please choose "
                              "another name.")
        for frame in self.stack:
            if normalize_label(frame.label) == normalize_label(label):
                raise _Refuse(f"We are already training {frame.label}.")
        builder = TodolistBuilder(label) if kind == "todolist" else TaskBuilder(label)
        return _Frame(builder, observe=observe, said=said, prior=prior)

    # ------------------------------------------------------------------ training mode
    def _training(self, frame: _Frame, u: Utterance) -> list[str]:
        if u.kind == "empty":
            raise _Refuse("I did not hear anything.")
        if u.kind == "special":
            return self._training_special(frame, u)
        if u.kind == "flow":
            return self._flow(frame, u)
        if u.kind == "activity":
            if u.error:
                raise _Refuse(f"Sorry, {u.error}.")
            if u.count < 1:
                raise _Refuse(HOW_MANY)
            if u.count > MAX_COUNT:
                raise _Refuse(f"Sorry, I can repeat something at most {MAX_COUNT} times in a "
                              "row. Please teach me a loop instead.")
            out: list[str] = []
            for _ in range(u.count):
                out = self._accept(frame, u.activity, u.params, u.text)
            return out
        if frame.state == "build":
            self._dead_end(frame)  # no helper to teach for a step that would never run
        return self._unrecognised(u.text)

    def _training_special(self, frame: _Frame, u: Utterance) -> list[str]:
        c = u.command
        if c in ("teach", "teach_observe", "todolist"):
            return self._open(u)
        if c == "where":
            return [self._where(frame)]
        if c == "thanks":
            return self._finish(frame)
        if c == "understood":
            if frame.builder.empty:
                raise _Refuse(f"You have not taught me anything for {frame.label} yet.")
            frame.state = "confirm"
            return [f"Yes. {self._readback(frame)} Is this correct?"]
        if c == "yes" and _THANKS.search(u.text):
            return self._finish(frame)  # "ok, thanks" when nothing was asked: a closer
        if c in ("yes", "no"):
            raise _Refuse("I have not asked you anything.")
        if c == "come_here":
            if frame.kind == "todolist":
                raise _Refuse("A to-do list is dictated: tell me the activities to add.")
            if not frame.observe:
                raise _Refuse("I am not following you in this training, so I do not know where "
                              "here is. Say go to and the place.")
            if self.teacher_at is None:
                raise _Refuse(WHERE_ARE_YOU)
            out = self._accept(frame, "go to", {"location": self.teacher_at}, u.text)
            if out == [OK]:
                return [f"Ok, {desc.place_phrase(self.teacher_at)}."]
            return out
        if c == "correct":
            return self._correct(frame, u)
        if c == "again":
            return self._again(frame, u)
        raise _Refuse(NOT_UNDERSTOOD)

    def _again(self, frame: _Frame, u: Utterance) -> list[str]:
        """"Do that again" / "do it twice": the last step taught, once more (or N times)."""
        last = frame.builder.last_items(1)
        kind = getattr(last[0], "kind", "activity") if last else None  # a TodoItem has none
        if frame.state != "build" or kind != "activity":
            raise _Refuse("There is no step I can do again yet. Please say what to do.")
        if u.count < 1:
            raise _Refuse(HOW_MANY)
        if u.count > MAX_COUNT:
            raise _Refuse(f"Sorry, I can repeat something at most {MAX_COUNT} times in a row.")
        out: list[str] = []
        for _ in range(u.count):
            out = self._accept(frame, last[0].activity, dict(last[0].params), u.text)
        return out

    def _correct(self, frame: _Frame, u: Utterance) -> list[str]:
        """"No, I meant X": the last thing taught is replaced by X."""
        if frame.state != "build" or not frame.builder.undo_last():
            raise _Refuse("There is nothing I can correct yet. Please say what to do.")
        out = self._commands(u.inner)
        real = [r for r in out if r != OK]
        return real or [OK]

    def _flow(self, frame: _Frame, u: Utterance) -> list[str]:
        if frame.kind == "todolist":
            raise _Refuse("A to-do list has no if, while or otherwise: tell me its items.")
        if u.error:
            raise _Refuse(u.error)
        b: TaskBuilder = frame.builder
        if u.command in ("if", "while", "exit", "fail"):
            self._dead_end(frame)
        try:
            if u.command == "if":
                b.add_if(u.condition, u.text)
            elif u.command == "while":
                b.add_while(u.condition, u.text)
            elif u.command == "otherwise":
                b.otherwise()
            elif u.command == "before":
                b.before(strict=False)
            elif u.command == "after_that":
                b.after_that(strict=False)
            elif u.command == "exit":
                b.add_exit(u.text)
            elif u.command == "fail":
                b.add_fail(u.text)
            elif u.command == "meanwhile":
                frame.state, frame.event = "contingency", u.condition
        except FlowError as exc:
            raise _Refuse(f"I cannot do that: {exc}.") from None
        return [OK]

    def _accept(self, frame: _Frame, activity: str, params: dict, text: str) -> list[str]:
        """An activity said (or just taught on the fly) where ``frame`` stands."""
        if frame.state == "contingency":
            frame.reaction, frame.state = (activity, dict(params)), "resume"
            return [f"Ok. When I'm finished with that shall I resume {frame.label}?"]
        if frame.state == "otherwise":
            self._fill(frame, lambda b: b.add_activity(activity, params, text))
            return self._next_question(frame)
        self._dead_end(frame)
        frame.builder.add_activity(activity, params, text)
        return [OK]

    def _dead_end(self, frame: _Frame) -> None:
        """Refuse an item no run would reach: the branch it would go on ended ("if you see
        Paul, stop" and then "say goodbye" -- the goodbye would be on the True branch, after
        the stop). Seed 000 keeps such items (nothing in Table I forbids them); a teacher who
        says one almost always meant the other branch or after the if, so the robot says how
        to get there instead of storing a step that never runs."""
        b = frame.builder
        if frame.kind != "task" or not b.items or b.pending:
            return
        if b.blocks:
            top = b.blocks[-1]
            if top.kind == "if" and top.branch == "true":
                how = (f"Say otherwise to teach what I do if "
                       f"{desc.condition_phrase(top.condition, negate=True)}, or before to "
                       "go on after the if.")
            elif top.kind == "if":
                how = "Say before to go on after the if."
            else:
                how = "Say after that to go on after the loop."
            ended = "has failed" if b.items[-1].kind == "fail" else "ends"
            why = f"the task {ended} on this branch before it"
        else:
            how = "Say thank you to finish, or no, I meant ... to change the last step."
            why = "every way through the task ends before it"
        raise _Refuse(f"I would never get to that: {why}. {how}")

    def _unrecognised(self, words: str) -> list[str]:
        close = self._close_matches(words)
        if close:
            raise _Offer(f"I don't understand. Did you mean {close[0].label}?",
                         {"kind": "mean", "words": words, "match": close[0]})
        phrase = closest_command(words)
        if phrase:  # "thnak you", "otherwsie": a typed keyphrase, not a task to teach
            raise _Offer(f"I don't understand. Did you mean {phrase}?",
                         {"kind": "phrase", "words": words, "phrase": phrase})
        raise _Offer(f"I don't understand. Did you want to teach me {words}?",
                     {"kind": "teach", "words": words})

    def _not_understood(self, words: str) -> str:
        """Execution mode (Table II): not understood, with the closest phrase known."""
        close = self._close_matches(words)
        if close:
            return f"I did not understand. Did you mean {close[0].label}? Please say it again."
        phrase = closest_phrase(words)
        if phrase:
            return f"I did not understand. Did you mean something like: {phrase}?"
        return NOT_UNDERSTOOD

    def _where(self, frame: _Frame) -> str:
        last = frame.builder.last_items(2)
        if not last:
            return f"You have not told me anything for {frame.label} yet. What shall I do first?"
        if frame.kind == "todolist":
            phrases = [desc.activity_phrase(i.activity, i.params) for i in last]
        else:
            phrases = [desc.item_phrase(i) for i in last]
        return f"You previously said {', '.join(phrases)}. What shall I do next?"

    def _readback(self, frame: _Frame) -> str:
        s = frame.builder.build()
        if isinstance(s, Todolist):
            return desc.describe_todolist(s, with_tries=False)
        return desc.describe(s)

    def _describe(self, label: str | None) -> str:
        """"Describe T"; a T not known as said but known without a leading "the task" ("the
        to-do list", "the activity") is that one ("describe the task patrol the lab")."""
        bare = _KIND_WORDS.sub("", label or "")
        for name in dict.fromkeys([label or "", bare]):
            for frame in self.stack:
                if normalize_label(frame.label) == normalize_label(name):
                    if frame.builder.empty:
                        return f"You have not taught me anything for {frame.label} yet."
                    return desc.describe(frame.builder.build())
            try:
                return desc.describe_label(self.kb, name)
            except NotFoundError:
                continue
        close = self._close_matches(label or "")
        hint = f" Did you mean {close[0].label}?" if close else ""
        return f"I do not know {label}.{hint}"

    # ------------------------------------------------------------------ questions
    def _answer_offer(self, u: Utterance) -> list[str] | None:
        offer, self.offer = self.offer, None
        self._answering = u.command in ("yes", "no", "correct")
        if offer["kind"] == "which" and u.command in ("yes", "no"):
            self.offer = offer
            raise _Refuse("Please say which: the first or the second.")
        if u.command == "correct":
            # "No, I meant X" to an offer: the words offered were never applied, so X stands in
            # for them (with what was said around them); nothing taught before is undone
            around = offer.get("before", []), offer.get("after", [])
            todo = (around[0] + u.inner + around[1]
                    if offer["kind"] in ("teach", "mean", "phrase") else u.inner)
            return [r for r in self._commands(todo) if r != OK] or [OK]
        if offer["kind"] == "replace":
            if u.command == "yes":
                out = self._open(offer["opener"], replace_ok=True)
                rest = [r for r in self._commands(offer.get("after", [])) if r != OK]
                return out if not rest else [" ".join(out + rest)]
            if u.command == "no":
                return ["Ok, I keep the one I know. Please choose another name."]
            return None
        if offer["kind"] == "phrase":
            if u.command == "yes":
                said = interpret(offer["phrase"], self, self.locations).commands
                todo = offer.get("before", []) + said + offer.get("after", [])
                return [r for r in self._commands(todo) if r != OK] or [OK]
            if u.command == "no":
                self.offer = {**offer, "kind": "teach"}
                return [f"Did you want to teach me {offer['words']}?"]
            return None
        if offer["kind"] == "mean":
            if u.command == "yes":
                before = self._commands(offer.get("before", []))
                m = offer["match"]
                frame = self.stack[-1]
                out = self._accept(frame, m.label, {}, m.label)
                return [r for r in before + out + self._commands(offer.get("after", []))
                        if r != OK] or [OK]
            if u.command == "no":
                self.offer = {**offer, "kind": "teach"}
                return [f"Did you want to teach me {offer['words']}?"]
            return None
        if u.command == "yes":
            self._commands(offer.get("before", []))
            parent = self.stack[-1]
            label = task_label(offer["words"])
            child = self._new_frame(label, "task", observe=parent.observe and
                                    parent.kind == "task", said=offer["words"])
            child.then = list(offer.get("after", []))
            self.stack.append(child)
            return [f"Ok, please begin teaching me {offer['words']}."]
        if u.command == "no":
            return ["Ok. Please say it another way."]
        return None  # something else: the offer is dropped, the utterance handled as usual

    def _pending_question(self, frame: _Frame) -> str:
        st = frame.state
        if st == "resume":
            return (f"When I'm finished with {desc.activity_phrase(*frame.reaction)}, shall I "
                    f"resume {frame.label}?")
        if st == "tries":
            return TRIES_Q
        if st == "otherwise":
            return self._question(frame)
        if st == "contingency":
            return f"What shall I do when {desc.condition_phrase(frame.event)}?"
        return "Is this correct?"

    def _answer_question(self, frame: _Frame, u: Utterance) -> list[str] | None:
        st = frame.state
        if u.kind == "special" and u.command == "where" and st != "confirm":
            return [f"{self._where(frame).rsplit(' What shall I do', 1)[0]} "
                    f"{self._pending_question(frame)}"]
        if st == "resume":
            if u.command in ("yes", "no"):
                activity, params = frame.reaction
                frame.builder.add_contingency(frame.event, activity, params,
                                              resume=u.command == "yes")
                frame.state, frame.event, frame.reaction = "build", None, None
                return [OK]
            raise _Refuse(f"Please answer yes or no: when I'm finished with "
                          f"{desc.activity_phrase(*frame.reaction)}, shall I resume "
                          f"{frame.label}?")
        if st == "tries":
            # the words as said: "try twice" reads as an activity "try" said twice
            n = parse_number(u.text) or parse_number(self._heard)
            if n is None:
                raise _Refuse(f"Please tell me a number. {TRIES_Q}")
            frame.builder.max_num_tries = n
            return ["Ok. " + " ".join(self._complete(frame))]
        if st == "confirm":
            if u.command == "yes":
                if frame.kind == "todolist":
                    frame.state = "tries"
                    return [TRIES_Q]
                frame.questions = frame.builder.finish()
                frame.state = "otherwise"
                return self._next_question(frame, first=True)
            if u.command == "no":
                return self._restart(frame)
            frame.state = "build"
            return None
        if st == "contingency":
            if u.kind == "activity" and not u.error:
                return None  # handled by _accept in the contingency state
            if u.kind in ("unrecognised",):
                return None
            if u.kind == "special" and u.command in ("where", "thanks", "understood"):
                raise _Refuse(f"First tell me what to do when "
                              f"{desc.condition_phrase(frame.event)}.")
            if u.kind == "activity":
                raise _Refuse(f"Sorry, {u.error}.")
            raise _Refuse(f"Tell me what to do when {desc.condition_phrase(frame.event)}.")
        if st == "otherwise":
            if u.kind == "special" and u.command == "thanks":
                frame.questions = []
                return self._complete(frame)
            if is_nothing(u.text) or u.command == "no":
                frame.questions.pop(0)
                return self._next_question(frame)
            if u.kind == "flow" and u.command in ("exit", "fail"):
                self._fill(frame, (lambda b: b.add_exit(u.text)) if u.command == "exit"
                           else (lambda b: b.add_fail(u.text)))
                return self._next_question(frame)
            if u.kind in ("activity", "unrecognised") and not u.error:
                return None  # _accept / the teach offer fill it
            if u.kind == "activity":
                raise _Refuse(f"Sorry, {u.error}.")
            raise _Refuse(f"Please tell me one thing to do, or say nothing. "
                          f"{self._question(frame)}")
        return None

    def _fill(self, frame: _Frame, make) -> None:
        if_id = frame.questions.pop(0)
        frame.builder.fill_otherwise(if_id, make)

    def _question(self, frame: _Frame) -> str:
        cond = frame.builder.if_item(frame.questions[0]).condition
        return f"What shall I do if {desc.condition_phrase(cond, negate=True)}?"

    def _next_question(self, frame: _Frame, first: bool = False) -> list[str]:
        if frame.questions:
            return [("" if first else "Ok. ") + self._question(frame)]
        return self._complete(frame)

    def _restart(self, frame: _Frame) -> list[str]:
        frame.builder.restart()
        frame.state = "build"
        k = normalize_label(frame.label)
        if frame.saved:
            if frame.prior is not None:
                self._saves.append(frame.prior)
                self._drafts.add(k)  # the draft goes; the prior is kept as it was
                self.emitted[k] = frame.prior
            else:
                self._deletes.append(frame.label)
                self._drafts.add(k)  # a draft of a new label: nothing earlier to keep
                self.emitted.pop(k, None)
                self.known.pop(k, None)
            frame.saved = False
        return [f"Ok, let's start again. Please teach me {frame.label} from the beginning."]

    # ------------------------------------------------------------------ ending
    def _finish(self, frame: _Frame) -> list[str]:
        """"Thank you": store as is."""
        if frame.kind == "task":
            frame.builder.finish()
        return self._complete(frame)

    def _complete(self, frame: _Frame) -> list[str]:
        self.stack.pop()
        if frame.builder.empty:
            replies = [f"You did not teach me anything, so I have not learned {frame.label}."]
            if self.stack:
                replies.append(f"Let's continue training {self.stack[-1].label}.")
            return replies
        self._emit(frame.builder.build(), frame)
        if not self.stack:
            return [TODO_DONE if frame.kind == "todolist" else TASK_DONE]
        parent = self.stack[-1]
        out = [f"Thank you. Let's continue training {parent.label}."]
        follow = self._accept(parent, frame.label, {}, frame.said)
        out.extend(r for r in follow if r != OK)
        out.extend(r for r in self._commands(frame.then) if r != OK)
        return [" ".join(out)]
