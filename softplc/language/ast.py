"""The parsed form of a rung: instructions, branches and operand expressions.

Positions (`col`) are 0-based character offsets into the rung text; the project loader turns them
into file/line/column locations. The nodes are frozen (and their lists never changed): the parser
hands the same tree to every load of the same rung text.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Node:
    col: int  # offset of the node's first character in the rung text
    text: str  # the node's source text, for messages


@dataclass(frozen=True)
class Num(Node):
    value: int | float
    is_real: bool


@dataclass(frozen=True)
class Member:
    name: str


@dataclass(frozen=True)
class Index:
    exprs: list["Expr"]


@dataclass(frozen=True)
class Bit:
    number: int


Selector = Member | Index | Bit


@dataclass(frozen=True)
class TagRef(Node):
    base: str  # "Count", "S:FS", "Local:1:I"
    selectors: list[Selector] = field(default_factory=list)


@dataclass(frozen=True)
class Func(Node):
    name: str  # upper case
    args: list["Expr"]


@dataclass(frozen=True)
class BinOp(Node):
    op: str  # canonical: + - * / MOD ** = <> < <= > >= AND OR XOR
    left: "Expr"
    right: "Expr"


@dataclass(frozen=True)
class UnOp(Node):
    op: str  # "-", "+" or "NOT"
    operand: "Expr"


@dataclass(frozen=True)
class Placeholder(Node):
    """A `?` operand: take the value from the tag (timer/counter PRE and ACC)."""


@dataclass(frozen=True)
class Phrase(Node):
    """A multi-word keyword operand (`Units per sec`): only enumerated operands accept it."""


Expr = Num | TagRef | Func | BinOp | UnOp
Operand = Expr | Placeholder | Phrase


@dataclass(frozen=True)
class Instr(Node):
    mnemonic: str  # as written, upper case
    operands: list[Operand]


@dataclass(frozen=True)
class Branch(Node):
    legs: list[list["Element"]]


Element = Instr | Branch


@dataclass(frozen=True)
class Rung:
    text: str
    elements: list[Element]


def instructions_of(elements: list[Element]) -> list[Instr]:
    """All instructions of a rung or leg, in text order, branches flattened."""
    out: list[Instr] = []
    for el in elements:
        if isinstance(el, Instr):
            out.append(el)
        else:
            for leg in el.legs:
                out.extend(instructions_of(leg))
    return out
