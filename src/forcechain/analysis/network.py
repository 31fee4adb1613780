"""The force network of one snapshot, read from files (no engine): which disks form a
cluster that spans the box. The one Python statement of the spanning rule
(docs/model.md#observables) (the
engine's is host/Percolation.h); tests/unit/test_percolation.py checks both agree."""

from __future__ import annotations

import numpy as np


def spanning_disks(members: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Disks of the clusters (contacts among ``members``) that join left to right or
    bottom to top; i, j the contacts (j < 0: walls -1..-4)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(members)
    inner = (j >= 0) & members[i] & members[np.maximum(j, 0)]
    graph = coo_matrix((np.ones(inner.sum()), (i[inner], j[inner])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    touching = {w: set(label[i[(j == w) & members[i]]].tolist()) for w in (-1, -2, -3, -4)}
    span = (touching[-1] & touching[-2]) | (touching[-3] & touching[-4])
    return members & np.isin(label, list(span))
