import math

import pytest

from robokin.dh.expr import ExpressionError, number_from_text


@pytest.mark.parametrize(
    "text, value",
    [
        ("pi", math.pi),
        ("-pi/2", -math.pi / 2),
        ("0.5*pi", math.pi / 2),
        ("(1 + 2) * 3", 9.0),
        ("2**3", 8.0),
        ("1e-3", 1e-3),
        ("-(pi - 1)/4", -(math.pi - 1) / 4),
        ("+3", 3.0),
    ],
)
def test_allowed_expressions(text, value):
    assert number_from_text(text) == pytest.approx(value, rel=0, abs=1e-15)


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os').system('true')",
        "open('/etc/passwd')",
        "pi.real",
        "x",
        "e",
        "lambda: 1",
        "[1, 2]",
        "'1'",
        "True",
        "1 if 1 else 2",
        "9**9**9**9",
        "10**400",
        "1e400",
        "1/0",
        "(-8)**0.5",
        "1" * 300,
        "+".join(["1"] * 100),
        "${xacro.load_yaml('/etc/passwd')}",
        "$(env HOME)",
        "",
        "1; 2",
        "abs(-1)",
    ],
)
def test_rejected_expressions(text):
    with pytest.raises(ExpressionError):
        number_from_text(text)
