"""Rung-text parser: the Lark grammar in `rung.lark` plus a transformer to the `ast` nodes.

The grammar is LALR(1), so parsing is linear and iterative; only the tree transform recurses, and
nesting is bounded first so that no input can exhaust the stack. Every failure is a
`RungSyntaxError` carrying the 0-based column of the offending text.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import (
    LarkError,
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedInput,
    UnexpectedToken,
)

from softplc.core.datatypes import LINT, REAL_MAX
from softplc.core.resources import user_cache_dir
from softplc.language import ast

MAX_NESTING = 48  # brackets and parentheses; deeper text is rejected before parsing
MAX_RUNG_CHARS = 65536

_CANONICAL_OPS = {"||": "OR", "&&": "AND", "^^": "XOR", "!": "NOT"}


class RungSyntaxError(Exception):
    def __init__(self, message: str, col: int):
        super().__init__(message)
        self.message = message
        self.col = col


@lru_cache(maxsize=1)
def _lark() -> Lark:
    """The LALR parser of rung.lark. Building its tables takes about 0.1 s, so Lark keeps them in
    the user cache directory (it checks them against the grammar, its options and its version)."""
    grammar = (Path(__file__).with_name("rung.lark")).read_text(encoding="utf-8")
    folder = user_cache_dir()
    cache = str(folder / "rung-grammar.lark-cache") if folder is not None else False
    return Lark(grammar, parser="lalr", start=["rung", "tagref"], propagate_positions=True, cache=cache)


def _span(text: str, meta_or_tok) -> tuple[int, str]:
    if isinstance(meta_or_tok, Token):
        return meta_or_tok.start_pos, str(meta_or_tok)
    start, end = meta_or_tok.start_pos, meta_or_tok.end_pos
    return start, text[start:end]


def _shown(text: str, width: int = 24) -> str:
    """A literal for a message: quoted, a long one cut, with its digit count."""
    if len(text) <= width:
        return f"'{text}'"
    return f"'{text[:width]}...' ({sum(c.isalnum() for c in text.split('#')[-1])} digits)"  # after a 16#


def _parse_int(text: str, col: int, limit: int, what: str, why: str) -> int:
    """The value of decimal digits (with `_`), refused beyond `limit` before int() sees them
    (Python refuses to convert more than 4300 digits, with a message about its own settings)."""
    digits = text.replace("_", "").lstrip("0") or "0"
    if len(digits) > len(str(limit)) or int(digits) > limit:
        raise RungSyntaxError(f"{what} {_shown(text)} is out of range: {why}", col)
    return int(digits)


LINT_RANGE = f"LINT holds {LINT.min} to {LINT.max}"
MAX_BIT = 999_999_999  # bit numbers beyond a LINT's 63 are the reference's error ("bit 40 out of range 0..31")


@v_args(meta=True)
class _ToAst(Transformer):
    def __init__(self, text: str):
        super().__init__()
        self.src = text

    def _at(self, meta) -> tuple[int, str]:
        return _span(self.src, meta)

    def rung(self, meta, children):
        return ast.Rung(self.src, list(children))

    def instruction(self, meta, children):
        name, *operands = children
        if operands == [None]:  # `NOP()`: no operands at all
            operands = []
        elif None in operands:
            operands = [ast.Placeholder(meta.start_pos, "") if op is None else op for op in operands]
        return ast.Instr(*self._at(meta), str(name).upper(), operands)

    def branch(self, meta, legs):
        return ast.Branch(*self._at(meta), list(legs))

    def leg(self, meta, elements):
        return list(elements)

    def empty(self, meta, _):
        return None

    def phrase(self, meta, children):
        return ast.Phrase(*_span(self.src, children[0]))

    def placeholder(self, meta, _):
        return ast.Placeholder(*self._at(meta))

    def binop(self, meta, children):
        left, op, right = children
        op = _CANONICAL_OPS.get(str(op), str(op).upper())
        return ast.BinOp(*self._at(meta), op, left, right)

    def unop(self, meta, children):
        op, operand = children
        op = _CANONICAL_OPS.get(str(op), str(op).upper())
        return ast.UnOp(*self._at(meta), op, operand)

    def func(self, meta, children):
        name, *args = children
        return ast.Func(*self._at(meta), str(name).upper(), list(args))

    def tagref(self, meta, children):
        base, *selectors = children
        return ast.TagRef(*self._at(meta), base, list(selectors))

    def base(self, meta, parts):
        return ":".join(str(p) for p in parts)

    def member(self, meta, children):
        return ast.Member(str(children[0]))

    def index(self, meta, exprs):
        return ast.Index(list(exprs))

    def bit(self, meta, children):
        tok = children[0]
        return ast.Bit(_parse_int(str(tok), tok.start_pos, MAX_BIT, "bit number", f"at most {LINT.bits - 1}"))

    def int_lit(self, meta, children):
        """A decimal integer: a LINT. Its magnitude may be 2**63 after a minus sign (LINT's least)."""
        col, text = self._at(meta)
        negated = self.src[:col].rstrip().endswith("-")
        limit = -LINT.min if negated else LINT.max
        return ast.Num(col, text, _parse_int(text, col, limit, "integer literal", LINT_RANGE), False)

    def real_lit(self, meta, children):
        col, text = self._at(meta)
        value = float(text.replace("_", ""))
        if not abs(value) <= REAL_MAX:
            raise RungSyntaxError(f"REAL literal {_shown(text)} is out of range: REAL holds at most ±{REAL_MAX:.8g}", col)
        return ast.Num(col, text, value, True)

    def radix_lit(self, meta, children):
        """2#, 8# or 16#: a bit pattern of at most 64 bits."""
        text = str(children[0])
        radix, digits = text.split("#", 1)
        col = meta.start_pos
        try:
            value = int(digits.replace("_", ""), int(radix))  # powers of two: no digit limit in int()
        except ValueError:
            raise RungSyntaxError(f"'{text}' is not a base-{radix} number", col) from None
        if value.bit_length() > LINT.bits:
            raise RungSyntaxError(f"integer literal {_shown(text)} is out of range: more than {LINT.bits} bits", col)
        return ast.Num(col, text, value, False)


def _check_nesting(text: str) -> None:
    depth = 0
    for i, ch in enumerate(text):
        if ch in "([":
            depth += 1
            if depth > MAX_NESTING:
                raise RungSyntaxError(f"nesting deeper than {MAX_NESTING} brackets", i)
        elif ch in ")]":
            depth -= 1


def _describe(exc: UnexpectedInput, text: str) -> RungSyntaxError:
    pos = getattr(exc, "pos_in_stream", None)
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        pos = tok.start_pos if tok.start_pos is not None else len(text)
        if tok.type == "$END":
            return RungSyntaxError(_end_message(text), len(text))
        return RungSyntaxError(f"unexpected '{tok}'", pos)
    if isinstance(exc, UnexpectedCharacters):
        return RungSyntaxError(f"unexpected character '{text[exc.pos_in_stream]}'", exc.pos_in_stream)
    if isinstance(exc, UnexpectedEOF):
        return RungSyntaxError(_end_message(text), len(text))
    return RungSyntaxError("syntax error", pos or 0)


def _end_message(text: str) -> str:
    if text.count("[") > text.count("]"):
        return "unclosed branch '['"
    if text.count("(") > text.count(")"):
        return "unclosed '('"
    if not text.rstrip().endswith(";"):
        return "rung must end with ';'"
    return "unexpected end of rung"


def _parse(text: str, start: str):
    if len(text) > MAX_RUNG_CHARS:
        raise RungSyntaxError(f"text longer than {MAX_RUNG_CHARS} characters", 0)
    _check_nesting(text)
    try:
        tree = _lark().parse(text, start=start)
    except UnexpectedInput as exc:
        raise _describe(exc, text) from None
    except LarkError as exc:  # any other parser failure is still the text's fault
        raise RungSyntaxError(f"syntax error: {exc}", 0) from None
    try:
        return _ToAst(text).transform(tree)
    except RecursionError:
        raise RungSyntaxError("expression too long to compile", 0) from None
    except LarkError as exc:
        inner = getattr(exc, "orig_exc", None)
        if isinstance(inner, RungSyntaxError):
            raise inner from None
        raise RungSyntaxError(f"syntax error: {exc}", 0) from None


@lru_cache(maxsize=16384)
def parse_rung(text: str) -> ast.Rung:
    """Parse one neutral-text rung (`XIC(a)OTE(b);`). The AST is immutable, so the same text gives
    the same object: a project loaded again, or built once per run of an experiment, parses each
    rung once per process (an expression-heavy rung takes ~5 ms to parse)."""
    rung = _parse(text, "rung")
    assert isinstance(rung, ast.Rung)
    return rung


def parse_tagref(text: str) -> ast.TagRef:
    """Parse a tag reference such as `Gain[1,2]`, `T1.DN` or `Word.5`."""
    ref = _parse(text.strip(), "tagref")
    assert isinstance(ref, ast.TagRef)
    return ref


__all__ = ["RungSyntaxError", "parse_rung", "parse_tagref", "MAX_NESTING"]
