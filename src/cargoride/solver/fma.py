"""A fused multiply-add for compiled code: ``fma(a, b, c) = a * b + c`` with one rounding.

numba exposes no FMA, and its ``fastmath`` "contract" flag lets LLVM fuse wherever it likes,
which differs between the places a function is inlined. This intrinsic emits ``llvm.fma.f64``
itself, so every caller gets the same fused operation (one ``vfmadd`` instruction on any x86-64
CPU since 2013; a correctly rounded library call elsewhere).
"""

from __future__ import annotations

from collections.abc import Callable

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic


def _fma(typingctx, a, b, c):  # type: ignore[no-untyped-def]
    """``a * b + c`` rounded once (IEEE 754 fusedMultiplyAdd), for float64 arguments."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        double = ir.DoubleType()
        callee = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(double, [double, double, double]), "llvm.fma.f64"
        )
        values = [
            context.cast(builder, v, t, types.float64)
            for v, t in zip(args, signature.args, strict=True)
        ]
        return builder.call(callee, values)

    return sig, codegen


fma: Callable[[float, float, float], float] = intrinsic(_fma)  # type: ignore[assignment]

__all__ = ["fma"]
