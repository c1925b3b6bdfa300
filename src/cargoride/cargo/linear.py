"""Which records are linear combinations of others: the few records the spectra must transform.

A rigid pallet moves in three coordinates, so every cargo item's acceleration along x, y and z
is a linear combination of the pallet's heave, pitch and roll accelerations
(:mod:`cargoride.cargo.kinematics`): ``h theta''``, ``-h phi''`` and
``z'' - x theta'' + y phi''``. The 3 n records of n items span three signals. Welch's PSD and
the shock response filter are linear in the record, so they need to transform only a basis
(:func:`cargoride.cargo.spectra.acceleration_psd`,
:func:`cargoride.cargo.shock.shock_response_spectrum_by_scaling`).

:func:`linear_basis` finds the basis greedily from the records themselves, in their order: a
record joins the basis unless it equals a combination of the basis records to ``rtol`` of its
own peak, checked sample by sample (the combination is computed and compared, not estimated
from the normal equations, so an ill-conditioned fit simply adds the record to the basis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from cargoride.errors import InputError


@dataclass(frozen=True)
class LinearBasis:
    """Records as combinations of a few of them.

    Attributes
    ----------
    basis : (n_basis,) indices of the records that span the others (in record order).
    weights : (n_records, n_basis) record ``r`` equals ``weights[r] @ records[basis]`` to the
        fit's ``rtol`` of its peak; a basis record has a single 1, a record that is a scaling
        ``c x`` of one basis record a single ``c`` (every other weight exactly 0), an all-zero
        record all zeros.
    """

    basis: np.ndarray
    weights: np.ndarray

    def scaling(self) -> tuple[np.ndarray, np.ndarray]:
        """Each record as a scaling of one basis record, where it is one.

        Returns
        -------
        (column, factor): the column of ``weights`` (the basis record) and the factor ``c`` of
        each record whose weights have at most one non-zero entry; column -1 (factor 0) for a
        record that mixes several basis records. An all-zero record is column 0, factor 0
        (column -1 if there is no basis: every record is all zero).
        """
        if self.weights.shape[1] == 0:
            return np.full(self.weights.shape[0], -1), np.zeros(self.weights.shape[0])
        nonzero = self.weights != 0.0
        single = nonzero.sum(axis=1) <= 1
        column = np.where(single, np.argmax(nonzero, axis=1), -1)
        factor = np.where(single, self.weights[np.arange(self.weights.shape[0]), column], 0.0)
        return column, factor


def linear_basis(records: np.ndarray, rtol: float = 1e-12) -> LinearBasis:
    """Find a basis of records and every record's weights on it.

    Parameters
    ----------
    records : (n, n_time) signals.
    rtol : a record is a combination ``w @ records[basis]`` when
        ``max |x - w @ records[basis]| <= rtol max |x|``; a scaling of one basis record is
        tried first (least-squares factor), then the least-squares combination of all. A
        record that is not finite everywhere is a basis record of its own and is not used to
        fit the others.

    Returns
    -------
    LinearBasis
        The basis indices and the weights.

    Examples
    --------
    >>> x = np.array([[1.0, -2.0, 3.0, 0.0], [-0.5, 1.0, -1.5, 0.0], [1.0, 1.0, 0.0, 1.0],
    ...               [3.0, -3.0, 6.0, 1.0]])
    >>> fit = linear_basis(x)
    >>> fit.basis.tolist(), fit.weights.round(12).tolist()
    ([0, 2], [[1.0, 0.0], [-0.5, 0.0], [0.0, 1.0], [2.0, 1.0]])
    """
    x = np.ascontiguousarray(np.asarray(records, dtype=float))
    if x.ndim != 2:
        raise InputError("records", x.shape, "an array of shape (n_records, n_time)")
    if not rtol >= 0.0:
        raise InputError("rtol", rtol, "a tolerance >= 0")
    finite = np.flatnonzero(np.isfinite(x).all(axis=1))
    weights = np.zeros((finite.size, finite.size))
    basis = np.zeros(finite.size, dtype=np.int64)
    count = _fit(np.ascontiguousarray(x[finite]), float(rtol), weights, basis)
    if finite.size == x.shape[0]:
        return LinearBasis(basis[:count].copy(), np.ascontiguousarray(weights[:, :count]))
    # a record with NaN or inf (an item a case does not have) is its own basis record
    others = np.setdiff1d(np.arange(x.shape[0]), finite)
    order = np.concatenate([finite[basis[:count]], others])
    full = np.zeros((x.shape[0], order.size))
    full[finite, :count] = weights[:, :count]
    full[others, count + np.arange(others.size)] = 1.0
    sort = np.argsort(order, kind="stable")
    return LinearBasis(order[sort], np.ascontiguousarray(full[:, sort]))


def check_basis(basis: LinearBasis, n_records: int) -> LinearBasis:
    """Check that a basis found before is one of ``n_records`` records.

    Parameters
    ----------
    basis : a :func:`linear_basis` result.
    n_records : the number of records it is to describe.

    Returns
    -------
    ``basis`` if its weights have a row per record; else :class:`InputError`.
    """
    if basis.weights.shape[0] != n_records:
        raise InputError(
            "basis", f"weights for {basis.weights.shape[0]} records",
            f"the linear_basis of these {n_records} records",
        )  # fmt: skip
    return basis


CHUNK = 512  # samples a fit is checked over before it may stop early


@numba.njit(cache=True, error_model="numpy", fastmath={"reassoc"})
def _fit(x, rtol, weights, basis):  # type: ignore[no-untyped-def]
    """Greedy basis of the rows of ``x``: fills ``weights`` and ``basis``, returns its size.

    One pass over a record gives its peak, its square sum and its dot products with the basis
    records; a scaling is checked only against a basis record it is parallel to (cosine^2
    within 1e-9 of 1), in chunks that stop at the first one off by more than the tolerance,
    then the combination of all. Sums may be reassociated (``fastmath`` "reassoc") so that
    LLVM vectorises them: the weights are checked sample by sample anyway.
    """
    n_rec, n = x.shape
    gram = np.zeros((n_rec, n_rec))  # dot products of the basis records
    count = 0
    g = np.zeros(n_rec)
    for r in range(n_rec):
        size = 0.0
        xx = 0.0
        for t in range(n):  # simple loops: with "reassoc" LLVM vectorises each sum
            size = max(size, abs(x[r, t]))
        for t in range(n):
            xx += x[r, t] * x[r, t]
        for j in range(count):
            s = 0.0
            for t in range(n):
                s += x[r, t] * x[basis[j], t]
            g[j] = s
        if size == 0.0:
            continue  # all zero: weights stay zero
        tol = rtol * size
        done = False
        for j in range(count):  # a scaling of one basis record
            if g[j] * g[j] < (1.0 - 1e-9) * xx * gram[j, j]:
                continue  # not parallel
            c = g[j] / gram[j, j]
            worst = 0.0
            for start in range(0, n, CHUNK):  # vectorised chunks; stop at a bad one
                for t in range(start, min(n, start + CHUNK)):
                    worst = max(worst, abs(x[r, t] - c * x[basis[j], t]))
                if worst > tol:
                    break
            if worst <= tol:
                weights[r, j] = c
                done = True
                break
        if not done and count > 1:  # a combination of several
            try:
                w = np.linalg.solve(gram[:count, :count], g[:count])
            except Exception:  # singular to machine precision: no fit
                w = np.full(count, np.nan)
            if np.all(np.isfinite(w)):
                residual = x[r].copy()
                for j in range(count):
                    for t in range(n):
                        residual[t] -= w[j] * x[basis[j], t]
                worst = 0.0
                for t in range(n):
                    worst = max(worst, abs(residual[t]))
                if worst <= tol:
                    weights[r, :count] = w
                    done = True
        if not done:  # a new basis record
            basis[count] = r
            for j in range(count):
                gram[j, count] = gram[count, j] = g[j]
            gram[count, count] = xx
            weights[r, count] = 1.0
            count += 1
    return count


__all__ = ["LinearBasis", "check_basis", "linear_basis"]
