"""The limbs' connected components against SciPy's csgraph, the reference."""

import numpy as np
import pytest
import scipy.sparse
from scipy.sparse.csgraph import connected_components

from pm_dhj.kinematics.limbs import component_labels


def _partition(labels):
    return sorted(sorted(np.flatnonzero(labels == v).tolist()) for v in np.unique(labels))


@pytest.mark.parametrize("seed", range(12))
def test_components_are_scipys(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 60))
    pairs = [tuple(int(v) for v in rng.integers(0, n, 2)) for _ in range(int(rng.integers(0, n)))]
    rows, cols = (list(s) for s in zip(*pairs)) if pairs else ([], [])
    graph = scipy.sparse.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    _, expected = connected_components(graph, directed=False)
    assert _partition(component_labels(n, pairs)) == _partition(expected)


def test_a_long_chain_is_one_component():
    n = 257  # a path of 256 edges needs all ceil(log2 n) squarings
    labels = component_labels(n, [(k, k + 1) for k in range(n - 1)])
    assert set(labels.tolist()) == {0}
