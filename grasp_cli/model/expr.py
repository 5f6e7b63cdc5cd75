"""A restricted expression grammar for numbers and wrenches in scenario files.

Nothing here calls ``eval``. The grammar is::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("+" | "-") unary | power
    power   := atom ("**" unary)?            (right associative: 2**3**2 = 2**9)
    atom    := NUMBER | NAME | NAME "(" expr ("," expr)* ")" | "(" expr ")"

NAME is a variable the caller allows (``t`` in task wrenches), a scenario constant, ``pi`` or ``e``,
or, followed by parentheses, one of the functions in :data:`FUNCTIONS`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import ExpressionError

MAX_LENGTH = 2000
MAX_DEPTH = 64

CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e}

#: name -> (number of arguments, vectorised implementation)
FUNCTIONS: dict[str, tuple[int, Callable[..., FloatArray]]] = {
    "sin": (1, np.sin),
    "cos": (1, np.cos),
    "tan": (1, np.tan),
    "asin": (1, np.arcsin),
    "acos": (1, np.arccos),
    "atan": (1, np.arctan),
    "atan2": (2, np.arctan2),
    "sinh": (1, np.sinh),
    "cosh": (1, np.cosh),
    "tanh": (1, np.tanh),
    "exp": (1, np.exp),
    "log": (1, np.log),
    "sqrt": (1, np.sqrt),
    "abs": (1, np.abs),
    "sign": (1, np.sign),
    "floor": (1, np.floor),
    "min": (2, np.minimum),
    "max": (2, np.maximum),
}

_TOKEN = re.compile(
    r"\s*(?:(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_][A-Za-z_0-9]*)"
    r"|(?P<op>\*\*|[-+*/(),]))"
)


@dataclass(frozen=True)
class Token:
    kind: str  # "number", "name", "op" or "end"
    text: str
    position: int


def tokenize(text: str) -> list[Token]:
    """Split ``text`` into tokens; any character outside the grammar is an error at its position."""
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters", text, MAX_LENGTH)
    tokens: list[Token] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        match = _TOKEN.match(text, pos)
        if match is None or match.lastgroup is None:
            bad = pos + len(text[pos:]) - len(text[pos:].lstrip())
            raise ExpressionError(f"unexpected character {text[bad]!r}", text, bad)
        kind = match.lastgroup
        tokens.append(Token(kind, match.group(kind), match.start(kind)))
        pos = match.end()
    tokens.append(Token("end", "", len(text)))
    return tokens


@dataclass(frozen=True)
class Node:
    """An AST node: ``op`` is 'num', 'var', 'neg', one of + - * / **, or 'call'."""

    op: str
    value: float = 0.0
    name: str = ""
    args: tuple[Node, ...] = ()


class _Parser:
    def __init__(self, text: str, names: frozenset[str]) -> None:
        self.text = text
        self.names = names
        self.tokens = tokenize(text)
        self.i = 0
        self.depth = 0

    def error(self, message: str, token: Token | None = None) -> ExpressionError:
        token = token or self.tokens[self.i]
        return ExpressionError(message, self.text, token.position)

    def peek(self) -> Token:
        return self.tokens[self.i]

    def take(self) -> Token:
        token = self.tokens[self.i]
        self.i += 1
        return token

    def expect(self, op: str) -> None:
        token = self.take()
        if token.kind != "op" or token.text != op:
            found = "the end" if token.kind == "end" else repr(token.text)
            raise self.error(f"expected {op!r}, found {found}", token)

    def parse(self) -> Node:
        if self.peek().kind == "end":
            raise self.error("empty expression")
        node = self.expr()
        if self.peek().kind != "end":
            raise self.error(f"unexpected {self.peek().text!r}")
        return node

    def nest(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.error(f"expression nested deeper than {MAX_DEPTH} levels")

    def expr(self) -> Node:
        node = self.term()
        while self.peek().kind == "op" and self.peek().text in "+-":
            op = self.take().text
            node = Node(op, args=(node, self.term()))
        return node

    def term(self) -> Node:
        node = self.unary()
        while self.peek().kind == "op" and self.peek().text in ("*", "/"):
            op = self.take().text
            node = Node(op, args=(node, self.unary()))
        return node

    def unary(self) -> Node:
        token = self.peek()
        if token.kind == "op" and token.text in "+-":
            self.take()
            self.nest()
            inner = self.unary()
            self.depth -= 1
            return Node("neg", args=(inner,)) if token.text == "-" else inner
        return self.power()

    def power(self) -> Node:
        base = self.atom()
        if self.peek().kind == "op" and self.peek().text == "**":
            self.take()
            self.nest()
            exponent = self.unary()
            self.depth -= 1
            return Node("**", args=(base, exponent))
        return base

    def atom(self) -> Node:
        token = self.take()
        if token.kind == "number":
            return Node("num", value=float(token.text))
        if token.kind == "name":
            if self.peek().kind == "op" and self.peek().text == "(":
                return self.call(token)
            if token.text in FUNCTIONS:
                raise self.error(f"function {token.text!r} needs parentheses", token)
            if token.text not in self.names:
                allowed = ", ".join(sorted(self.names))
                raise self.error(f"unknown name {token.text!r} (allowed: {allowed})", token)
            return Node("var", name=token.text)
        if token.kind == "op" and token.text == "(":
            self.nest()
            node = self.expr()
            self.depth -= 1
            self.expect(")")
            return node
        found = "the end" if token.kind == "end" else repr(token.text)
        raise self.error(f"expected a number, a name or '(', found {found}", token)

    def call(self, name: Token) -> Node:
        if name.text not in FUNCTIONS:
            known = ", ".join(sorted(FUNCTIONS))
            raise self.error(f"unknown function {name.text!r} (known: {known})", name)
        arity = FUNCTIONS[name.text][0]
        self.expect("(")
        self.nest()
        args = [self.expr()]
        while self.peek().kind == "op" and self.peek().text == ",":
            self.take()
            args.append(self.expr())
        self.depth -= 1
        self.expect(")")
        if len(args) != arity:
            raise self.error(f"{name.text}() takes {arity} argument(s), got {len(args)}", name)
        return Node("call", name=name.text, args=tuple(args))


@dataclass(frozen=True)
class Expression:
    """A parsed expression, evaluated (vectorised) with :meth:`evaluate`."""

    text: str
    root: Node
    variables: frozenset[str]

    def evaluate(self, values: Mapping[str, float | FloatArray]) -> FloatArray:
        """Evaluate with ``values`` for the free variables; arrays broadcast (t : (K,))."""
        with np.errstate(all="ignore"):
            return np.asarray(_evaluate(self.root, values), dtype=np.float64)


def _evaluate(node: Node, values: Mapping[str, float | FloatArray]) -> Any:
    if node.op == "num":
        return node.value
    if node.op == "var":
        return values[node.name]
    args = [_evaluate(a, values) for a in node.args]
    if node.op == "call":
        return FUNCTIONS[node.name][1](*args)
    if node.op == "neg":
        return -np.asarray(args[0])
    a, b = np.asarray(args[0]), np.asarray(args[1])
    if node.op == "+":
        return a + b
    if node.op == "-":
        return a - b
    if node.op == "*":
        return a * b
    if node.op == "/":
        return np.divide(a, b)
    return np.power(a, b)


def parse(
    text: str, variables: tuple[str, ...] = (), constants: Mapping[str, float] | None = None
) -> Expression:
    """Parse ``text``; free ``variables`` stay symbolic, ``constants`` (and pi, e) are folded in."""
    consts = {**CONSTANTS, **(constants or {})}
    names = frozenset(variables) | frozenset(consts)
    root = _fold(_Parser(text, names).parse(), consts)
    return Expression(text=text, root=root, variables=frozenset(variables))


def _fold(node: Node, consts: Mapping[str, float]) -> Node:
    """Replace constant names by their values so evaluation only sees the free variables."""
    if node.op == "var" and node.name in consts:
        return Node("num", value=float(consts[node.name]))
    if node.args:
        return Node(node.op, node.value, node.name, tuple(_fold(a, consts) for a in node.args))
    return node


def evaluate_constant(text: str, constants: Mapping[str, float] | None = None) -> float:
    """Evaluate an expression without free variables; non-finite results are an error."""
    value = float(parse(text, (), constants).evaluate({}))
    if not math.isfinite(value):
        raise ExpressionError(f"evaluates to {value}, not a finite number", text, 0)
    return value


# --- derivatives -------------------------------------------------------------------------------

_ZERO, _ONE = Node("num", value=0.0), Node("num", value=1.0)


def _num(value: float) -> Node:
    return Node("num", value=value)


def _add(a: Node, b: Node) -> Node:
    if a == _ZERO:
        return b
    if b == _ZERO:
        return a
    return Node("+", args=(a, b))


def _sub(a: Node, b: Node) -> Node:
    if b == _ZERO:
        return a
    return Node("neg", args=(b,)) if a == _ZERO else Node("-", args=(a, b))


def _mul(a: Node, b: Node) -> Node:
    if _ZERO in (a, b):
        return _ZERO
    if a == _ONE:
        return b
    return a if b == _ONE else Node("*", args=(a, b))


def _div(a: Node, b: Node) -> Node:
    return _ZERO if a == _ZERO else Node("/", args=(a, b))


def _call(name: str, *args: Node) -> Node:
    return Node("call", name=name, args=args)


def _derivative(node: Node, var: str) -> Node:
    """d node / d var, as a new tree (constant sub-trees give 0)."""
    if node.op == "num":
        return _ZERO
    if node.op == "var":
        return _ONE if node.name == var else _ZERO
    if node.op == "neg":
        inner = _derivative(node.args[0], var)
        return _ZERO if inner == _ZERO else Node("neg", args=(inner,))
    if node.op in ("+", "-"):
        a, b = (_derivative(x, var) for x in node.args)
        return _add(a, b) if node.op == "+" else _sub(a, b)
    if node.op == "*":
        (u, v), (du, dv) = node.args, [_derivative(x, var) for x in node.args]
        return _add(_mul(du, v), _mul(u, dv))
    if node.op == "/":
        (u, v), (du, dv) = node.args, [_derivative(x, var) for x in node.args]
        return _div(_sub(_mul(du, v), _mul(u, dv)), Node("**", args=(v, _num(2.0))))
    if node.op == "**":
        (u, v), (du, dv) = node.args, [_derivative(x, var) for x in node.args]
        if dv == _ZERO:  # u^c: c u^(c−1) u'
            return _mul(_mul(v, Node("**", args=(u, _sub(v, _ONE)))), du)
        # u^v (v' log u + v u' / u)
        return _mul(node, _add(_mul(dv, _call("log", u)), _div(_mul(v, du), u)))
    return _call_derivative(node, var)


def _call_derivative(node: Node, var: str) -> Node:
    """The chain rule through the grammar's functions."""
    args = node.args
    grads = [_derivative(a, var) for a in args]
    if all(g == _ZERO for g in grads):
        return _ZERO
    u, du = args[0], grads[0]
    square = Node("**", args=(u, _num(2.0)))
    one_minus = Node("-", args=(_ONE, square))
    outer = {
        "sin": lambda: _call("cos", u),
        "cos": lambda: Node("neg", args=(_call("sin", u),)),
        "tan": lambda: _add(_ONE, Node("**", args=(_call("tan", u), _num(2.0)))),
        "asin": lambda: _div(_ONE, _call("sqrt", one_minus)),
        "acos": lambda: Node("neg", args=(_div(_ONE, _call("sqrt", one_minus)),)),
        "atan": lambda: _div(_ONE, _add(_ONE, square)),
        "sinh": lambda: _call("cosh", u),
        "cosh": lambda: _call("sinh", u),
        "tanh": lambda: _sub(_ONE, Node("**", args=(_call("tanh", u), _num(2.0)))),
        "exp": lambda: node,
        "log": lambda: _div(_ONE, u),
        "sqrt": lambda: _div(_num(0.5), node),
        "abs": lambda: _call("sign", u),
        "sign": lambda: _ZERO,  # piecewise constant (its jump has no derivative)
        "floor": lambda: _ZERO,
    }
    if node.name in outer:
        return _mul(outer[node.name](), du)
    v, dv = args[1], grads[1]
    if node.name == "atan2":  # atan2(y, x)' = (x y' − y x') / (x² + y²)
        top = _sub(_mul(v, du), _mul(u, dv))
        return _div(top, _add(square, Node("**", args=(v, _num(2.0)))))
    # min and max: the derivative of the smaller (larger) argument, by sign(u − v)
    half = _num(0.5)
    mean = _mul(half, _add(du, dv))
    jump = _mul(_mul(half, _call("sign", Node("-", args=(u, v)))), _sub(du, dv))
    return _sub(mean, jump) if node.name == "min" else _add(mean, jump)


def derivative(expression: Expression, var: str = "t") -> Expression:
    """The exact derivative of ``expression`` with respect to ``var`` (symbolic, by the chain
    rule; where a function has a kink or a jump, the one-sided value its sign picks)."""
    root = _derivative(expression.root, var)
    return Expression(
        text=f"d/d{var}({expression.text})", root=root, variables=expression.variables
    )
