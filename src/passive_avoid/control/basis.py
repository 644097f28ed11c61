"""Orthonormal bases ``Q`` of the damping design (eq:damping_matrix, eq:first_obstacle_basis).

The controllers never need these bases (see ``damping.h`` in :mod:`passive_avoid._core`):
``D`` is assembled from projectors, so it cannot depend on the arbitrary part of a
completion. This module builds the bases explicitly for plots, diagnostics and tests.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import as_points, behaved, broadcast_batch, infer_dimension


def orthonormal_basis(first: Any, second: Any = None) -> np.ndarray:
    """Orthonormal basis ``Q`` (columns) with ``q_1 ∝ first`` and ``q_2`` in ``span(q_1, second)``.

    ``q_2`` is the normalised part of ``second`` orthogonal to ``q_1`` (the paper's
    ``q_2^o ∝ q_1^f - p q_1^o``); where that part vanishes (``|p| = 1``) or ``second`` is
    omitted, ``q_2 .. q_N`` are any orthonormal completion (Householder QR). Works in any
    dimension and on batches: ``first`` of shape ``(..., N)`` gives ``(..., N, N)``.
    Where ``first`` is zero, ``q_1`` is an arbitrary unit vector.
    """
    n = infer_dimension(first, "first")
    a = behaved(as_points(first, "first", n))
    columns = [a[..., :, None]]
    if second is not None:
        b = behaved(as_points(second, "second", n, like="first"))
        broadcast_batch((a, b), ("first", "second"))
        columns.append(b[..., :, None])
    columns.append(np.broadcast_to(np.eye(n), (*a.shape[:-1], n, n)))
    q, r = np.linalg.qr(np.concatenate(columns, axis=-1), mode="complete")
    # make q_1 (and q_2) point along the inputs rather than against them
    diag = np.diagonal(r, axis1=-2, axis2=-1)[..., : len(columns) - 1]
    sign = np.where(diag < 0, -1.0, 1.0)
    q[..., :, : sign.shape[-1]] *= sign[..., None, :]
    return q
