"""numba pipelines for the compiled model and integrators: LLVM's SLP vectoriser switched on.

numba leaves LLVM's superword-level-parallelism (SLP) vectoriser off by default
(``numba.config.SLP_VECTORIZE = 0``, since numba 0.57, after miscompilations reported with
LLVM 11). Without it, independent operations on neighbouring data stay scalar: the ten
register sums of :func:`cargoride.solver.kernel.rhs`, the state loops of the integrator.
:class:`VectorisingCompiler` compiles a function with the vectoriser on; the switch is numba's
global setting, set and restored around the function's whole pipeline, which numba runs under
its global compiler lock, so no other compilation sees it. Functions a vectorised function calls
are compiled inside its pipeline and linked into its module before LLVM optimises that module,
so they are vectorised with it.

Without fast-math flags the vectoriser changes no result: it packs the same IEEE operations
(the fused multiply-adds of :mod:`cargoride.solver.fma` included) into vector instructions, so
the results are bit-identical with it on or off (``tests/test_solver.py`` compiles both ways and
compares). It makes a ten-second ISO scenario about 14 % faster
(``benchmarks/bench_single.py``). Setting the environment variable ``NUMBA_SLP_VECTORIZE=0``
keeps it off here too (a safety valve should a future LLVM miscompile with it).
"""

from __future__ import annotations

import os
from typing import Any

import numba
from numba.core.compiler import CompilerBase, DefaultPassBuilder


class VectorisingCompiler(CompilerBase):
    """numba's nopython pipeline, run with LLVM's SLP vectoriser on."""

    def define_pipelines(self):  # type: ignore[no-untyped-def]
        return [DefaultPassBuilder.define_nopython_pipeline(self.state)]

    def _compile_core(self) -> Any:
        config: Any = numba.config
        previous = config.SLP_VECTORIZE
        config.SLP_VECTORIZE = 0 if os.environ.get("NUMBA_SLP_VECTORIZE") == "0" else 1
        try:
            return super()._compile_core()  # type: ignore[no-untyped-call]
        finally:
            config.SLP_VECTORIZE = previous


__all__ = ["VectorisingCompiler"]
