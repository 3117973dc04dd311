"""Input checks, and the template of the error text for user input.

The range checks here word most of mjgear's input errors; every other message of a
ValueError for user input follows the same template (adapted from scikit-learn's
``_param_validation``): the parameter name, the allowed range with brackets,
the unit, and the value received::

    outer_diameter must be in (0, 1] m; got -0.01.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def _format_number(value: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.6g}"


def range_text(low: float, high: float, *, low_inclusive: bool, high_inclusive: bool, unit: str = "") -> str:
    """The interval in bracket notation with its unit, e.g. ``(0, 1] m``."""
    left = "[" if low_inclusive and not math.isinf(low) else "("
    right = "]" if high_inclusive and not math.isinf(high) else ")"
    text = f"{left}{_format_number(low)}, {_format_number(high)}{right}"
    return f"{text} {unit}".rstrip()


def _single_keyword(kwargs: dict[str, Any]) -> tuple[str, Any]:
    if len(kwargs) != 1:
        raise TypeError(f"pass exactly one parameter as a keyword; got {sorted(kwargs)}")
    return next(iter(kwargs.items()))


def check_range(
    *,
    low: float = -math.inf,
    high: float = math.inf,
    unit: str = "",
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    why: str = "",
    **kwargs: Any,
) -> float:
    """Check that one scalar parameter, passed as a keyword, is finite and in range.

    Parameters
    ----------
    low, high : float
        Bounds of the allowed interval, in the parameter's unit.
    unit : str
        Unit shown in the message (SI), e.g. ``"m"``.
    low_inclusive, high_inclusive : bool
        Whether the bounds belong to the interval.
    why : str
        The physics behind the range, appended to the message of a value out of it.
    **kwargs
        Exactly one ``name=value`` pair: the name is used in the message.

    Returns
    -------
    float
        The value as a Python float.

    Raises
    ------
    ValueError
        ``"<name> must be in <range> <unit>; got <value>."`` for out of range
        and non-finite values; ``TypeError`` for a non-numeric value.
    """
    name, value = _single_keyword(kwargs)
    allowed = range_text(low, high, low_inclusive=low_inclusive, high_inclusive=high_inclusive, unit=unit)
    # text and booleans are not numbers, whatever float() makes of them ("2.2", True)
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise TypeError(f"{name} must be a number in {allowed}; got {value!r}.")
    try:
        number = float(value)
    except (TypeError, ValueError) as error:
        raise TypeError(f"{name} must be a number in {allowed}; got {value!r}.") from error
    inside_low = number >= low if low_inclusive else number > low
    inside_high = number <= high if high_inclusive else number < high
    if not (math.isfinite(number) and inside_low and inside_high):
        raise ValueError(f"{name} must be in {allowed}; got {_format_number(number)}." + (f" {why}" if why else ""))
    return number


def check_integer(*, low: float = -math.inf, high: float = math.inf, **kwargs: Any) -> int:
    """Check that one parameter, passed as a keyword, is an integer in [low, high].

    Raises
    ------
    TypeError
        ``"<name> must be an integer in [low, high]; got <value>."`` for anything but an
        integer (4.5, "4", True).
    ValueError
        For an integer out of range (as :func:`check_range`).
    """
    name, value = _single_keyword(kwargs)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer in {range_text(low, high, low_inclusive=True, high_inclusive=True)}; "
                        f"got {value!r}.")
    check_range(low=low, high=high, **{name: value})
    return int(value)


def check_array(
    *,
    low: float = -math.inf,
    high: float = math.inf,
    unit: str = "",
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    ndim: int | None = None,
    min_size: int = 1,
    **kwargs: Any,
) -> np.ndarray:
    """Check an array parameter elementwise (finite, in range); returns a float copy.

    The message names the first offending element: ``"lengths[3] must be in (0, inf) m; got 0."``.
    """
    name, value = _single_keyword(kwargs)
    array = np.array(value, dtype=float)
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name} must be an array with {ndim} dimension(s); got shape {array.shape}.")
    if array.size < min_size:
        raise ValueError(f"{name} must have at least {min_size} element(s); got {array.size}.")
    inside = np.isfinite(array)
    inside &= (array >= low) if low_inclusive else (array > low)
    inside &= (array <= high) if high_inclusive else (array < high)
    if not inside.all():
        index = tuple(int(i) for i in np.argwhere(~inside)[0])
        label = f"{name}[{', '.join(map(str, index))}]"
        allowed = range_text(low, high, low_inclusive=low_inclusive, high_inclusive=high_inclusive, unit=unit)
        raise ValueError(f"{label} must be in {allowed}; got {_format_number(float(array[index]))}.")
    return array


def check_choice(choices: tuple[str, ...] | list[str], **kwargs: Any) -> str:
    """Check that a string parameter is one of ``choices``; the message lists them."""
    name, value = _single_keyword(kwargs)
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in choices)}; got {value!r}.")
    return value
