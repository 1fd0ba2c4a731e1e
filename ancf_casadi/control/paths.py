"""Path constraints and integral costs of an optimal-control problem, on the states at its nodes.

A quantity is a callable ``fn(x, v, mat)`` of the free coordinates' displacements and velocities and the
material vector (symbolic; e.g. built from :class:`~.outputs.StateOutputs`).  It is made one casadi
Function once and mapped over the nodes: the control nodes 1..N for single and multiple shooting, every
integrator step 1..K for the direct transcription (whose states are there).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import casadi as ca

Quantity = Callable[..., Any]


class NodeFunctions:
    """The node-wise helpers of :class:`~.ocp.OptimalControl` (a mixin: it reads the problem's ``Z``,
    ``n``, ``N``, ``m``, ``T``, ``mat`` and ``opti``)."""

    Z: ca.MX
    _Zsteps: ca.MX | None
    n: int
    N: int
    m: int
    T: ca.MX | float
    mat: ca.MX
    opti: ca.Opti

    def _states(self) -> tuple[ca.MX, int]:
        """The states at the nodes where the transcription has them, and the number of steps per node."""
        return (self._Zsteps, 1) if self._Zsteps is not None else (self.Z, self.m)

    def at_nodes(self, fn: Quantity) -> ca.MX:
        """``fn(x, v, mat)`` at the nodes 0..N (0..K for the direct transcription): a (rows x nodes)
        expression, one Function mapped over the nodes."""
        Z, _ = self._states()
        n, S = self.n, ca.MX.sym
        x, v, mat = S("x", n), S("v", n), S("mat", 3)
        expr = ca.vec(ca.MX(fn(x, v, mat)))
        f = ca.Function("node_quantity", [x, v, mat], [expr])
        return f.map(Z.shape[1], "serial")(Z[:n, :], Z[n : 2 * n, :], self.mat)

    def path(self, fn: Quantity, lower: float = -math.inf, upper: float = math.inf) -> ca.MX:
        """Constrain ``lower <= fn(x, v, mat) <= upper`` at every node after the start (every integrator
        step for the direct transcription, every control node otherwise); returns the values."""
        for name, bound in (("lower", lower), ("upper", upper)):
            if isinstance(bound, bool) or not isinstance(bound, (int, float)) or math.isnan(bound):
                raise ValueError(f"{name}: expected a number (or an infinity), got {bound!r}")
        if not callable(fn):
            raise ValueError(f"fn: a function (x, v, mat) of the states, got {fn!r}")
        if not (lower <= upper) or (math.isinf(lower) and math.isinf(upper)):
            raise ValueError(f"lower: need lower <= upper, not both infinite, got ({lower}, {upper})")
        vals = self.at_nodes(fn)[:, 1:]
        if math.isinf(lower):
            self.opti.subject_to(ca.vec(vals) <= upper)
        elif math.isinf(upper):
            self.opti.subject_to(ca.vec(vals) >= lower)
        else:
            self.opti.subject_to(self.opti.bounded(lower, ca.vec(vals), upper))
        return vals

    def integral(self, fn: Quantity) -> ca.MX:
        """The integral over the horizon of the scalar ``fn(x, v, mat)`` by the trapezoidal rule on the
        nodes (the control nodes; the step nodes for the direct transcription)."""
        vals = self.at_nodes(fn)
        if vals.shape[0] != 1:
            raise ValueError(f"fn: an integral needs a scalar quantity, got {vals.shape[0]} rows")
        Z, per = self._states()
        h = self.T / (self.N * self.m) * per
        return h * (ca.sum2(vals) - 0.5 * (vals[0] + vals[-1]))
