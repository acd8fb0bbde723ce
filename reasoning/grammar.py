"""The teaching language as a grammar: one utterance -> its readings (seed 000 section V, Tables I-II).

Section V-A of seed 000 maps every recognised utterance to an activity, a flow-control
structure or a "special" command, and names the keyphrases (Tables I and II). People say the
same things in many ways, and one spoken utterance often holds several commands ("If you see
Kevin, say 'Hi Kevin'. Otherwise, say 'Where is Kevin?' before looking for Paul"). This module
writes the language down as a context-free grammar (``reasoning/grammar.lark``, shown whole in
``docs/dialog.md``) and parses it with lark's Earley parser keeping every reading
(``ambiguity="explicit"``): free text -- a task's name, what to say -- may contain any word, so
"say hi then go to the door" is one Say or a Say followed by a Goto, and only the repertoire can
tell which was meant.

:func:`readings` returns the distinct readings, each a tuple of :class:`Clause`; the caller
(:mod:`reasoning.utterance`) resolves the free text of each action against the repertoire and
picks the best reading, or asks the teacher when two remain equally good -- as the paper's robot
asks about a missing "otherwise".

Readings chosen where the paper is silent (all listed in ``docs/dialog.md``):

* "Let's learn to T", "I'll teach you how to T" and the like open a training in
  dialog-and-observation mode (the robot follows the teacher, so "come here" works); "When I
  say T" stays dialog-only (section V-A).
* "before" with no open ``if`` is plain sequencing ("say hi before going to the door"); a
  gerund after "before" names the activity by its verb ("before looking for Paul" runs "look
  for Paul"). "Before X, Y" is Y then X.
* "unless C" is "if not C"; "until C" is "while not C"; "whenever C", "if at any time C" and
  "meanwhile if C" are contingencies (Table I's "Meanwhile if"); "when C" could be either, so a
  sentence starting with it has two readings and the robot asks.
* "A if C" / "A unless C" / "A until C" / "A while C" are one-item blocks closed at once.
* "N times" repeats the activity N times in a row (the task graph holds N items; the paper has
  no counter); "two or three times" and "a few times" are a count of 0, which the dialog asks
  about; "do that again" / "do it twice" is the last step again.
* "No, I meant X" replaces the last thing taught; so do "X instead" and "no, X instead".
* "A, and before that B" is B then A; "Before that, B" on its own (after what was taught) is a
  command the dialog refuses, saying to teach the steps in order.
* Words that join commands ("then", "and", ...) are never part of a name, an object or a zone
  in a condition; a capitalised name without an article is a person, never an object in a zone.
"""

from __future__ import annotations

import copy
import functools
import re
from dataclasses import dataclass, replace
from pathlib import Path

from lark import Lark, Token, Tree
from lark.grammar import NonTerminal, Rule, Symbol, Terminal
from lark.exceptions import LarkError
from lark.parsers.earley_forest import SymbolNode

GRAMMAR_FILE = Path(__file__).with_name("grammar.lark")
#: most readings kept per node while expanding the parse forest (a bound on pathological input)
MAX_READINGS = 64
#: longest utterance parsed, in tokens (longer ones are refused before parsing)
MAX_TOKENS = 80

_NUMBER_WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
                 "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "once": 1,
                 "twice": 2, "thrice": 3}


# --------------------------------------------------------------------------- values


@dataclass(frozen=True)
class CondSpec:
    """A condition as said: ``predicate`` is sees | present | door_open | in_zone | holding |
    unknown; ``subject`` a person, door or object; ``zone`` where an object is; ``text`` the
    words as said."""

    predicate: str
    subject: str = ""
    negated: bool = False
    zone: str = ""
    text: str = ""

    def flipped(self) -> CondSpec:
        return replace(self, negated=not self.negated)


@dataclass(frozen=True)
class Clause:
    """One command of a reading.

    ``kind`` is one of: yes, no, teach, teach_observe, todolist, describe, repeat, where,
    thanks, understood, come_here, help, if, while, meanwhile, otherwise, after_that,
    before, exit, fail, action, correct. ``words`` holds an action's free text as said
    (``gerund`` when it followed "before"), ``label`` an opener's or describe's name,
    ``cond`` the condition of if/while/meanwhile, ``count`` how often an action repeats,
    ``inner`` the corrected command of ``correct``.
    """

    kind: str
    words: str = ""
    label: str = ""
    cond: CondSpec | None = None
    count: int = 1
    inner: tuple = ()
    gerund: bool = False
    text: str = ""


# --------------------------------------------------------------------------- tokenising

_QUOTE_CHARS = str.maketrans({"\u2018": "'", "\u2019": "'", "\u201c": '"', "\u201d": '"',
                              "\u00b4": "'", "`": "'"})
_TOKEN = re.compile(r"""
    (?P<coord>\(\s*-?\d+(?:\.\d+)?\s*[,\s]\s*-?\d+(?:\.\d+)?\s*\)
              | -?\d+(?:\.\d+)?\s*,\s*-?\d+(?:\.\d+)?)
  | (?P<number>-?\d+(?:\.\d+)?(?![\w']))
  | (?P<word>[^\W_][\w'\-]*)
  | (?P<comma>,)
  | (?P<stop>[.;!?:]+)
  | (?P<other>\S)
""", re.X)


_TIMES_X = re.compile(r"(\d{1,3})x|x(\d{1,3})")
_LEXABLE = re.compile(r"^[a-z\u00c0-\u024f][a-z0-9\u00c0-\u024f'\-_]*$")


@dataclass(frozen=True)
class Tok:
    norm: str  # what the grammar sees
    start: int  # span in the tidied text
    end: int


def _quotations(text: str) -> list[tuple[int, int]]:
    """Spans of quotations ("..." anywhere, '...' opened at a word start and closed at a word
    end); an unclosed quote is no quotation."""
    spans, i, n = [], 0, len(text)
    while i < n:
        ch = text[i]
        if ch == '"' or (ch == "'" and (i == 0 or not text[i - 1].isalnum())):
            j = i + 1
            while j < n:
                if text[j] == ch and (ch == '"' or j + 1 == n or not text[j + 1].isalnum()):
                    break
                j += 1
            if j < n and j > i + 1:
                spans.append((i, j + 1))
                i = j + 1
                continue
        i += 1
    return spans


def tidy(text: str) -> str:
    """Whitespace collapsed, curly quotes straightened, quotes around the whole utterance (as
    the paper's transcripts print every line) dropped."""
    s = " ".join(str(text).translate(_QUOTE_CHARS).split())
    while len(s) >= 2 and s[0] == s[-1] == '"' and s.count('"') == 2:
        s = s[1:-1].strip()
    return s


def tokenize(text: str) -> tuple[str, list[Tok]]:
    """The tidied text and its tokens (see ``grammar.lark``'s header)."""
    s = tidy(text)
    quotes = _quotations(s)
    toks: list[Tok] = []
    pos = 0
    for qs, qe in quotes + [(len(s), len(s))]:
        for m in _TOKEN.finditer(s, pos, qs):
            kind = m.lastgroup
            if kind == "other":
                continue
            raw = m.group()
            if raw in (",", ":") and toks and toks[-1].norm == "say":
                continue  # "Say, 'hello there'", "say: hello there": what follows is said
            norm = {"coord": "\x00coord", "comma": ",", "stop": "."}.get(kind, raw.casefold())
            times = _TIMES_X.fullmatch(norm) if kind == "word" else None
            if times:  # "3x", "x3": three times
                toks.append(Tok(times.group(1) or times.group(2), m.start(), m.end()))
                toks.append(Tok("times", m.start(), m.end()))
                continue
            if kind == "word" and (norm[0].isdigit() or not _LEXABLE.match(norm)):
                norm = "w" + re.sub(r"[^a-z0-9'\-_]", "", norm)  # still a WORD, never a keyword
            toks.append(Tok(norm, m.start(), m.end()))
        if qs < len(s):
            toks.append(Tok("\x00quote", qs, qe))
        pos = qe
    return s, _split_is(toks)


#: words a condition goes on with after "X's" ("Kevin's here", "the door's open", "there's a
#: cup on the table"): there, "X's" is "X is"
_AFTER_IS = frozenset({"here", "there", "around", "present", "nearby", "back", "not", "no",
                       "in", "on", "at", "inside", "gone", "left", "open", "opened", "closed",
                       "shut", "locked", "ajar", "empty", "clear", "visible", "holding", "with",
                       "a", "an", "some", "any", "nothing", "something", "still"})


def _split_is(toks: list[Tok]) -> list[Tok]:
    """"Kevin's here" -> "kevin" "is" "here" (what the grammar sees; the words said are the
    text's, so a label or a quotation keeps its "'s"). A keyword with 's ("that's", "let's")
    stays whole, and so does a possessive ("Kevin's office")."""
    out: list[Tok] = []
    for n, t in enumerate(toks):
        nxt = toks[n + 1].norm if n + 1 < len(toks) else ""
        if (t.norm.endswith("'s") and len(t.norm) > 2 and nxt in _AFTER_IS
                and t.norm not in keywords()):
            out.append(Tok(t.norm[:-2], t.start, t.end - 2))
            out.append(Tok("is", t.end - 2, t.end))
        else:
            out.append(t)
    return out


def _normal_form(toks: list[Tok]) -> tuple[str, dict[int, int]]:
    parts, where, at = [], {}, 0
    for i, t in enumerate(toks):
        word = {"\x00quote": f"«{i}»", "\x00coord": f"⟨{i}⟩"}.get(t.norm, t.norm)
        where[at] = i
        parts.append(word)
        at += len(word) + 1
    return " ".join(parts), where


# --------------------------------------------------------------------------- the parser


@functools.lru_cache(maxsize=2)
def grammar_text(lenient: bool = False) -> str:
    """``grammar.lark`` as lark reads it; ``lenient`` keeps ``unknown_cond`` (any words after
    "if"), which only the second pass uses, to say which condition was not understood."""
    src = GRAMMAR_FILE.read_text(encoding="utf-8")
    if not lenient:
        src = src.replace(" | unknown_cond", "")
    return src


@functools.lru_cache(maxsize=1)
def keywords() -> frozenset[str]:
    """Every literal word of the grammar (the lexer gives each its own token type)."""
    body = re.sub(r"//[^\n]*", "", GRAMMAR_FILE.read_text(encoding="utf-8"))
    return frozenset(re.findall(r'"([a-z][a-z\'\-]*)"', body))


@functools.lru_cache(maxsize=4)
def parser(start: str = "start", lenient: bool = False) -> Lark:
    """The Earley parser (basic lexer, every reading kept).

    The basic lexer gives a keyword ("if", "say", ...) its own token type, so a WORD in the
    grammar would not match it; free text must hold keywords too. Listing every keyword as an
    alternative of a ``word`` rule makes the parser predict hundreds of items at each word, so
    instead the parser's terminal matcher is widened: the terminal WORD matches a keyword's
    token as well (lark's ``earley.Parser.term_matcher``, read at each parse).
    """
    lark = Lark(grammar_text(lenient), start=start, parser="earley", lexer="basic",
                ambiguity="explicit", keep_all_tokens=True, maybe_placeholders=False,
                ordered_sets=False)
    kw_types = {t.name for t in lark.terminals
                if t.pattern.type == "str" and t.pattern.value[:1].isalpha()}

    def match(term, token) -> bool:
        return term.name == token.type or (term.name == "WORD" and token.type in kw_types)

    lark.parser.parser.term_matcher = match
    _intern_symbols(lark.parser.parser, lark.rules)
    return lark


class _Sym:
    """Mixed into lark's symbol classes for the symbols of our compiled grammar, one object
    per symbol: equality is identity and the hash the object's own, both C slots. lark's
    Earley compares and hashes symbols at every item (the completer's column scan, every set
    and dict of items); its ``Symbol.__eq__`` and ``__hash__`` are Python methods over names
    that are lark ``Token`` objects with a Python ``__eq__`` of their own, ~40 % of a parse."""

    __slots__ = ()
    __eq__ = object.__eq__
    __ne__ = object.__ne__
    __hash__ = object.__hash__


class _NonTerminal(_Sym, NonTerminal):
    __slots__ = ()


class _Rule(_Sym, Rule):
    """A rule of our compiled grammar: one object per rule, so identity is equality."""

    __slots__ = ()


class _Terminal(_Sym, Terminal):
    __slots__ = ()


def _intern_symbols(engine, rules) -> None:
    """Replace every symbol of ``rules`` and of the Earley ``engine``'s tables by one
    :class:`_Sym` per name, in place. A symbol made elsewhere (``NonTerminal(start)`` in
    lark's ``earley.Parser.parse``) no longer hashes like ours: :class:`_Predictions` looks
    it up by name."""
    canon: dict[tuple[bool, str], Symbol] = {}

    def one(sym: Symbol) -> Symbol:
        key = (sym.is_term, str(sym.name))
        got = canon.get(key)
        if got is None:
            got = (_Terminal(key[1], sym.filter_out) if sym.is_term else _NonTerminal(key[1]))
            canon[key] = got
        return got

    for rule in {id(r): r for r in [*rules, *(r for rs in engine.predictions.values()
                                              for r in rs)]}.values():
        rule.origin = one(rule.origin)
        rule.expansion = [one(s) for s in rule.expansion]
        rule.__class__ = _Rule
    engine.predictions = _Predictions({one(k): v for k, v in engine.predictions.items()},
                                      None, canon)
    for name in ("TERMINALS", "NON_TERMINALS", "NULLABLE"):
        setattr(engine, name, {one(s) for s in getattr(engine, name)})


_NUMBER = re.compile(r"-?\d+(\.\d+)?$")


class Pruner:
    """The Earley parser of one grammar restricted, for one sentence, to the rules that can
    take part in a parse of it.

    Free text may hold any keyword, so the full grammar predicts hundreds of items at every
    word (each keyword can start a structure, and a WORD can be any keyword); most of them
    are for phrases whose keywords the sentence does not hold ("describe", "repeat that",
    "to-do list" in "say hi three times"). A rule whose expansion holds a terminal other than
    WORD can complete only where the sentence holds a token of that terminal's type (the
    widened matcher lets WORD match a keyword, never a keyword terminal match anything but
    itself), and a rule needing a nonterminal that has no such rule left cannot complete
    either. Leaving those rules out of the predictor changes no complete derivation, so the
    parse forest -- and every reading -- is exactly the full parser's
    (``tests/reasoning/test_grammar.py`` holds the two against each other on the corpus),
    with a fraction of the Earley items.
    """

    def __init__(self, lark: Lark) -> None:
        self.lark = lark
        self.earley = lark.parser.parser
        rules = list(lark.rules)
        #: per rule: the terminals it needs (WORD matches any word: never needed), and how
        #: many distinct nonterminals it waits on
        self.need = {r: frozenset(s.name for s in r.expansion if s.is_term and s.name != "WORD")
                     for r in rules}
        self.waits = {r: len({s.name for s in r.expansion if not s.is_term}) for r in rules}
        self.used_by: dict[str, list] = {}
        for r in rules:
            for name in {s.name for s in r.expansion if not s.is_term}:
                self.used_by.setdefault(name, []).append(r)
        #: a keyword's token type (the basic lexer types a whole word equal to a keyword so)
        self.keyword_type = {t.pattern.value: t.name for t in lark.terminals
                             if t.pattern.type == "str"}

    def viable(self, present: frozenset[str]) -> set:
        """The rules that can complete on input holding exactly the token types ``present``
        (a worklist over the productive nonterminals, linear in the grammar's size)."""
        waits = {r: n for r, n in self.waits.items() if self.need[r] <= present}
        work = [r for r, n in waits.items() if n == 0]
        ok, productive = set(), set()
        while work:
            r = work.pop()
            ok.add(r)
            origin = r.origin.name
            if origin in productive:
                continue
            productive.add(origin)
            for user in self.used_by.get(origin, ()):
                if user in waits:
                    waits[user] -= 1
                    if waits[user] == 0:
                        work.append(user)
        return ok

    def token_type(self, word: str) -> str:
        """The type the lexer gives ``word`` of :func:`_normal_form`'s output (the lexer
        itself is not asked: ``Lark.lex`` builds a new lexer per call)."""
        if word in self.keyword_type:
            return self.keyword_type[word]
        if word[:1] == "«":
            return "QUOTED"
        if word[:1] == "⟨":
            return "COORD"
        return "NUMBER" if _NUMBER.match(word) else "WORD"

    def forest(self, normal: str, start: str, prune: bool = True):
        """The root of the shared packed parse forest of ``normal`` (lark's SPPF: no trees are
        built, :class:`_Interp` reads the forest itself), parsed with the rules ``normal`` can
        use only, or with the whole grammar when not ``prune``."""
        # the tokens as lark's basic lexer would make them, without it: it matches every word
        # against one alternation of all the keywords (~40 us a word), where a dict will do
        tokens, at = [], 0
        for word in normal.split(" "):
            tokens.append(Token(self.token_type(word), word, at, 1, at + 1))
            at += len(word) + 1
        earley = copy.copy(self.earley)
        earley.Tree = None  # lark's Earley then returns the forest's root
        if prune:
            full = self.earley.predictions
            earley.predictions = _Predictions(
                full.full, self.viable(frozenset(t.type for t in tokens)), full.canon)
        return earley.parse(_Stream(tokens), start)


class _Stream:
    """Tokens made beforehand, as lark's Earley asks a lexer for them."""

    def __init__(self, tokens: list[Token]) -> None:
        self.tokens = tokens

    def lex(self, expects):
        return iter(self.tokens)


class _Predictions(dict):
    """The predictor's table (nonterminal -> rules to predict), filled lazily from ``full``:
    the rules in ``ok`` only (all when ``ok`` is None); a symbol not of the grammar's own
    (:func:`_intern_symbols`) is looked up by name in ``canon``."""

    def __init__(self, full: dict, ok: set | None, canon: dict) -> None:
        super().__init__()
        self.full, self.ok, self.canon = full, ok, canon

    def __missing__(self, symbol):
        rules = self.full.get(symbol)
        if rules is None:
            rules = self.full[self.canon[(symbol.is_term, str(symbol.name))]]
        if self.ok is not None:
            rules = [r for r in rules if r in self.ok]
        self[symbol] = rules
        return rules


@functools.lru_cache(maxsize=4)
def pruner(start: str = "start", lenient: bool = False) -> Pruner:
    """The :class:`Pruner` of :func:`parser` (built once per grammar)."""
    return Pruner(parser(start, lenient))


def warm() -> None:
    """Build the parsers (strict, lenient, condition-only), their pruners and the fixed
    phrases now rather than at the first utterance that needs each (~0.2 s apiece): the
    service calls it in a thread as it starts."""
    for start, lenient in (("start", False), ("start", True), ("cond", False)):
        pruner(start, lenient)
    fixed_phrases()


class ParseFailure(ValueError):
    """The utterance is not a sentence of the teaching language."""


# --------------------------------------------------------------------------- readings


class _Node(Tree):
    """One derivation of a rule as :class:`_Interp` hands it to a handler (and the value of a
    rule without one): a lark ``Tree`` of the values below it, with the tokens it spans,
    ``start`` (inclusive) to ``end`` (exclusive), read off the forest."""

    def __init__(self, data, children, start: int, end: int) -> None:
        super().__init__(data, children)
        self.start, self.end = start, end


def _ordered(sym) -> list:
    """The derivations of a forest node in lark's order (by rule), ties -- one rule split at
    different tokens -- by where the split falls, so the readings come in the same order in
    every process (lark keeps them in a set)."""
    return sorted(sym.children, key=lambda p: (p.sort_key, p.start))


class _Interp:
    """Turns the parse forest into distinct readings (values), bottom up, deduplicated.

    It reads lark's shared packed parse forest itself rather than the trees lark would build
    from it (``ambiguity="explicit"``): a node of the forest -- one symbol over one span of
    tokens -- is read once however many derivations share it, where the trees repeat it in
    every one (the trees and their reading were ~60 % of a parse). A rule's handler
    (``r_<rule>``) gets each derivation's node and its children's values; inlined rules
    (``_name``, and lark's ``__name_plus_N`` of ``x+``) are spliced into their parent, as
    lark's tree builder does."""

    def __init__(self, text: str, toks: list[Tok], where: dict[int, int]) -> None:
        self.text, self.toks, self.where = text, toks, where
        self._memo: dict[int, list] = {}  # id(complete forest node) -> its values
        self._seqs: dict[int, list] = {}  # id(unfolded forest node) -> its child sequences

    # spans -------------------------------------------------------------
    def span(self, node) -> tuple[int, int]:
        """First and last token index of ``node`` (``(0, -1)`` when it spans none)."""
        if isinstance(node, _Node):
            return (node.start, node.end - 1) if node.end > node.start else (0, -1)
        i = self.where.get(node.start_pos)  # a Token
        return (i, i) if i is not None else (0, -1)

    def said(self, node) -> str:
        a, b = self.span(node)
        if b < a:
            return ""
        return self.text[self.toks[a].start:self.toks[b].end]

    def norm(self, node) -> str:
        a, b = self.span(node)
        return " ".join(self.toks[i].norm for i in range(a, b + 1))

    # forest --------------------------------------------------------------
    def values(self, sym) -> list:
        """The distinct values of a complete forest node, at most :data:`MAX_READINGS`."""
        got = self._memo.get(id(sym))
        if got is not None:
            return got
        self._memo[id(sym)] = []  # a cycle in the forest (A =>+ A) adds nothing
        out: list = []
        seen: set = set()
        for packed in _ordered(sym):
            name = packed.rule.alias or packed.rule.origin.name
            handler = getattr(self, "r_" + name, None)
            for seq in self._sequences(packed):
                combos: list[list] = [[]]
                for child in seq:
                    vs = self.values(child) if isinstance(child, SymbolNode) else [child.token]
                    combos = [c + [v] for c in combos for v in vs][:MAX_READINGS]
                for kids in combos:
                    node = _Node(name, kids, sym.start, sym.end)
                    for v in (handler(node, kids) if handler is not None else (node,)):
                        if v not in seen:
                            seen.add(v)
                            out.append(v)
                if len(out) >= MAX_READINGS:
                    break
        out = out[:MAX_READINGS]
        self._memo[id(sym)] = out
        return out

    def _sequences(self, packed) -> list[list]:
        """The children of the rule ``packed`` derives, as lists of forest nodes (one list per
        way the binarised forest and the inlined rules below it can be read)."""
        lefts, rights = self._unfold(packed.left), self._unfold(packed.right)
        return [a + b for a in lefts for b in rights][:MAX_READINGS]

    def _unfold(self, node) -> list[list]:
        """``node`` as the children it stands for: an intermediate node (a rule's first
        symbols) or an inlined rule unfolds into its sequences, anything else is itself."""
        if node is None:
            return [[]]
        if isinstance(node, SymbolNode) and (node.is_intermediate or node.s.name[0] == "_"):
            got = self._seqs.get(id(node))
            if got is None:
                self._seqs[id(node)] = got = []  # (a cycle reads as nothing)
                for p in _ordered(node):
                    got.extend(self._sequences(p))
                got = got[:MAX_READINGS]
                self._seqs[id(node)] = got
            return got
        return [[node]]

    # helpers -------------------------------------------------------------
    @staticmethod
    def _trees(kids, name=None):
        """Subtrees named ``name`` among ``kids`` or inside them (first found first)."""
        out = []
        for k in kids:
            if not isinstance(k, Tree):
                continue
            if name is None or k.data == name:
                out.append(k)
            elif name is not None:
                out.extend(k.find_data(name))
        return out

    @staticmethod
    def _of(kids, cls):
        return [k for k in kids if isinstance(k, cls)]

    # top level -------------------------------------------------------------
    def r_start(self, node, kids):
        seqs = [k for k in kids if isinstance(k, tuple)]
        yield seqs[0] if seqs else ()

    def r_yes_no(self, node, kids):
        yield tuple(k for k in kids if isinstance(k, tuple))[0]

    def r_yes(self, node, kids):
        yield (Clause("yes", text=self.said(node)),)

    def r_no(self, node, kids):
        yield (Clause("no", text=self.said(node)),)

    def r_yes_twice(self, node, kids):
        yield (Clause("yes", text=self.said(node)),)

    def r_no_twice(self, node, kids):
        yield (Clause("no", text=self.said(node)),)

    def r_opener(self, node, kids):
        yield next(k for k in kids if isinstance(k, tuple))

    def _label(self, kids) -> str:
        lab = self._trees(kids, "label")
        return self.said(lab[0]) if lab else ""

    def r_label(self, node, kids):
        yield node

    def r_teach(self, node, kids):
        yield (Clause("teach", label=self._label(kids), text=self.said(node)),)

    def r_teach_observe(self, node, kids):
        yield (Clause("teach_observe", label=self._label(kids), text=self.said(node)),)

    def r_todolist(self, node, kids):
        yield (Clause("todolist", label=self._label(kids), text=self.said(node)),)

    # sequences -------------------------------------------------------------
    def r_command_seq(self, node, kids):
        parts: list[list[Clause]] = []
        gerund = swap = False
        for k in kids:
            if isinstance(k, str) and k == "before":
                parts.append([Clause("before", text="before")])
                gerund = True
            elif isinstance(k, str) and k == "before_that":
                swap = True  # "A, and before that B": B goes before A
            elif isinstance(k, tuple):
                part = list(k)
                if gerund:
                    for n, c in enumerate(part):
                        if c.kind == "action":
                            part[n] = replace(c, gerund=True)
                            break
                        if c.kind not in ("before",):
                            break
                gerund = False
                if swap and parts:
                    parts.insert(len(parts) - 1, part)
                else:
                    parts.append(part)
                swap = False
        yield tuple(c for p in parts for c in p)

    def r_instead(self, node, kids):
        inner = next(k for k in kids if isinstance(k, tuple))
        yield (Clause("correct", inner=inner, text=self.said(node)),)

    def r_joint(self, node, kids):
        for k in kids:
            if isinstance(k, tuple):  # an otherwise joint
                yield k
                return
        if "before_that" in kids:
            yield "before_that"
            return
        yield "before" if self._trees(kids, "before_joint") or "before" in kids else "then"

    def r_otherwise_joint(self, node, kids):
        yield (Clause("otherwise", text="otherwise"),)

    def r_before_joint(self, node, kids):
        yield "before"

    def r_before_that_joint(self, node, kids):
        yield "before_that"

    def r_part(self, node, kids):
        out: list[Clause] = []
        for k in kids:
            if isinstance(k, tuple):
                out.extend(k)
        yield tuple(out)

    def r_head(self, node, kids):
        yield next((k for k in kids if isinstance(k, tuple)), ())

    def r_order_word(self, node, kids):
        yield ()

    def r_flow_word(self, node, kids):
        yield next(k for k in kids if isinstance(k, tuple))

    def r_before_clause(self, node, kids):
        acts = [k for k in kids if isinstance(k, Clause)]
        if acts and acts[0].words.casefold() in ("that", "this"):
            return  # "Before that, ...": before_that_alone
        items = [k for k in kids if isinstance(k, tuple)]
        yield tuple(items[0]) + (Clause("before", text="before"), replace(acts[0], gerund=True))

    def r_before_that_alone(self, node, kids):
        item = next(k for k in kids if isinstance(k, tuple))
        yield (Clause("before_that", text=self.said(node)),) + tuple(item)

    def r_item(self, node, kids):
        k = kids[0]
        yield k if isinstance(k, tuple) else (k,)

    # flow ----------------------------------------------------------------
    def _cond(self, kids) -> CondSpec:
        return next(k for k in kids if isinstance(k, CondSpec))

    def r_cond_head(self, node, kids):
        yield next(k for k in kids if isinstance(k, tuple))

    def r_if_head(self, node, kids):
        yield (Clause("if", cond=self._cond(kids), text=self.said(node)),)

    def r_unless_head(self, node, kids):
        yield (Clause("if", cond=self._cond(kids).flipped(), text=self.said(node)),)

    def r_while_head(self, node, kids):
        yield (Clause("while", cond=self._cond(kids), text=self.said(node)),)

    def r_until_head(self, node, kids):
        yield (Clause("while", cond=self._cond(kids).flipped(), text=self.said(node)),)

    def r_whenever_head(self, node, kids):
        yield (Clause("meanwhile", cond=self._cond(kids), text=self.said(node)),)

    def r_when_head(self, node, kids):
        c = self._cond(kids)
        yield (Clause("if", cond=c, text=self.said(node)),)
        yield (Clause("meanwhile", cond=c, text=self.said(node)),)

    def r_otherwise(self, node, kids):
        yield (Clause("otherwise", text=self.said(node)),)

    def r_after_that(self, node, kids):
        yield (Clause("after_that", text=self.said(node)),)

    def r_flow(self, node, kids):
        yield next(k for k in kids if isinstance(k, tuple))

    def r_exit_task(self, node, kids):
        yield (Clause("exit", text=self.said(node)),)

    def r_fail_task(self, node, kids):
        yield (Clause("fail", text=self.said(node)),)

    def r_before_word(self, node, kids):
        yield (Clause("before", text="before"),)

    # special -------------------------------------------------------------
    def r_special(self, node, kids):
        yield next(k for k in kids if isinstance(k, tuple))

    def r_describe(self, node, kids):
        lab = self._trees(kids, "label")
        if lab and self.norm(lab[0]).split()[-1:] == ["please"]:
            return  # "describe T please": the please is the special's, not T's
        yield (Clause("describe", label=self._label(kids), text=self.said(node)),)

    def _plain(self, name):
        def handler(node, kids):
            yield (Clause(name, text=self.said(node)),)
        return handler

    def __getattr__(self, name):
        if name.startswith("r_") and name[2:] in ("repeat", "where", "thanks", "understood",
                                                  "come_here", "help"):
            return self._plain(name[2:])
        raise AttributeError(name)

    def r_correction(self, node, kids):
        inner = next(k for k in kids if isinstance(k, tuple))
        yield (Clause("correct", inner=inner, text=self.said(node)),)

    # counted and postfix ---------------------------------------------------
    def r_count(self, node, kids):
        words = self.norm(node).split()
        if "or" in words or words[:1] == ["a"]:
            yield 0  # "two or three times", "a few times": no number; the robot asks
            return
        n = words[0]
        yield int(float(n)) if n[:1].isdigit() else _NUMBER_WORDS.get(n, 1)

    def r_number_word(self, node, kids):
        yield node

    def r_again(self, node, kids):
        n = next((k for k in kids if isinstance(k, int) and not isinstance(k, bool)), 1)
        yield (Clause("again", count=n, text=self.said(node)),)

    def r_counted(self, node, kids):
        act = self._of(kids, Clause)[0]
        n = next(k for k in kids if isinstance(k, int) and not isinstance(k, bool))
        yield (replace(act, count=n),)

    def r_postfix_if(self, node, kids):
        act, c = self._of(kids, Clause)[0], self._cond(kids)
        yield (Clause("if", cond=c, text="if " + c.text), act, Clause("before", text=""))

    def r_postfix_unless(self, node, kids):
        act, c = self._of(kids, Clause)[0], self._cond(kids)
        yield (Clause("if", cond=c.flipped(), text="unless " + c.text), act,
               Clause("before", text=""))

    def r_postfix_until(self, node, kids):
        act, c = self._of(kids, Clause)[0], self._cond(kids)
        yield (Clause("while", cond=c.flipped(), text="until " + c.text), act,
               Clause("after_that", text=""))

    def r_postfix_keep_until(self, node, kids):
        # "keep driving around the lab until C": the gerund names the activity by its verb
        for (loop, act, end) in self.r_postfix_until(node, kids):
            yield (loop, replace(act, gerund=True), end)

    def r_postfix_while(self, node, kids):
        act, c = self._of(kids, Clause)[0], self._cond(kids)
        yield (Clause("while", cond=c, text="while " + c.text), act,
               Clause("after_that", text=""))

    def r_postfix_whenever(self, node, kids):
        act, c = self._of(kids, Clause)[0], self._cond(kids)
        yield (Clause("meanwhile", cond=c, text="whenever " + c.text), act)

    def r_action(self, node, kids):
        words = self._trees(kids, "words")
        yield Clause("action", words=self.said(words[0]), text=self.said(node))

    def r_words(self, node, kids):
        yield node

    # conditions ------------------------------------------------------------
    def r_cond(self, node, kids):
        c = next(k for k in kids if isinstance(k, CondSpec))
        yield replace(c, text=self.said(node))

    def _who(self, kids) -> str:
        t = self._trees(kids, "who")
        return self.said(t[0]) if t else "someone"

    def _joins(self, node) -> bool:
        """Whether a name, object or zone would swallow a word that joins commands ("if you
        see Kevin then say hi": the person is Kevin, not "Kevin then")."""
        return any(w in _JOINERS for w in self.norm(node).split())

    def r_who(self, node, kids):
        if not self._joins(node):
            yield node

    def r_sees(self, node, kids):
        yield CondSpec("sees", self._who(kids))

    def r_not_sees(self, node, kids):
        yield CondSpec("sees", self._who(kids), True)

    def r_sees_someone(self, node, kids):
        yield CondSpec("sees", "someone")

    def r_present(self, node, kids):
        yield CondSpec("present", self._who(kids))

    def r_absent(self, node, kids):
        yield CondSpec("present", self._who(kids), True)

    def r_absent_all(self, node, kids):
        yield CondSpec("present", "someone", True)

    def _door(self, node) -> str:
        words = self.norm(node).split()
        at = words.index("door")
        name = [w for w in words[:at] if w not in ("the", "a", "an")]
        return " ".join(name + ["door"]) if name else "door"

    def _open_word(self, kids) -> bool:
        st = self._trees(kids, "door_state")
        return self.norm(st[0]) in ("open", "opened", "ajar") if st else True

    def r_door_is(self, node, kids):
        yield CondSpec("door_open", self._door(node), not self._open_word(kids))

    def r_door_is_not(self, node, kids):
        yield CondSpec("door_open", self._door(node), self._open_word(kids))

    def r_door_opens(self, node, kids):
        yield CondSpec("door_open", self._door(node))

    def r_door_closes(self, node, kids):
        yield CondSpec("door_open", self._door(node), True)

    def r_door_state(self, node, kids):
        yield node

    def _thing(self, kids) -> tuple[str, bool]:
        """The object a condition names and whether the words deny it ("no dishes",
        "nothing")."""
        t = self._trees(kids, "thing")
        if not t:
            return "anything", False
        words = [w for w in self.norm(t[0]).split()
                 if w not in ("the", "a", "an", "your", "any", "some")]
        if words in (["nothing"], ["no", "thing"]):
            return "anything", True
        if words and words[0] == "no" and len(words) > 1:
            return " ".join(words[1:]), True
        if words in (["something"], ["anything"]):
            return "anything", False
        return " ".join(words), False

    def _zone(self, kids) -> str:
        z = self._trees(kids, "zone")
        return self.norm(z[0]) if z else ""

    def r_thing(self, node, kids):
        if not self._joins(node):
            yield node

    def r_zone(self, node, kids):
        if not self._joins(node):
            yield node

    def r_zone_np(self, node, kids):  # so that r_zone is asked about the words inside
        yield node

    def r_zone_pp(self, node, kids):
        yield node

    def _named(self, kids) -> bool:
        """Whether the subject of a zone condition is a person's name, said with a capital and
        no article ("Kevin is in the office"): people are seen, not found in zones, so that
        is no zone condition (it is "Kevin is in the lab"'s presence, or nothing the robot can
        check)."""
        t = self._trees(kids, "thing")
        said = self.said(t[0]) if t else ""
        first = said.split()[0] if said else ""
        return (first[:1].isupper() and not first.isupper()
                and first.casefold() not in ("the", "a", "an", "your", "any", "some"))

    def r_in_zone(self, node, kids):
        if self._named(kids):
            return
        thing, denied = self._thing(kids)
        yield CondSpec("in_zone", thing, False != denied, self._zone(kids))

    def r_not_in_zone(self, node, kids):
        if self._named(kids):
            return
        thing, denied = self._thing(kids)
        yield CondSpec("in_zone", thing, True != denied, self._zone(kids))

    def r_zone_has(self, node, kids):
        thing, denied = self._thing(kids)
        yield CondSpec("in_zone", thing, False != denied, self._zone(kids))

    def r_zone_has_not(self, node, kids):
        thing, denied = self._thing(kids)
        yield CondSpec("in_zone", thing, True != denied, self._zone(kids))

    def r_zone_empty(self, node, kids):
        yield CondSpec("in_zone", "anything", True, self._zone(kids))

    def r_zone_not_empty(self, node, kids):
        yield CondSpec("in_zone", "anything", False, self._zone(kids))

    def r_holding(self, node, kids):
        thing, denied = self._thing(kids)
        yield CondSpec("holding", thing, denied)

    def r_not_holding(self, node, kids):
        thing, denied = self._thing(kids)
        yield CondSpec("holding", thing, not denied)

    def r_holding_nothing(self, node, kids):
        yield CondSpec("holding", "anything", True)

    def r_unknown_cond(self, node, kids):
        yield CondSpec("unknown")


#: words that join commands, never part of a name, an object or a zone in a condition
_JOINERS = frozenset({"then", "and", "please", "otherwise", "else", "before", "next", "finally",
                      "lastly", "twice", "thrice", "once", "first", "after", "afterwards",
                      "unless", "until", "while", "if", "or", "also"})

_COND_START = re.compile(r"\b(?:if|unless|while|until|till|when|whenever|meanwhile|as long as|"
                         r"in case|every time|each time|any time|provided|assuming)\b", re.I)


def readings(text: str, start: str = "start", lenient: bool = False, prune: bool = True
             ) -> list[tuple]:
    """Every distinct reading of ``text``: a list of tuples of :class:`Clause` (for
    ``start="cond"``, a list of :class:`CondSpec`). Raises :class:`ParseFailure` when the
    words are not a sentence of the grammar. ``prune=False`` parses with the whole grammar
    (the reference :class:`Pruner` is tested against; same readings, several times slower).

    Sentences (cut at . ; ! ? outside quotations) are parsed one at a time -- no rule spans a
    sentence end -- and their readings combined; a sentence's readings depend on its words
    only, so they are kept in a cache.
    """
    s, toks = tokenize(text)
    if not toks:
        raise ParseFailure("nothing to parse")
    if len(toks) > MAX_TOKENS:
        raise ParseFailure(f"more than {MAX_TOKENS} words")
    if start != "start":
        return list(parse_sentence(s, start, lenient, prune=prune))
    sentences, begin = [], None
    for t in toks:
        if t.norm == ".":
            if begin is not None:
                sentences.append(s[begin:t.start])
            begin = None
        elif begin is None:
            begin = t.start
    if begin is not None:
        sentences.append(s[begin:])
    combos: list[tuple] = [()]
    for sentence in sentences:
        # the lenient grammar is slower: only where a condition may start
        loose = lenient and bool(_COND_START.search(sentence))
        options = parse_sentence(sentence, start, loose, prune=prune)
        combos = [c + o for c in combos for o in options][:MAX_READINGS]
    return combos


#: the grammar's rules whose every sentence is a fixed phrase (Table II's special commands,
#: answers, the flow words of Table I): a sentence that is exactly one of them needs no parse
FIXED = {"yes": "yes", "no": "no", "thanks": "thanks", "understood": "understood",
         "repeat": "repeat", "where": "where", "come_here": "come_here", "help": "help",
         "otherwise": "otherwise", "after_that": "after_that", "exit_task": "exit",
         "fail_task": "fail", "before_word": "before"}
_MAX_FIXED = 5000


@functools.lru_cache(maxsize=1)
def fixed_phrases() -> dict[str, str]:
    """Every sentence of the :data:`FIXED` rules (their language, enumerated from the
    compiled grammar) -> the command it is. Fig. 4's Speech Parser checks special commands
    first; so does :func:`readings` -- without the Earley parser, which would also find the
    (losing) reading of the words as an unknown activity. ``tests/reasoning/test_grammar.py``
    holds every phrase against the parser."""
    lark = parser()
    by_origin: dict[str, list] = {}
    for r in lark.rules:
        by_origin.setdefault(str(r.origin.name), []).append(r.expansion)
    values = {t.name: t.pattern.value for t in lark.terminals if t.pattern.type == "str"}

    @functools.lru_cache(maxsize=None)
    def language(symbol: str) -> tuple | None:
        if symbol in values:
            return (values[symbol],)
        if symbol not in by_origin:
            return None  # WORD, NUMBER, ...: not a fixed phrase
        out: set[str] = set()
        for expansion in by_origin[symbol]:
            combos = [""]
            for sym in expansion:
                lang = language(str(sym.name))
                if lang is None:
                    return None
                combos = [f"{c} {w}".strip() for c in combos for w in lang]
                if len(combos) > _MAX_FIXED:
                    return None
            out.update(combos)
        return tuple(sorted(out))

    table: dict[str, str] = {}
    for rule, kind in FIXED.items():
        for phrase in language(rule) or ():
            table.setdefault(phrase, kind)
    return table


@functools.lru_cache(maxsize=4096)
def parse_sentence(sentence: str, start: str = "start", lenient: bool = False,
                   fast: bool = True, prune: bool = True) -> tuple:
    """The readings of one sentence (no STOP inside); ``fast`` answers a fixed phrase from
    :func:`fixed_phrases` without parsing; ``prune`` parses with the rules the sentence can
    use only (:class:`Pruner`), else with the whole grammar."""
    s, toks = tokenize(sentence)
    if start == "start" and fast:
        words = [t.norm for t in toks]
        while words and words[-1] in (",", "."):
            words.pop()
        kind = fixed_phrases().get(" ".join(words))
        if kind is not None:
            return ((Clause(kind, text=s.strip(" ,.;:!?")),),)
    normal, where = _normal_form(toks)
    try:
        root = pruner(start, lenient).forest(normal, start, prune=prune)
    except LarkError as exc:
        raise ParseFailure(str(exc).splitlines()[0]) from None
    try:
        out = _Interp(s, toks, where).values(root)
    except (StopIteration, RuntimeError, IndexError, ValueError) as exc:  # a shape not foreseen
        raise ParseFailure(f"no reading of {sentence!r}: {exc}") from None
    return tuple(v for v in out if isinstance(v, (tuple, CondSpec)))


def phrases_by_kind() -> dict[str, list[str]]:
    """Example phrases the grammar accepts, grouped by kind (what "help" lists)."""
    return dict(HELP)


#: what "help" says, by kind; tests/reasoning/test_grammar.py parses every phrase
HELP: tuple[tuple[str, list[str]], ...] = (
    ("start teaching", ["When I say greet the visitor", "Let me show you what to do when I say "
                        "patrol the lab", "Let's learn to patrol the lab",
                        "I'll teach you how to clean up",
                        "Let's make a to-do list called chores"]),
    ("activities", ["go to the door", "say 'hello'", "ask Kevin to talk about the QRIOs",
                    "follow Paul", "come here", "say hi three times", "do that again"]),
    ("sequences", ["say hi then go to the door", "first go to the door, next say hi and "
                   "finally go to the AIBOs", "say 'Where is Kevin?' before looking for Paul",
                   "go to the door, then the QRIOs"]),
    ("conditions", ["if you see Kevin, say hi. Otherwise, say bye", "unless the door is open, "
                    "say the door is closed", "if the cup is on the table", "before"]),
    ("loops", ["while Kevin is not here", "until you see Paul", "after that"]),
    ("contingencies", ["meanwhile if you see someone", "whenever the door is open",
                       "if at any time you see Paul"]),
    ("ending a task", ["exit the task", "the task has failed", "thank you",
                       "is that understood?"]),
    ("corrections", ["no, I meant go to the QRIOs", "go to the AIBOs instead"]),
    ("questions", ["describe patrol the lab", "where was I?", "what did you say?", "help"]),
)

#: the condition kinds the robot can check, as the refusal of an unknown condition lists them
CONDITION_KINDS: tuple[str, ...] = (
    "you see NAME (or someone)", "NAME is here / there / around (or not)",
    "the door is open / closed", "the OBJECT is on / in the ZONE",
    "there are OBJECTS in the ZONE", "the ZONE is empty", "you are holding OBJECT",
)
