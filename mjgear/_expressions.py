"""Safe arithmetic expressions over named values (numbers, names, + − × ÷ and powers).

Used by problem files (geometry constraints such as ``"tread * height"``) and by gear
decks (a length such as ``"S / 3"`` or ``"height - 50"``). No Python is evaluated: the
expression is parsed and walked node by node.
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Mapping

_OPERATORS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
              ast.Pow: operator.pow}


MAX_EXPRESSION_LENGTH = 2000
"""Longest expression read [characters]: a length in a deck is a few terms."""


def evaluate(expression: str, values: Mapping[str, float], *, where: str, known: str = "") -> float:
    """Value of ``expression`` with the names in ``values``.

    Parameters
    ----------
    where : str
        What the expression is, for the messages (``"constraints.expression"``).
    known : str
        The list of valid names shown when a name is unknown (default: ``values``' keys).

    Raises
    ------
    ValueError
        Not an arithmetic expression, an unknown name, a division by zero.
    """
    if not isinstance(expression, str):
        raise TypeError(f"{where} must be an arithmetic expression (text) or a number; got {expression!r:.60}.")
    if len(expression) > MAX_EXPRESSION_LENGTH:
        raise ValueError(f"{where}: an expression of {len(expression):,} characters; at most "
                         f"{MAX_EXPRESSION_LENGTH:,} are read (name a parameter for a long sub-expression).")
    try:
        tree = ast.parse(expression, mode="eval")
    except (SyntaxError, RecursionError, MemoryError) as error:  # too deeply nested for the parser
        message = getattr(error, "msg", None) or "nested too deeply"
        raise ValueError(f"{where} {expression!r:.80} is not an arithmetic expression: {message}.") from error

    def walk(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return walk(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id not in values:
                raise ValueError(
                    f"{where} {expression!r}: unknown parameter {node.id!r}; valid parameters are "
                    f"{known or ', '.join(values) or '(none)'}."
                )
            return float(values[node.id])
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            left, right = walk(node.left), walk(node.right)
            try:
                return _OPERATORS[type(node.op)](left, right)
            except ArithmeticError as error:  # a division by zero, an overflow
                raise ValueError(f"{where} {expression!r}: {error} (with {left:.6g} and {right:.6g}).") from error
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            value = walk(node.operand)
            return -value if isinstance(node.op, ast.USub) else value
        raise ValueError(f"{where} {expression!r}: only numbers, parameter names and + - * / ** are allowed.")

    try:
        return walk(tree)
    except RecursionError as error:
        raise ValueError(f"{where} {expression!r:.80}: nested too deeply to evaluate.") from error
