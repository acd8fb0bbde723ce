"""One user utterance -> the commands it holds (seed 000 section V, fig. 4, Tables I and II).

Seed 000 section V: "Each recognized user utterance is mapped to one of three things: (1) an
activity in the activity repertoire ..., (2) a control structure ..., or (3) a 'special'
command". The words are parsed by the teaching-language grammar (:mod:`reasoning.grammar`),
which returns every reading of the utterance; :func:`interpret` resolves each reading's free
text against the repertoire (section III: "Go to" in "Go to the door" maps to the navigation
behavior with the location parameter "door") and keeps the best one:

* a reading is scored by its problems -- an activity the repertoire does not know, parameters
  a behavior cannot take, a condition the robot cannot check -- and then by how many commands
  it holds (a split into known commands beats one long "say"); quoted speech is one argument,
  so "say 'Where is Kevin?' before looking for Paul" is a Say and then another activity;
* when two readings remain equally good and mean different things, the utterance is
  *ambiguous* and the robot asks (section V-A's robot asks about a missing "otherwise");
* when the best reading's only problem is a condition, the robot refuses it and lists the
  kinds of condition it can check (:data:`reasoning.grammar.CONDITION_KINDS`).

Parameters (unchanged readings, listed in ``docs/dialog.md``): "go to X" ->
``{"location": X}`` grounded to the map's label ("go to 3.5, 2" -> ``[3.5, 2.0]``, Goto(x, y) of
section VI); "say X" -> ``{"text": X}``; "ask P to X" -> ``{"person": P, "text": X}``; "follow
P" -> ``{"person": P}``; the manipulation behaviors take ``{"object": X}``, "track X"
``{"target": X}`` (a colour). A behavior whose argument it cannot take ("track the visitors",
"check both corners") is not that behavior: the words are unknown, so in training they are
offered as a new task (section V-A, training "on the fly"). Stored activities take no
parameters, so they must be said exactly (articles and case aside).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

from kb.structures import Condition
from reasoning import grammar
from reasoning.grammar import CONDITION_KINDS, Clause, CondSpec, ParseFailure

# --------------------------------------------------------------------------- text tidying

_QUOTES = str.maketrans({"\u2018": "'", "\u2019": "'", "\u201c": '"', "\u201d": '"',
                         "\u00b4": "'", "`": "'"})
#: characters an utterance may start/end with that carry no meaning
_EDGE = " \t\r\n.,;:!?"


def tidy(text: str) -> str:
    """Whitespace collapsed, curly quotes straightened, end punctuation outside quotes dropped.

    ``tidy('  "Is that understood?" ')`` -> ``'Is that understood'``.
    """
    s = " ".join(str(text).translate(_QUOTES).split())
    # an utterance quoted as a whole (as the transcripts print them)
    while len(s) >= 2 and s[0] == s[-1] == '"':
        s = s[1:-1].strip()
    if s.count('"') == 1:
        s = s.replace('"', "")
    return s.strip(_EDGE) if not s.endswith(('"', "'")) else s.strip(" \t\r\n,;:")


def key(text: str) -> str:
    """The lower-case form keyphrases are matched on."""
    return tidy(text).casefold().strip(_EDGE + "'\"")


def unquote(text: str) -> str:
    """Drop one pair of quotes around ``text`` ("'Hi Kevin'" -> "Hi Kevin")."""
    s = text.strip()
    if len(s) >= 2 and s[0] == s[-1] and s[0] in "'\"":
        return s[1:-1].strip()
    return s.strip(" ,;:")


# --------------------------------------------------------------------------- answers

_NOTHING = {"nothing", "do nothing", "nothing else", "nothing at all", "skip it", "skip",
            "just continue", "continue", "carry on", "just carry on", "nothing special",
            "never mind", "nevermind"}


def is_nothing(text: str) -> bool:
    """"Nothing" as the answer to "What shall I do if ...?" (the False branch stays empty)."""
    return key(text) in _NOTHING


# --------------------------------------------------------------------------- numbers

_NUMBERS = {"one": 1, "once": 1, "two": 2, "twice": 2, "three": 3, "thrice": 3, "four": 4,
            "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9, "ten": 10, "eleven": 11,
            "twelve": 12, "a": 1, "an": 1, "single": 1}


def parse_number(text: str) -> int | None:
    """A count said as a word or digits: "Two", "2", "twice", "three times", "5 tries"."""
    words = key(text).replace("-", " ").split()
    words = [w for w in words if w not in ("times", "time", "tries", "try", "attempts",
                                           "attempt", "please", "just", "only", "at", "most")]
    if len(words) != 1:
        return None
    w = words[0]
    if w.isdigit():
        n = int(w)
        return n if 0 < n <= 1000 else None
    return _NUMBERS.get(w) if w not in ("a", "an") else None


# --------------------------------------------------------------------------- conditions

_SOMEONE = {"someone", "somebody", "anyone", "anybody", "a person", "people", "a visitor"}
_NOBODY = {"nobody", "no one", "noone", "no-one", "nobody else"}


def _person(who: str) -> str | None:
    w = " ".join(who.strip(" ,.'\"").split())
    if not w or len(w.split()) > 3:
        return None
    low = w.casefold()
    if low in _SOMEONE:
        return "someone"
    if low.startswith("the ") or low.startswith("a "):
        return w
    return w[0].upper() + w[1:] if len(w.split()) == 1 else w


CONDITION_HELP = "I can check: " + "; ".join(CONDITION_KINDS) + "."


def condition_from(spec: CondSpec, locations: dict | None = None) -> Condition | None:
    """The StateChecker assertion (seed 000 section VI) a parsed condition stands for; None
    when the robot cannot check it."""
    if spec.predicate == "present" and spec.subject.casefold() in _NOBODY:
        return Condition("present", "someone", not spec.negated, spec.text)
    if spec.predicate in ("sees", "present"):
        who = _person(spec.subject)
        if who is None:
            return None
        return Condition(spec.predicate, who, spec.negated, spec.text)
    if spec.predicate == "door_open":
        return Condition("door_open", spec.subject or "door", spec.negated, spec.text)
    if spec.predicate == "in_zone":
        zone = ground_label(spec.zone, locations) if locations else None
        zone = zone if isinstance(zone, str) else _ARTICLE.sub("", spec.zone).strip()
        if not zone or zone.split()[-1].casefold() in ("hand", "gripper", "hands"):
            return None  # "your hand is empty" is about holding, not a zone
        return Condition("in_zone", spec.subject or "anything", spec.negated, spec.text,
                         zone=zone)
    if spec.predicate == "holding":
        return Condition("holding", spec.subject or "anything", spec.negated, spec.text)
    if spec.predicate == "unknown" and spec.text:
        # the lenient grammar's catch-all: words that are a known condition are that condition
        return parse_condition(spec.text, locations)
    return None


def parse_condition(text: str, locations: dict | None = None) -> Condition | None:
    """The assertion ``text`` states ("Kevin is not here", "the cup is on the table"), or None
    when the words are not a condition the robot can check."""
    try:
        specs = grammar.readings(text, start="cond")
    except ParseFailure:
        return None
    for spec in specs:
        c = condition_from(spec, locations)
        if c is not None:
            return c
    return None


def condition_place_word(cond: Condition) -> str:
    """The place word the teacher used ("there" in "Kevin is there"), default "here"."""
    words = (cond.text or "").casefold().split()
    for w in ("there", "around", "present", "nearby", "here"):
        if w in words:
            return w
    return "here"


# --------------------------------------------------------------------------- interpretation


class Lexicon(Protocol):
    """What :func:`interpret` needs of the repertoire (``reasoning.repertoire.Repertoire``)."""

    def exact(self, text: str): ...

    def prefix(self, text: str): ...


@dataclass
class Utterance:
    """One command of an utterance.

    ``kind`` is ``special``, ``flow``, ``activity``, ``unrecognised`` or ``empty``;
    ``command`` names the special or flow command (``teach``, ``teach_observe``,
    ``todolist``, ``describe``, ``repeat``, ``where``, ``thanks``, ``understood``, ``yes``,
    ``no``, ``come_here``, ``help``, ``correct``; ``if``, ``otherwise``, ``before``, ``while``,
    ``after_that``, ``meanwhile``, ``exit``, ``fail``). An activity has ``activity`` (its
    label), ``activity_kind``, ``params`` and ``count`` (how often in a row); ``error`` says
    why words that look like a command cannot be one; ``inner`` holds the commands of a
    correction.
    """

    kind: str
    text: str
    command: str | None = None
    label: str | None = None
    condition: Condition | None = None
    activity: str | None = None
    activity_kind: str | None = None
    params: dict = field(default_factory=dict)
    error: str | None = None
    count: int = 1
    inner: list = field(default_factory=list)


@dataclass
class Interpretation:
    """What an utterance means: its ``commands`` in order, or why it cannot be acted on
    (``refusal``), or the two readings the robot cannot choose between (``ambiguous``)."""

    commands: list[Utterance] = field(default_factory=list)
    refusal: str | None = None
    ambiguous: list[list[Utterance]] = field(default_factory=list)


def task_label(words: str) -> str:
    """A label as the teacher said it, tidied: "Drive around the lab" -> "drive around the lab".

    The first word loses its capital unless it is all capitals or a name-like word inside
    ("QRIO" stays); the rest is kept as said.
    """
    s = unquote(tidy(words))
    s = " ".join(s.split())
    if not s:
        return s
    first, _, rest = s.partition(" ")
    if first[:1].isupper() and first[1:] == first[1:].lower():
        first = first.lower()
    return f"{first} {rest}".strip()


_SPECIAL = {"yes", "no", "repeat", "where", "thanks", "understood", "come_here", "help"}
_FLOW = {"otherwise", "after_that", "before", "exit", "fail"}
BEFORE_THAT = ("I cannot put a step before what you have already taught me. Please tell me "
               "the steps in the order I do them (no, I meant ... changes the last one).")
#: the most a counted repetition may repeat ("say hi 3 times")
MAX_COUNT = 20


def _gerund_candidates(words: str) -> list[str]:
    """"looking for Paul" -> ["look for Paul", ...]: the verb of a gerund, most likely first."""
    first, _, rest = words.partition(" ")
    low = first.casefold()
    if not low.endswith("ing") or len(low) < 5:
        return []
    stem = first[:-3]
    cands = [stem, stem + "e"]
    if len(stem) > 2 and stem[-1] == stem[-2] and stem[-1].casefold() not in "lsfz":
        cands.insert(0, stem[:-1])
    elif len(stem) > 2 and stem[-1] == stem[-2]:
        cands.append(stem[:-1])
    return [f"{c} {rest}".strip() for c in cands]


class _Memo:
    """The lexicon seen through a cache for one utterance: every reading asks about the same
    words, and a miss may cost the KB a lookup."""

    def __init__(self, lexicon: Lexicon) -> None:
        self.lexicon, self._exact, self._prefix = lexicon, {}, {}

    def exact(self, text: str):
        if text not in self._exact:
            self._exact[text] = self.lexicon.exact(text)
        return self._exact[text]

    def prefix(self, text: str):
        if text not in self._prefix:
            self._prefix[text] = self.lexicon.prefix(text)
        return self._prefix[text]


#: what people add to a request that names no part of it ("could you do a dance for me",
#: "go to the door now"): dropped when the words with it are no activity
_POLITE_TAIL = re.compile(r"\s+(?:for me|now|right now|for us)$", re.I)


#: other ways to say "go to": "go back to the door", "head to the QRIOs", "return to ..."
_GO_ALIAS = re.compile(r"^(?:go back|come back|get back|return|head|move|drive|walk|navigate)"
                       r"\s+(?:back\s+)?to\s+", re.I)
#: places listed after a go to: "go to the door, then the QRIOs", "... the QRIOs and the AIBOs"
_LIST = re.compile(r"\s*,\s*(?:and\s+)?|\s+and\s+", re.I)


def _more_places(words: str, locations: dict | None) -> list[str] | None:
    """The map labels ``words`` list ("the QRIOs and the AIBOs", "to the door"), or None when
    any of them is no place on the map."""
    if not locations:
        return None
    parts = [re.sub(r"^(?:then\s+)?(?:to\s+)?", "", p.strip(), flags=re.I)
             for p in _LIST.split(words.strip())]
    places = [ground_label(p, locations) for p in parts if p]
    return places if places and all(isinstance(p, str) for p in places) else None


def _resolve_action(clause: Clause, lexicon: Lexicon | None, locations: dict | None
                    ) -> Utterance:
    words = tidy(clause.words)
    options = _gerund_candidates(words) if clause.gerund else []
    bare = _POLITE_TAIL.sub("", words)
    alias = _GO_ALIAS.sub("go to ", bare)
    more = [c for c in dict.fromkeys([bare, alias]) if c and c != words]
    for cand in options + [words] + more:
        u = _activity(cand, lexicon, locations) if lexicon is not None else None
        if u is not None and u.error is None:
            return replace(u, text=cand, count=clause.count)
    u = _activity(words, lexicon, locations) if lexicon is not None else None
    if u is not None:
        return replace(u, count=clause.count)
    return Utterance("unrecognised", options[0] if options else words, count=clause.count)


#: answers and closers said twice in a row are said once ("Thanks, that's all"; "That's all.
#: Thank you."): two "thank you"s would end the helper being trained and the training it
#: interrupted, two "yes"es answer the next question too
_ONCE = {"thanks", "yes", "no"}


def _resolve(reading: tuple, lexicon, locations) -> list[Utterance]:
    out = []
    for c in reading:
        if c.kind in _ONCE and out and out[-1].kind == "special" and out[-1].command == c.kind:
            continue
        if c.kind == "action":
            u = _resolve_action(c, lexicon, locations)
            places = (_more_places(u.text, locations) if u.kind == "unrecognised" and out
                      and out[-1].activity == "go to" and u.count == 1 else None)
            if places:  # "go to the door, then the QRIOs": the verb said once
                out.extend(Utterance("activity", f"go to {p}", activity="go to",
                                     activity_kind=out[-1].activity_kind,
                                     params={"location": p}) for p in places)
                continue
            out.append(u)
        elif c.kind in ("teach", "teach_observe", "todolist", "describe"):
            label = task_label(c.label)
            err = None if label.strip(_EDGE + "'\"") else "the name is missing"
            out.append(Utterance("special", c.text, c.kind, label=label or None, error=err))
        elif c.kind in _SPECIAL:
            out.append(Utterance("special", c.text, c.kind))
        elif c.kind == "again":
            out.append(Utterance("special", c.text, "again", count=c.count))
        elif c.kind in _FLOW:
            out.append(Utterance("flow", c.text, c.kind))
        elif c.kind == "before_that":
            out.append(Utterance("flow", c.text, c.kind, error=BEFORE_THAT))
        elif c.kind in ("if", "while", "meanwhile"):
            cond = condition_from(c.cond, locations) if c.cond is not None else None
            err = None if cond is not None else (
                f"I do not know how to check {c.cond.text!r}. "
                + (_ONE_AT_A_TIME if _joined(c.cond.text, locations) else "") + CONDITION_HELP)
            out.append(Utterance("flow", c.text, c.kind, condition=cond, error=err))
        elif c.kind == "correct":
            inner = _resolve(c.inner, lexicon, locations)
            out.append(Utterance("special", c.text, "correct", inner=inner))
    return out


def _problems(commands: list[Utterance]) -> tuple[int, int]:
    """(conditions that cannot be checked, other problems) of a resolved reading."""
    conds = other = 0
    for u in commands:
        if u.command == "correct":
            a, b = _problems(u.inner)
            conds, other = conds + a, other + b
        elif u.kind == "flow" and u.error:
            conds += 1
        elif u.kind == "unrecognised" or u.error:
            other += 1
    return conds, other


def signature(commands: list[Utterance]) -> tuple:
    """What a resolved reading means, for telling two readings apart."""
    return tuple((u.kind, u.command, u.label,
                  u.condition and tuple(sorted(u.condition.to_dict().items())), u.activity, repr(sorted(u.params.items())), u.count,
                  signature(u.inner) if u.inner else ()) for u in commands)


def interpret(text: str, lexicon: Lexicon | None = None, locations: dict | None = None
              ) -> Interpretation:
    """What ``text`` means against ``lexicon`` (the repertoire) and the map ``locations``."""
    if not key(text):
        return Interpretation([Utterance("empty", tidy(text))])
    if lexicon is not None:
        lexicon = _Memo(lexicon)
    try:
        strict = grammar.readings(text)
    except ParseFailure:
        strict = []
    scored = []
    for r in strict:
        cmds = _resolve(r, lexicon, locations)
        free = sum(len(c.words.split()) for c in r if c.kind == "action")
        scored.append((_problems(cmds), -len(cmds), free, cmds))
    rank = lambda s: (sum(s[0]), s[1], s[2])  # noqa: E731
    best = min(scored, key=rank) if scored else None
    if best is None or any(u.kind == "unrecognised" and _COND_WORDS.match(u.text)
                           for u in _flatten(best[3])) or _runs_on(best[3], text):
        # a condition the strict grammar does not know reads as words: say so, not "unknown"
        try:
            lenient = grammar.readings(text, lenient=True)
        except ParseFailure:
            lenient = []
        refusals = []
        for r in lenient:
            cmds = _resolve(r, lexicon, locations)
            (conds, other) = _problems(cmds)
            if conds and (best is None or other <= best[0][1]):
                why = next(u.error for u in _flatten(cmds) if u.kind == "flow" and u.error)
                refusals.append((other, -len(cmds), -len(why), why))
        if refusals:  # the reading that explains the most words as the condition
            return Interpretation(refusal=min(refusals)[3])
    if best is None:
        return Interpretation([Utterance("unrecognised", tidy(text))])
    top = [s for s in scored if rank(s) == rank(best)]
    meanings = {}
    for s in top:
        meanings.setdefault(signature(s[3]), s[3])
    if len(meanings) > 1:
        return Interpretation(ambiguous=list(meanings.values())[:2])
    return Interpretation(best[3])


#: words that start a condition: an unknown command starting so may be a condition not known
_COND_WORDS = re.compile(r"^(?:if|unless|while|until|till|when|whenever|meanwhile|as long as|"
                         r"in case|every time|each time)\b", re.I)


#: conditions joined ("you see Kevin and Paul", "Kevin is here or Paul is"): not one condition
_BOTH = re.compile(r"\b(?:and|or)\b", re.I)
_ONE_AT_A_TIME = "I check one condition at a time: please teach it as two ifs. "


def _joined(text: str, locations: dict | None) -> bool:
    """Whether ``text`` joins conditions by "and"/"or", one of which the robot can check."""
    parts = _BOTH.split(text)
    return len(parts) > 1 and any(parse_condition(p.strip(), locations) for p in parts)


def _runs_on(commands: list[Utterance], text: str) -> bool:
    """Whether unknown words follow a condition with nothing between but a space, "and" or
    "or" ("if Kevin is in the office": "Kevin is in" and then "the office"; "if you see Kevin
    and Paul"): then they are more of the condition, which the robot cannot check, and not a
    new task to offer."""
    said = " ".join(tidy(text).casefold().split())
    for a, b in zip(commands, commands[1:]):
        if a.kind == "flow" and a.condition is not None and b.kind == "unrecognised":
            head, rest = " ".join(a.text.casefold().split()), " ".join(b.text.casefold().split())
            # with only a space between, the words must be no command: a command does not
            # start with an article or a preposition ("if Kevin is here dance" offers "dance")
            joins = (" and ", " or ") + ((" ",) if _NO_COMMAND.match(rest) else ())
            if any(f"{head}{join}{rest}" in said for join in joins):
                return True
    return False


_NO_COMMAND = re.compile(r"^(?:the|a|an|my|your|his|her|their|our|of|on|in|at|with|to|from|"
                         r"by|for)\b")


def _flatten(commands: list[Utterance]) -> list[Utterance]:
    out = []
    for u in commands:
        out.append(u)
        out.extend(_flatten(u.inner))
    return out


def classify(text: str, lexicon: Lexicon | None = None, locations: dict | None = None
             ) -> Utterance:
    """The one command ``text`` holds (the first when it holds several)."""
    it = interpret(text, lexicon, locations)
    if it.refusal:
        return Utterance("flow", tidy(text), error=it.refusal)
    if it.ambiguous:
        return it.ambiguous[0][0]
    return it.commands[0] if it.commands else Utterance("empty", tidy(text))


def _activity(s: str, lexicon: Lexicon, locations: dict | None) -> Utterance | None:
    hit = lexicon.exact(s)
    if hit is not None and hit.kind != "behavior":
        return Utterance("activity", s, activity=hit.label, activity_kind=hit.kind)
    pre = lexicon.prefix(s)
    if pre is None:
        return None
    match, rest = pre
    if match.kind != "behavior":
        return None  # stored activities take no parameters: extra words mean another activity
    if match.label.casefold() not in _TAKES_ARGUMENTS:
        return None if rest.strip() or match.label.casefold() in _NOT_COMMANDS else \
            Utterance("activity", s, activity=match.label, activity_kind=match.kind)
    params, error = behavior_params(match.label, rest, locations)
    if error == _NOT_THIS:
        return None
    return Utterance("activity", s, activity=match.label, activity_kind=match.kind,
                     params=params, error=error)


_MANIPULATE = {"pick", "pick up", "place", "drop", "push"}
#: behaviors a teacher names with arguments; the others are said alone ("open the door")
_TAKES_ARGUMENTS = {"go to", "say", "ask", "follow", "track"} | _MANIPULATE
#: behaviors the dialog never runs by name (StateChecker is what "if" runs; the trainers are
#: what "When I say" runs)
_NOT_COMMANDS = {"check", "train a task", "train a to-do list", "init"}
#: what track can follow: the coloured targets of seed 002's arena
TRACKABLE = {"red", "green", "blue", "yellow", "orange", "purple", "pink", "white", "black",
             "box", "ball"}
_NOT_THIS = "\x00not this behavior"


_ARTICLE = re.compile(r"^(?:the|a|an)\s+", re.I)
_XY = re.compile(r"^\(?\s*(-?\d+(?:\.\d+)?)\s*[, ]\s*(-?\d+(?:\.\d+)?)\s*\)?$")


def behavior_params(behavior: str, rest: str, locations: dict | None = None
                    ) -> tuple[dict, str | None]:
    """The parameters of a primitive behavior from the words after its name.

    Returns ``(params, error)``; ``error`` says what is missing or wrong ("say what?").
    """
    rest = rest.strip(" ,;:")
    b = behavior.casefold()
    if b == "go to":
        if not rest:
            return {}, "where shall I go? Say go to and a place"
        xy = _XY.match(rest)
        if xy:  # Goto(x, y) (section VI): coordinates in metres
            return {"location": [float(xy.group(1)), float(xy.group(2))]}, None
        place = ground_label(rest, locations)
        if place is None:
            known = ", ".join(sorted(locations, key=str.casefold)) if locations else ""
            return {}, f"I do not know a place called {rest!r}. I know: {known}"
        return {"location": place}, None
    if b == "say":
        text = unquote(rest)
        if not text:
            return {}, "what shall I say? Say say and the words"
        r = rest.strip(" ,;:")
        if r[:1] in "'\"" and (r[-1:] != r[:1] or r[1:-1].count(r[0]) and r[0] == '"'):
            return {}, _NOT_THIS  # a quotation and more words: the words are another command
        return {"text": text}, None
    if b == "ask":
        if not rest:
            return {}, "whom shall I ask, and what? Say ask NAME to ..."
        who, sep, what = rest.partition(" to ")
        if sep and len(who.split()) > 3:
            who, sep, what = "", "", ""
        if not sep:
            who, _, what = rest.partition(" ")
        person = _person(who)
        what = unquote(what)
        if person is None or not what:
            return {}, "whom shall I ask, and what? Say ask NAME to ..."
        return {"person": person, "text": what}, None
    if b == "follow":
        if rest and len(rest.split()) > 3:
            return {}, _NOT_THIS  # "follow the visitors around the building" is another task
        person = _person(rest) if rest else None
        if person is None:
            return {}, "whom shall I follow? Say follow NAME"
        return {"person": person}, None
    if not rest:
        return {}, None
    value = _ARTICLE.sub("", unquote(rest))
    if b == "track":
        words = value.casefold().split()
        if not words or words[-1] not in TRACKABLE and words[0] not in TRACKABLE:
            return {}, _NOT_THIS  # "track the visitors" is not tracking a target
        return {"target": value}, None
    if b in _MANIPULATE and len(value.split()) > 3:
        return {}, _NOT_THIS
    name = "object" if b in _MANIPULATE else "argument"
    return {name: value}, None


# --------------------------------------------------------------------------- places


def _place_key(text: str) -> str:
    return " ".join(re.findall(r"[a-z0-9]+", _ARTICLE.sub("", text.strip()).casefold()))


def ground_label(words: str, locations: dict | None) -> str | None:
    """The map label ``words`` name ("the qrios" -> "QRIOs"); without a map, the words minus
    their article; None when a map is given and has no such label."""
    bare = _ARTICLE.sub("", unquote(words)).strip()
    if not locations:
        return bare or None
    want = _place_key(bare)
    for label in locations:
        if _place_key(label) == want:
            return label
    return None


def nearest_label(point: Any, locations: dict) -> str:
    """The map label nearest to ``point`` = [x, y] (seed 000 section VI: the map grounds the
    places the teacher visits). Ties go to the label first in name order."""
    x, y = float(point[0]), float(point[1])
    best = min(sorted(locations, key=str.casefold),
               key=lambda lb: math.hypot(locations[lb][0] - x, locations[lb][1] - y))
    return best
