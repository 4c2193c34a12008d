"""Helpers of the NMPC's QP step (:mod:`auvtrack.control.nmpc`): solver options, buffered CasADi maps."""

from __future__ import annotations

from typing import Any

import numpy as np

from .nmpc_model import N_U

__all__ = ["BufferedMap", "qp_options", "runs"]


def qp_options(name: str) -> dict[str, Any]:
    if name == "qpoases":
        return {"printLevel": "none", "error_on_fail": False}
    if name == "osqp":
        return {"osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7, "polish": True}, "error_on_fail": False}
    if name == "qrqp":
        return {"print_iter": False, "print_header": False, "error_on_fail": False}
    return {"error_on_fail": False}


class BufferedMap:
    """A mapped CasADi function [f, df/dx, df/du] evaluated in place on numpy buffers (no DM copies).

    Arguments (cnt, n) C-contiguous = CasADi's column-major (n, cnt); outputs returned as
    f (cnt, n), df/dx (cnt, n, n), df/du (cnt, n, N_U), views of reused buffers."""

    def __init__(self, fn: Any, cnt: int, n: int) -> None:
        self._buf, self._eval = fn.buffer()
        self._cnt, self._n = cnt, n
        self._out = (np.empty((cnt, n)), np.empty(cnt * n * n), np.empty(cnt * n * N_U))
        for i, a in enumerate(self._out):
            self._buf.set_res(i, memoryview(a))  # type: ignore[arg-type]
        self._args: tuple[np.ndarray, ...] = ()

    def __call__(self, x: np.ndarray, u: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self._args = (x, u, d)  # keep the argument buffers alive during the call
        for i, a in enumerate(self._args):
            self._buf.set_arg(i, memoryview(a))  # type: ignore[arg-type]
        self._eval()
        cnt, n = self._cnt, self._n
        f, jx, ju = self._out
        return f, jx.reshape(cnt, n, n).transpose(0, 2, 1), ju.reshape(cnt, N_U, n).transpose(0, 2, 1)


def runs(values: np.ndarray) -> list[tuple[float, int]]:
    """Consecutive runs of equal values: [(value, count), ...]."""
    out: list[tuple[float, int]] = []
    for v in values.tolist():
        if out and out[-1][0] == v:
            out[-1] = (v, out[-1][1] + 1)
        else:
            out.append((v, 1))
    return out
