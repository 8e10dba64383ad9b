"""The text form of the original CP3 executor's instruction graphs: a lexer and a parser.

The grammar is the one of cmu-mars/ig-action-server-p15 (lexerIG.py, parserIG.py):

    program  ::= 'P' '(' vertex ',' vertices ')'
    vertices ::= 'nil' | vertex '::' vertices
    vertex   ::= 'V' '(' NUM ',' content ')'          (an integral NUM; ids in any order)
    content  ::= 'do' action 'then' NUM | 'do' action 'until' cnd 'then' NUM
               | 'if' cnd 'then' NUM 'else' NUM | 'goto' NUM | 'end'
    cnd      ::= 'Visible' '(' STRING ')' | 'Stop' '(' NUM ',' STRING ')'
    NUM      ::= -?digits(.digits)?        STRING ::= %chars% | "chars"

with every action of that language and its argument kinds (`ACTIONS`), plus this project's
SetReconfiguring(1|0) and SetSpeed(v). The parser only reads: whether the robot can perform
what it reads is graph_check's question. Every error names its line and column, and the vertex
once its id has been read.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

from adaptation_manager.execution.graph_errors import InstructionGraphError

Value = float | str  # a NUM or a STRING

# Argument kinds per action: N a number, S a string. SetCP1Config took a number or a string in
# the versions of the original parser.
ACTIONS: dict[str, tuple[str, ...]] = {
    "Move": ("N", "N", "N", "N", "N"),
    "Say": ("S",),
    "MoveTo": ("N", "N"),
    "Locate": ("N", "N", "N"),
    "MoveAbs": ("N", "N", "N"),
    "MoveRel": ("N", "N", "N"),
    "TurnAbs": ("S", "N"),
    "TurnRel": ("N", "N"),
    "Forward": ("N", "N"),
    "Charge": ("N",),
    "Recalibrate": ("N",),
    "SetLocalizationFidelity": ("N",),
    "MoveAbsH": ("N", "N", "N", "N"),
    "Deadline": ("N",),
    "SetSensor": ("S", "S"),
    "StartNodes": ("S",),
    "KillNodes": ("S",),
    "SetCP1Config": ("NS",),
    "SetReconfiguring": ("N",),
    "SetSpeed": ("N",),  # this project's: the navigation speed for the moves that follow
}
CONDITIONS: dict[str, tuple[str, ...]] = {"Visible": ("S",), "Stop": ("N", "S")}
_KIND_NAMES = {"N": "a number", "S": "a string (%text%)", "NS": "a number or a string"}
MAX_VERTEX_ID = 2**32 - 1  # the executor's vertex fields are uint32

TokenKind = Literal["(", ")", ",", "::", "NUM", "STRING", "NAME", "EOF"]


@dataclass(frozen=True)
class Token:
    kind: TokenKind
    text: str
    value: Value
    line: int
    column: int

    def describe(self) -> str:
        return "the end of the text" if self.kind == "EOF" else repr(_shorten(self.text))


@dataclass(frozen=True)
class Action:
    """`name(args)` as written; `text` is its canonical form for messages and feedback."""

    name: str
    args: tuple[Value, ...]
    text: str
    line: int = 0
    column: int = 0


@dataclass(frozen=True)
class Do:
    action: Action
    next: int
    until: Action | None = None  # the condition of `do A until C then N`


@dataclass(frozen=True)
class IfElse:
    condition: Action
    then: int
    otherwise: int


@dataclass(frozen=True)
class Goto:
    next: int


@dataclass(frozen=True)
class End:
    pass


Content = Do | IfElse | Goto | End


@dataclass(frozen=True)
class GraphVertex:
    id: int
    content: Content
    line: int = 0
    column: int = 0

    @property
    def targets(self) -> tuple[int, ...]:
        """The vertices control may go to from here."""
        content = self.content
        if isinstance(content, Do):
            return (content.next,)
        if isinstance(content, IfElse):
            return (content.then, content.otherwise)
        if isinstance(content, Goto):
            return (content.next,)
        return ()


@dataclass(frozen=True)
class ParsedGraph:
    """The vertices as listed; the first one listed is where execution starts (as in CP3)."""

    vertices: tuple[GraphVertex, ...]


def _shorten(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else text[:limit] + "..."


# --- lexer ---------------------------------------------------------------------------------------

_WHITESPACE = " \t\r\n"


def tokenize(text: str) -> Iterator[Token]:
    """The tokens of `text`, ending with EOF; InstructionGraphError at a character that starts
    none (raised when the reader gets there, so the parser can say in which vertex)."""
    i, line, column = 0, 1, 1
    n = len(text)

    def advance(count: int) -> None:
        nonlocal i, line, column
        for ch in text[i:i + count]:
            if ch == "\n":
                line, column = line + 1, 1
            else:
                column += 1
        i += count

    while i < n:
        ch = text[i]
        if ch in _WHITESPACE:
            advance(1)
            continue
        start_line, start_column = line, column
        if ch in "(),":
            yield Token(ch, ch, ch, line, column)  # type: ignore[arg-type]  # one of the three
            advance(1)
        elif text.startswith("::", i):
            yield Token("::", "::", "::", line, column)
            advance(2)
        elif ch == "-" or "0" <= ch <= "9":
            j = i + 1 if ch == "-" else i
            k = j
            while k < n and "0" <= text[k] <= "9":
                k += 1
            if k == j:
                raise InstructionGraphError("'-' must be followed by digits", line=line, column=column)
            if k < n and text[k] == ".":
                m = k + 1
                while m < n and "0" <= text[m] <= "9":
                    m += 1
                if m == k + 1:
                    raise InstructionGraphError(f"number {text[i:k + 1]!r} needs digits after the point",
                                                line=line, column=column)
                k = m
            number = text[i:k]
            yield Token("NUM", number, float(number), start_line, start_column)
            advance(k - i)
        elif ch in "%\"":
            end = text.find(ch, i + 1)
            if end < 0:
                raise InstructionGraphError(f"string opened with {ch} is never closed", line=line, column=column)
            yield Token("STRING", text[i:end + 1], text[i + 1:end], start_line, start_column)
            advance(end + 1 - i)
        elif ch.isascii() and (ch.isalpha() or ch == "_"):
            k = i + 1
            while k < n and text[k].isascii() and (text[k].isalnum() or text[k] == "_"):
                k += 1
            yield Token("NAME", text[i:k], text[i:k], start_line, start_column)
            advance(k - i)
        else:
            raise InstructionGraphError(f"unexpected character {ch!r}", line=line, column=column)
    yield Token("EOF", "", "", line, column)


# --- parser --------------------------------------------------------------------------------------

class _Parser:
    def __init__(self, tokens: Iterator[Token]) -> None:
        self.stream = tokens
        self.tokens: list[Token] = []
        self.at = 0
        self.vertex: int | None = None  # the id of the vertex being read, for messages

    @property
    def token(self) -> Token:
        while self.at >= len(self.tokens):
            try:
                self.tokens.append(next(self.stream))
            except InstructionGraphError as exc:
                if exc.vertex is None and self.vertex is not None:
                    raise InstructionGraphError(exc.problem, self.vertex, line=exc.line, column=exc.column) from None
                raise
        return self.tokens[self.at]

    def fail(self, problem: str, token: Token | None = None, action: str = "") -> InstructionGraphError:
        token = token or self.token
        return InstructionGraphError(problem, self.vertex, action, token.line, token.column)

    def take(self, kind: TokenKind, what: str, action: str = "") -> Token:
        token = self.token
        if token.kind != kind:
            raise self.fail(f"expected {what}, found {token.describe()}", action=action)
        self.at += 1
        return token

    def keyword(self, word: str, action: str = "") -> Token:
        token = self.token
        if token.kind != "NAME" or token.text != word:
            raise self.fail(f"expected '{word}', found {token.describe()}", action=action)
        self.at += 1
        return token

    def is_keyword(self, word: str) -> bool:
        return self.token.kind == "NAME" and self.token.text == word

    def vertex_number(self, what: str, action: str = "") -> int:
        token = self.take("NUM", what, action)
        value = float(token.value)
        if not value.is_integer():
            raise self.fail(f"{what} must be an integer, got {token.text}", token, action)
        number = int(value)
        if not 1 <= number <= MAX_VERTEX_ID:
            raise self.fail(f"{what} must be between 1 and {MAX_VERTEX_ID}, got {token.text}", token, action)
        return number

    def program(self) -> ParsedGraph:
        if not self.is_keyword("P"):
            raise self.fail(f"a program starts with 'P(', found {self.token.describe()}")
        self.at += 1
        self.take("(", "'(' after 'P'")
        vertices = [self.vertex_()]
        self.vertex = None
        self.take(",", "',' after the first vertex (the grammar is P(vertex, vertex:: ... ::nil))")
        while not self.is_keyword("nil"):
            if self.token.kind == "EOF":
                raise self.fail("the list of vertices must end with 'nil'")
            vertices.append(self.vertex_())
            self.vertex = None
            self.take("::", "'::' after a vertex")
        self.at += 1
        self.take(")", "')' closing the program after 'nil'")
        self.take("EOF", "nothing after the program's closing ')'")
        return ParsedGraph(tuple(vertices))

    def vertex_(self) -> GraphVertex:
        start = self.token
        self.keyword("V")
        self.take("(", "'(' after 'V'")
        self.vertex = self.vertex_number("the vertex id")
        self.take(",", "',' after the vertex id")
        content = self.content()
        self.take(")", "')' closing the vertex")
        return GraphVertex(self.vertex, content, start.line, start.column)

    def content(self) -> Content:
        token = self.token
        word = token.text if token.kind == "NAME" else ""
        if word == "end":
            self.at += 1
            return End()
        if word == "goto":
            self.at += 1
            return Goto(self.vertex_number("the vertex after 'goto'", "goto"))
        if word == "if":
            self.at += 1
            condition = self.call(CONDITIONS, "condition")
            self.keyword("then", condition.text)
            then = self.vertex_number("the vertex after 'then'", condition.text)
            self.keyword("else", condition.text)
            return IfElse(condition, then, self.vertex_number("the vertex after 'else'", condition.text))
        if word == "do":
            self.at += 1
            action = self.call(ACTIONS, "action")
            until = None
            if self.is_keyword("until"):
                self.at += 1
                until = self.call(CONDITIONS, "condition")
            self.keyword("then", action.text)
            return Do(action, self.vertex_number("the vertex after 'then'", action.text), until)
        raise self.fail(f"expected 'do', 'if', 'goto' or 'end', found {token.describe()}")

    def call(self, table: dict[str, tuple[str, ...]], what: str) -> Action:
        """`Name(arg, ...)`, checked against the name's argument kinds in `table`."""
        name_token = self.take("NAME", f"an {what}" if what[0] in "aeiou" else f"a {what}")
        name = name_token.text
        if name not in table:
            known = ", ".join(table)
            raise self.fail(f"{name!r} is not a CP3 instruction-graph {what} (known: {known})", name_token)
        self.take("(", f"'(' after {name}", name)
        args: list[Token] = []
        if self.token.kind != ")":
            args.append(self.argument(name))
            while self.token.kind == ",":
                self.at += 1
                args.append(self.argument(name))
        self.take(")", f"',' or ')' in the arguments of {name}", name)
        text = f"{name}({', '.join(a.text for a in args)})"
        kinds = table[name]
        if len(args) != len(kinds):
            plural = "s" if len(kinds) != 1 else ""
            raise self.fail(f"{name} takes {len(kinds)} argument{plural}, got {len(args)}", name_token, text)
        for index, (arg, kind) in enumerate(zip(args, kinds, strict=True), start=1):
            if ("N" if arg.kind == "NUM" else "S") not in kind:
                raise self.fail(f"argument {index} of {name} must be {_KIND_NAMES[kind]}, got {arg.text}",
                                arg, text)
        return Action(name, tuple(a.value for a in args), text, name_token.line, name_token.column)

    def argument(self, name: str) -> Token:
        token = self.token
        if token.kind not in ("NUM", "STRING"):
            raise self.fail(f"an argument of {name} must be a number or a %string%, found {token.describe()}",
                            action=name)
        self.at += 1
        return token


def parse_cp3_text(text: str) -> ParsedGraph:
    """The graph in CP3 text; InstructionGraphError naming line, column and vertex otherwise."""
    return _Parser(tokenize(text)).program()
