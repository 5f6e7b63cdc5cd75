import math
import re

import numpy as np
import pytest

from grasp_cli.errors import ExpressionError
from grasp_cli.model import expr


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("1 + 2*3", 7.0),
        ("(1 + 2)*3", 9.0),
        ("2**3**2", 2.0**9),
        ("-2**2", -4.0),
        ("2*-3", -6.0),
        ("1/4 - 1e-1", 0.15),
        ("20*cos(pi/6) - 18*tan(pi/6)", 20 * math.cos(math.pi / 6) - 18 * math.tan(math.pi / 6)),
        ("atan2(1, -1)", math.atan2(1, -1)),
        ("max(2, 3) + min(2, 3) + abs(-1.5)", 6.5),
        ("sqrt(2)*sqrt(2)", 2.0),
        ("e", math.e),
        (".5 + 5.", 5.5),
    ],
)
def test_constant_values(text: str, value: float) -> None:
    assert expr.evaluate_constant(text) == pytest.approx(value, rel=1e-15, abs=1e-15)


def test_constants_and_vectorised_variable() -> None:
    t = np.linspace(0.0, 5.0, 11)
    e = expr.parse("A*cos(2.4*pi*t) + 10", ("t",), {"A": 0.5})
    assert np.allclose(e.evaluate({"t": t}), 0.5 * np.cos(2.4 * np.pi * t) + 10, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("text", "position", "fragment"),
    [
        ("1 +", 3, "expected a number"),
        ("2 $ 3", 2, "unexpected character '$'"),
        ("foo + 1", 0, "unknown name 'foo'"),
        ("cos 1", 0, "needs parentheses"),
        ("sin(1, 2)", 0, "takes 1 argument"),
        ("bogus(1)", 0, "unknown function 'bogus'"),
        ("(1 + 2", 6, "expected ')'"),
        ("1 2", 2, "unexpected '2'"),
        ("", 0, "empty expression"),
    ],
)
def test_errors_point_at_the_character(text: str, position: int, fragment: str) -> None:
    with pytest.raises(ExpressionError, match=re.escape(fragment)) as info:
        expr.parse(text, ("t",))
    assert info.value.position == position


INJECTIONS = [
    "__import__('os').system('touch /tmp/grasp-pwned')",
    "().__class__.__bases__[0].__subclasses__()",
    "t.__class__",
    "open('/etc/passwd').read()",
    "exec('1')",
    "eval('1')",
    "lambda: 1",
    "[x for x in (1,)]",
    "1; import os",
    "globals()",
    "sin.__globals__",
    "'a' * 3",
    "1 if 1 else 2",
    "t[0]",
    "{1: 2}",
    "f'{1}'",
    "1 == 1",
    "2 ^ 3",
    "pi.real",
    "(" * 100 + "1" + ")" * 100,
    "1+" * 1500 + "1",
]


@pytest.mark.parametrize("text", INJECTIONS)
def test_injection_attempts_are_rejected(text: str, tmp_path: object) -> None:
    with pytest.raises(ExpressionError):
        expr.parse(text, ("t",))


def test_non_finite_constant_is_an_error() -> None:
    with pytest.raises(ExpressionError, match="not a finite number"):
        expr.evaluate_constant("log(0)")
