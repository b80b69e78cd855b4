"""A safe reader for numeric expressions in table files, such as ``"-pi/2"``.

Only numbers, the name ``pi``, the operators ``+ - * / **`` and parentheses are
accepted. The expression is parsed with :mod:`ast` and walked node by node;
nothing is ever passed to :func:`eval`. Sizes are bounded so that a hostile
string cannot exhaust memory or time (``"9**9**9**9"`` is rejected).
"""

from __future__ import annotations

import ast
import math
import operator

from robokin.errors import ExpressionError  # noqa: F401 (re-exported)

MAX_LENGTH = 200
MAX_NODES = 64
MAX_MAGNITUDE = 1e12

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi}


def number_from_text(text: str) -> float:
    """Evaluate a numeric expression safely.

    Args:
        text: For example ``"-pi/2"``, ``"0.5*pi"`` or ``"1e-3"``.

    Returns:
        The finite value as a float.

    Raises:
        ExpressionError: The text is not built only from numbers, ``pi``,
            ``+ - * / **`` and parentheses, is too long or too deep, or its
            value is not finite or too large.

    """
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError) as err:
        raise ExpressionError(f"not a numeric expression: {text!r}") from err
    nodes = sum(1 for _ in ast.walk(tree))
    if nodes > MAX_NODES:
        raise ExpressionError(f"expression has more than {MAX_NODES} parts: {text!r}")
    value = _evaluate(tree.body, text)
    if not math.isfinite(value):
        raise ExpressionError(f"expression is not finite: {text!r}")
    return float(value)


def _check(value: float, text: str) -> float:
    if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise ExpressionError(f"value out of range (|x| <= {MAX_MAGNITUDE:g}): {text!r}")
    return value


def _evaluate(node: ast.AST, text: str) -> float:
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, int | float):
            raise ExpressionError(f"only numbers and pi are allowed: {text!r}")
        return _check(float(node.value), text)
    if isinstance(node, ast.Name):
        if node.id not in _NAMES:
            raise ExpressionError(
                f"unknown name {node.id!r} in {text!r}; the only name allowed is 'pi'"
            )
        return _NAMES[node.id]
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_evaluate(node.operand, text))
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left = _evaluate(node.left, text)
        right = _evaluate(node.right, text)
        if isinstance(node.op, ast.Pow):
            if abs(right) > 64 or (left == 0 and right < 0):
                raise ExpressionError(f"power out of range in {text!r}")
            if left < 0 and not float(right).is_integer():
                raise ExpressionError(f"negative base to a fractional power in {text!r}")
        if isinstance(node.op, ast.Div) and right == 0:
            raise ExpressionError(f"division by zero in {text!r}")
        try:
            return _check(_BINARY[type(node.op)](left, right), text)
        except OverflowError as err:
            raise ExpressionError(f"value out of range in {text!r}") from err
    raise ExpressionError(
        f"not allowed in a value: {text!r} (use numbers, pi, + - * / ** and parentheses)"
    )
