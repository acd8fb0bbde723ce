"""One user utterance -> special command, flow command, activity with parameters, or nothing.

Seed ``000_d6094fb976a46302.txt`` section V: "Each recognized user utterance is mapped to one of
three things: (1) an activity in the activity repertoire ..., (2) a control structure ..., or
(3) a 'special' command". Fig. 4 fixes the order the Speech Parser tries them in, and so does
:func:`classify`: special commands (Table II and the training keyphrases of section V-A/B),
then flow commands (Table I), then the repertoire (section III: "Go to" in "Go to the door"
maps to the navigation behavior with the location parameter "door").

Readings chosen where the paper is silent (all listed in ``docs/dialog.md``):

* Keyphrases are matched on the whole utterance, case-insensitively, with end punctuation,
  surrounding quotes and curly apostrophes tidied away: "Say thank you for visiting" is the
  Say behavior, only "Thank you" itself ends training.
* One utterance may hold several commands, as in section V-A's "If you see Kevin, say 'Hi
  Kevin'. Otherwise, say 'Where is Kevin?' before looking for Paul": :func:`split_commands`
  cuts at sentence ends outside quotes, after the comma of "If/While/Meanwhile if <condition>,"
  and "Otherwise,"/"After that,", and at an inline "before" that follows a quotation or
  precedes a known activity.
* Conditions (StateChecker assertions, section VI): "you (can) see P", "you do not / don't /
  cannot see P", "P is (not) here / there / around / present", "P isn't ...", "nobody / no one
  is here". "someone / somebody / anyone / anybody" are the one subject "someone"; a one-word
  name is capitalised ("kevin" -> "Kevin").
* Parameters: "go to X" -> ``{"location": X}`` without its article and grounded to the map's
  label when a map is given ("go to 3.5, 2" -> ``[3.5, 2.0]``, Goto(x, y) of section VI); "say X" -> ``{"text": X}`` (quotes dropped); "ask P to X" ->
  ``{"person": P, "text": X}`` ("ask P X" when there is no "to"); "follow P" ->
  ``{"person": P}``; the manipulation behaviors take ``{"object": X}``, "track X"
  ``{"target": X}``, any other behavior ``{"argument": X}``. Stored activities (tasks,
  to-do lists, ...) take no parameters, so they must be said exactly (articles and case
  aside); a known label followed by more words is not that activity.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Protocol

from kb.structures import Condition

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


# --------------------------------------------------------------------------- keyphrases

_YES = {"yes", "yeah", "yep", "yes please", "correct", "that's correct", "that is correct",
        "that's right", "that is right", "right", "sure", "ok", "okay", "of course",
        "yes it is", "yes that's right", "affirmative"}
_NO = {"no", "nope", "no thanks", "no thank you", "incorrect", "that's wrong", "that is wrong",
       "wrong", "not quite", "no it isn't", "no it is not", "negative"}
_NOTHING = {"nothing", "do nothing", "nothing else", "nothing at all", "skip it", "skip",
            "just continue", "continue", "carry on", "just carry on", "nothing special",
            "never mind", "nevermind"}
_REPEAT = {"what did you say", "can you repeat that", "could you repeat that", "repeat that",
           "please repeat that", "say that again", "can you say that again", "pardon",
           "pardon me", "sorry", "come again", "what was that"}
_WHERE = {"where was i", "where were we", "where am i"}
_THANKS = {"thank you", "thanks", "thank you very much", "thanks a lot", "that's all",
           "that is all", "that's it", "that is it"}
_UNDERSTOOD = {"is that understood", "do you understand", "got that", "have you got that",
               "did you get that", "understood", "is that clear"}
_COME = {"come here", "come over here", "come", "over here", "follow me here"}
_OTHERWISE = {"otherwise", "else", "if not", "or else"}
_AFTER = {"after that", "afterwards", "afterward", "after the loop", "then after that"}
_EXIT = {"exit task", "exit the task", "exit", "end the task", "the task is done",
         "the task is finished"}
_FAIL = {"the task has failed", "task has failed", "the task failed", "task failed",
         "the task fails", "fail the task"}

_TEACH_OBSERVE = re.compile(r"^(?:let me show you|i(?: will|'ll) show you) what (?:to do|i do)"
                            r" when i say\s+(?P<label>.+)$", re.I)
_TEACH = re.compile(r"^when i say\s+(?P<label>.+)$", re.I)
_TODOLIST = re.compile(r"^let(?:'s| us|s) make an? (?:to-?do[ -]?list|to do list|todolist|list)"
                       r"\s+(?:called|named)\s+(?P<label>.+)$", re.I)
_DESCRIBE = re.compile(r"^(?:describe|please describe|can you describe)\s+(?P<label>.+)$", re.I)
_MEANWHILE = re.compile(r"^meanwhile,?\s+(?:if|when|whenever)\s+(?P<cond>.+)$", re.I)
_IF = re.compile(r"^if\s+(?P<cond>.+)$", re.I)
_WHILE = re.compile(r"^(?:while|as long as)\s+(?P<cond>.+)$", re.I)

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


def is_yes(text: str) -> bool:
    return key(text) in _YES


def is_no(text: str) -> bool:
    return key(text) in _NO


def is_nothing(text: str) -> bool:
    return key(text) in _NOTHING


# --------------------------------------------------------------------------- conditions

_SOMEONE = {"someone", "somebody", "anyone", "anybody", "a person", "people", "a visitor"}
_NOBODY = {"nobody", "no one", "noone", "nobody else"}
_PLACES = ("here", "there", "around", "present", "in the lab", "nearby", "in")
_SEE = re.compile(r"^you (?P<neg>do not |don't |cannot |can't |can not |no longer |)"
                  r"(?:can )?see\s+(?P<who>.+)$", re.I)
_PRESENT = re.compile(r"^(?P<who>.+?)\s+(?:is|are)(?P<neg>\s+not|n't)?\s+"
                      r"(?P<where>here|there|around|present|in the lab|nearby)$", re.I)
_PRESENT_ISNT = re.compile(r"^(?P<who>.+?)\s+(?:isn't|aren't)\s+"
                           r"(?P<where>here|there|around|present|in the lab|nearby)$", re.I)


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


def parse_condition(text: str) -> Condition | None:
    """A StateChecker assertion (seed 000 section VI) from the words after "if"/"while".

    ``parse_condition("Kevin is not here")`` -> ``Condition("present", "Kevin", True,
    "Kevin is not here")``; None when the words are not a condition the robot can check.
    """
    s = tidy(text)
    m = _SEE.match(s)
    if m:
        who = _person(m.group("who"))
        if who is None:
            return None
        return Condition("sees", who, negated=bool(m.group("neg")), text=s)
    m = _PRESENT.match(s) or _PRESENT_ISNT.match(s)
    if m:
        raw = m.group("who").strip()
        negated = bool(m.groupdict().get("neg")) or m.re is _PRESENT_ISNT
        if raw.casefold() in _NOBODY:
            return Condition("present", "someone", negated=not negated, text=s)
        who = _person(raw)
        if who is None:
            return None
        return Condition("present", who, negated=negated, text=s)
    return None


def condition_place_word(cond: Condition) -> str:
    """The place word the teacher used ("there" in "Kevin is there"), default "here"."""
    m = _PRESENT.match(cond.text or "") or _PRESENT_ISNT.match(cond.text or "")
    return m.group("where").casefold() if m else "here"


# --------------------------------------------------------------------------- splitting


def _outside_quotes(text: str) -> list[tuple[int, str]]:
    """(index, char) of the characters of ``text`` that are not inside a quotation."""
    out, quote = [], None
    for i, ch in enumerate(text):
        if quote:
            if ch == quote and (quote == '"' or i + 1 == len(text) or not text[i + 1].isalnum()):
                quote = None
            continue
        if ch == '"' or (ch == "'" and (i == 0 or not text[i - 1].isalnum())):
            quote = ch
            continue
        out.append((i, ch))
    return out


def _sentences(text: str) -> list[str]:
    cuts, chars = [], _outside_quotes(text)
    for n, (i, ch) in enumerate(chars):
        if ch in ".!?;" and (i + 1 == len(text) or text[i + 1] == " "):
            cuts.append(i + 1)
    parts, start = [], 0
    for c in cuts:
        parts.append(text[start:c])
        start = c
    parts.append(text[start:])
    return [p.strip(" .!?;") if not p.strip().endswith(('"', "'")) else p.strip(" ;")
            for p in parts if p.strip(" .!?;")]


def _first_comma(text: str, start: int) -> int:
    for i, ch in _outside_quotes(text):
        if i >= start and ch == ",":
            return i
    return -1


_LEAD = re.compile(r"^(?:meanwhile,?\s+(?:if|when|whenever)\s|if\s|while\s|as long as\s)", re.I)
_LEAD_WORD = re.compile(r"^(?P<kw>otherwise|after that|afterwards|else)\b,?\s*(?P<rest>.*)$",
                        re.I)
_BEFORE_AFTER_QUOTE = re.compile(r"^(?P<left>.*['\"])\s+before\s+(?P<right>.+)$", re.I)
_BEFORE = re.compile(r"\s+before\s+", re.I)


def split_commands(text: str, is_activity=None) -> list[str]:
    """The commands one utterance holds, in order (see the module docstring).

    ``is_activity(words) -> bool`` says whether words name a known activity, which lets an
    unquoted "X before Y" split when Y is one.
    """
    out: list[str] = []
    for sentence in _sentences(tidy(text)):
        out.extend(_clauses(sentence, is_activity))
    return out


def _clauses(s: str, is_activity) -> list[str]:
    s = s.strip(" ,")
    if not s:
        return []
    m = _LEAD.match(s)
    if m:
        comma = _first_comma(s, m.end())
        if comma > 0:
            return [s[:comma].strip()] + _clauses(s[comma + 1:], is_activity)
        return [s]
    m = _LEAD_WORD.match(s)
    if m and m.group("rest"):
        return [m.group("kw")] + _clauses(m.group("rest"), is_activity)
    m = _BEFORE_AFTER_QUOTE.match(s)
    if m:
        return _clauses(m.group("left"), is_activity) + ["before"] + \
            _clauses(m.group("right"), is_activity)
    if is_activity is not None:
        for b in _BEFORE.finditer(s):
            left, right = s[:b.start()], s[b.end():]
            if left and is_activity(right):
                return _clauses(left, is_activity) + ["before", right.strip()]
    return [s]


# --------------------------------------------------------------------------- classification


class Lexicon(Protocol):
    """What :func:`classify` needs of the repertoire (``reasoning.repertoire.Repertoire``)."""

    def exact(self, text: str): ...

    def prefix(self, text: str): ...


@dataclass
class Utterance:
    """One classified command.

    ``kind`` is ``special``, ``flow``, ``activity``, ``unrecognised`` or ``empty``;
    ``command`` names the special or flow command (``teach``, ``teach_observe``,
    ``todolist``, ``describe``, ``repeat``, ``where``, ``thanks``, ``understood``, ``yes``,
    ``no``, ``come_here``; ``if``, ``otherwise``, ``before``, ``while``, ``after_that``,
    ``meanwhile``, ``exit``, ``fail``). An activity has ``activity`` (its label), ``activity_kind``
    and ``params``; ``error`` says why words that look like a command cannot be one.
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


CONDITION_HELP = ("I can check: you see NAME, you do not see NAME, NAME is here, NAME is not "
                  "here (or there / around), you see someone")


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


def classify(text: str, lexicon: Lexicon | None = None, locations: dict | None = None) -> Utterance:
    """Classify one command (an utterance already cut by :func:`split_commands`)."""
    s = tidy(text)
    k = key(s)
    if not k:
        return Utterance("empty", s)
    special = _special(s, k)
    if special is not None:
        return special
    flow = _flow(s, k)
    if flow is not None:
        return flow
    if lexicon is not None:
        act = _activity(s, lexicon, locations)
        if act is not None:
            return act
    return Utterance("unrecognised", s)


def _special(s: str, k: str) -> Utterance | None:
    for rx, command in ((_TEACH_OBSERVE, "teach_observe"), (_TEACH, "teach"),
                        (_TODOLIST, "todolist"), (_DESCRIBE, "describe")):
        m = rx.match(s)
        if m:
            label = task_label(m.group("label"))
            if not label.strip(_EDGE + "'\""):
                return Utterance("special", s, command, error="the name is missing")
            return Utterance("special", s, command, label=label)
    for words, command in ((_REPEAT, "repeat"), (_WHERE, "where"), (_THANKS, "thanks"),
                           (_UNDERSTOOD, "understood"), (_YES, "yes"), (_NO, "no"),
                           (_COME, "come_here")):
        if k in words:
            return Utterance("special", s, command)
    return None


def _flow(s: str, k: str) -> Utterance | None:
    for words, command in ((_OTHERWISE, "otherwise"), (_AFTER, "after_that"), (_EXIT, "exit"),
                           (_FAIL, "fail"), ({"before"}, "before")):
        if k in words:
            return Utterance("flow", s, command)
    for rx, command in ((_MEANWHILE, "meanwhile"), (_IF, "if"), (_WHILE, "while")):
        m = rx.match(s)
        if m:
            cond = parse_condition(m.group("cond"))
            if cond is None:
                return Utterance("flow", s, command,
                                 error=f"I do not know how to check {m.group('cond')!r}. "
                                       f"{CONDITION_HELP}")
            return Utterance("flow", s, command, condition=cond)
    return None


_MANIPULATE = {"pick", "pick up", "place", "drop", "push"}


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
    params, error = behavior_params(match.label, rest, locations)
    return Utterance("activity", s, activity=match.label, activity_kind=match.kind,
                     params=params, error=error)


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
        return {"text": text}, None
    if b == "ask":
        if not rest:
            return {}, "whom shall I ask, and what? Say ask NAME to ..."
        who, sep, what = rest.partition(" to ")
        if not sep:
            who, _, what = rest.partition(" ")
        person = _person(who)
        what = unquote(what)
        if person is None or not what:
            return {}, "whom shall I ask, and what? Say ask NAME to ..."
        return {"person": person, "text": what}, None
    if b == "follow":
        person = _person(rest) if rest else None
        if person is None:
            return {}, "whom shall I follow? Say follow NAME"
        return {"person": person}, None
    if not rest:
        return {}, None
    name = "object" if b in _MANIPULATE else "target" if b == "track" else "argument"
    return {name: _ARTICLE.sub("", unquote(rest))}, None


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
