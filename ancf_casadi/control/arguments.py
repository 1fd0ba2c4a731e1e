"""Up-front checks of the control package's arguments: each refusal is a ValueError that starts with the
name of the argument the user wrote (``horizon``, ``controls[1]``, ``u_nodes``)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np


def real_number(name: str, value) -> float:
    """``value`` as a float: a real number (not a bool, not a string), finite."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return v


def positive_integer(name: str, value) -> int:
    """``value`` as an int >= 1 (not a bool)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: must be a positive integer, got {value!r}")
    return int(value)


def node_index(name: str, k, nodes: int) -> int:
    """A node index ``k`` of ``nodes`` nodes (0..nodes-1, negative from the end, as a Python index)."""
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)):
        raise ValueError(f"{name}: a node index is an integer, got {k!r}")
    if not -nodes <= k < nodes:
        raise ValueError(f"{name}: node {k} out of range, the nodes are 0..{nodes - 1} (or -{nodes}..-1)")
    return int(k) % nodes


def horizon_form(value) -> tuple[float, float, float] | float:
    """A fixed horizon (a positive number) or a free one ``(lower, upper, guess)`` with
    ``0 < lower <= guess <= upper``."""
    if not isinstance(value, (list, tuple, np.ndarray)):
        T = real_number("horizon", value)
        if not T > 0:
            raise ValueError(f"horizon: must be positive, got {value!r}")
        return T
    if len(value) != 3:
        raise ValueError(f"horizon: a free horizon is (lower, upper, guess), got {len(value)} values {value!r}")
    lo, hi, guess = (real_number(f"horizon[{i}]", v) for i, v in enumerate(value))
    if not 0 < lo <= guess <= hi:
        raise ValueError(f"horizon: need 0 < lower <= guess <= upper, got {tuple(value)!r}")
    return lo, hi, guess


def array_of_shape(name: str, value, shape: tuple[int, ...], what: str) -> np.ndarray:
    """``value`` as a finite float array of exactly ``shape`` (a vector also as a one-row matrix when
    ``shape`` has one row); no silent reshape."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected numbers ({what}), got {value!r}") from exc
    if a.shape != shape and not (len(shape) == 2 and shape[0] == 1 and a.shape == shape[1:]):
        raise ValueError(f"{name}: expected shape {shape} ({what}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected finite values, got {value!r}")
    return a.reshape(shape)


def distinct_controls(controls: tuple, parameters: Sequence[str]) -> None:
    """Controls (the :class:`~.controls.Control` s) on distinct model parameters: two on one parameter
    would make the problem optimise their sum while the result keeps one."""
    if not controls:
        raise ValueError("controls: expected one or more Control, got none")
    seen: dict[str, int] = {}
    for i, c in enumerate(controls):
        if c.name not in parameters:
            raise ValueError(f"controls: {c.name!r} is not a model parameter {tuple(parameters)}")
        if c.name in seen:
            raise ValueError(
                f"controls[{i}]: the parameter {c.name!r} is already controlled by controls[{seen[c.name]}]; "
                "one Control per model parameter"
            )
        seen[c.name] = i


def run_arguments(T, mat, free, parameters: Sequence) -> None:
    """The arguments of a rollout, warm start or solve: a positive horizon ``T``, a material vector ``mat``
    of 3 entries and ``free`` values of the free ``parameters`` (by name)."""
    names = [p.name for p in parameters]
    if T is not None and not real_number("T", T) > 0:
        raise ValueError(f"T: a positive horizon, got {T!r}")
    if mat is not None:
        array_of_shape("mat", mat, (3,), "E, nu, shear factor")
    if free is not None:
        if not isinstance(free, Mapping):
            raise ValueError(f"free: a mapping of free parameter names to values, got {free!r}")
        for key, value in free.items():
            if key not in names:
                raise ValueError(f"free: {key!r} is not a free parameter {names}")
            real_number(f"free[{key!r}]", value)


def finite_vector(name: str, value, size: int, what: str) -> np.ndarray:
    """``value`` flattened to ``size`` finite floats (``what`` says what they are)."""
    try:
        a = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: needs {size} {what}, got {value!r}") from exc
    if a.size != size or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: needs {size} finite {what}, got {a.size} values")
    return a
