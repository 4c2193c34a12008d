"""Forward-mode dual numbers ``a + b eps`` (eps^2 = 0), vectorised over numpy arrays.

The planner writes every algebraic relation of the reference once, generically, and
evaluates it either on plain arrays (values) or on ``Dual`` numbers whose
``d`` part carries the exact time derivative.  This gives q_dot, r_dot, u_dot, ...
of the reference exactly (to rounding), without hand-differentiated formulas and
without finite differences.  Only the operations the planner needs are provided.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["Dual", "value", "deriv", "sin", "cos", "sqrt", "atan2", "asin"]


class Dual:
    """A dual number ``v + d eps`` with array parts (same or broadcastable shapes).

    Parameters
    ----------
    v : array_like
        Value.
    d : array_like
        Derivative (with respect to time, in the planner).
    """

    __slots__ = ("v", "d")

    def __array_ufunc__(self, ufunc: Any, method: Any, *inputs: Any, **kwargs: Any) -> Any:
        """numpy ufuncs on Duals: np.sin / np.cos / np.sqrt / np.negative, and ndarray (op) Dual.

        So that the generic model and kinematics sources (written with np.sin, np.cos, operators)
        run on Duals unchanged; ``ndarray op Dual`` goes to Dual's reflected method as before.
        """
        if method != "__call__" or kwargs:
            return NotImplemented
        if len(inputs) == 1 and ufunc in _UNARY:
            return _UNARY[ufunc](inputs[0])
        if len(inputs) == 2 and ufunc in _BINARY:
            a, b = inputs
            forward, reflected = _BINARY[ufunc]
            if isinstance(a, Dual):
                return getattr(a, forward)(b)
            return getattr(b, reflected)(a)
        return NotImplemented

    def __init__(self, v: Any, d: Any) -> None:
        self.v = v
        self.d = d

    def __add__(self, o: Any) -> Any:
        if isinstance(o, Dual):
            return Dual(self.v + o.v, self.d + o.d)
        return Dual(self.v + o, self.d)

    __radd__ = __add__

    def __sub__(self, o: Any) -> Any:
        if isinstance(o, Dual):
            return Dual(self.v - o.v, self.d - o.d)
        return Dual(self.v - o, self.d)

    def __rsub__(self, o: Any) -> Any:
        return Dual(o - self.v, -self.d)

    def __neg__(self) -> Any:
        return Dual(-self.v, -self.d)

    def __mul__(self, o: Any) -> Any:
        if isinstance(o, Dual):
            return Dual(self.v * o.v, self.d * o.v + self.v * o.d)
        return Dual(self.v * o, self.d * o)

    __rmul__ = __mul__

    def __truediv__(self, o: Any) -> Any:
        if isinstance(o, Dual):
            return Dual(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
        return Dual(self.v / o, self.d / o)

    def __rtruediv__(self, o: Any) -> Any:
        return Dual(o / self.v, -o * self.d / (self.v * self.v))

    def __repr__(self) -> Any:
        return f"Dual({self.v!r}, {self.d!r})"


_BINARY = {
    np.add: ("__add__", "__radd__"),
    np.subtract: ("__sub__", "__rsub__"),
    np.multiply: ("__mul__", "__rmul__"),
    np.true_divide: ("__truediv__", "__rtruediv__"),
}


def value(x: Any) -> Any:
    """The value part of ``x`` (``x`` itself if it is not a ``Dual``)."""
    return x.v if isinstance(x, Dual) else x


def deriv(x: Any) -> Any:
    """The derivative part of ``x`` (zero if it is not a ``Dual``)."""
    return x.d if isinstance(x, Dual) else np.zeros_like(np.asarray(x, dtype=float))


def sin(x: Any) -> Any:
    if isinstance(x, Dual):
        return Dual(np.sin(x.v), np.cos(x.v) * x.d)
    return np.sin(x)


def cos(x: Any) -> Any:
    if isinstance(x, Dual):
        return Dual(np.cos(x.v), -np.sin(x.v) * x.d)
    return np.cos(x)


def sqrt(x: Any) -> Any:
    if isinstance(x, Dual):
        s = np.sqrt(x.v)
        return Dual(s, 0.5 * x.d / s)
    return np.sqrt(x)


def atan2(y: Any, x: Any) -> Any:
    """atan2 with d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)."""
    if isinstance(y, Dual) or isinstance(x, Dual):
        yv, xv = value(y), value(x)
        yd, xd = deriv(y), deriv(x)
        return Dual(np.arctan2(yv, xv), (xv * yd - yv * xd) / (xv * xv + yv * yv))
    return np.arctan2(y, x)


def asin(x: Any) -> Any:
    if isinstance(x, Dual):
        return Dual(np.arcsin(x.v), x.d / np.sqrt(1.0 - x.v * x.v))
    return np.arcsin(x)


_UNARY = {np.sin: sin, np.cos: cos, np.sqrt: sqrt, np.negative: Dual.__neg__}
