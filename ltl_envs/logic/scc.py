"""Strongly connected components of a directed graph, and its cycles (thesis Alg. 2 and 15 use
SCCs to find accepting cycles).

One routine for the package: :func:`scipy.sparse.csgraph.connected_components` with
``connection="strong"`` (iterative, so no recursion on the graph's depth), plus the test every
emptiness check needs, which components hold a cycle.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["adjacency", "strongly_connected_components", "cyclic_components"]


def adjacency(succ: Sequence[Sequence[int]]) -> csr_matrix:
    """The ``n × n`` boolean adjacency matrix of successor lists ``succ[i]`` (duplicates allowed)."""
    n = len(succ)
    indptr = np.zeros(n + 1, dtype=np.int64)
    indptr[1:] = np.cumsum([len(s) for s in succ])
    indices = np.fromiter((j for s in succ for j in s), dtype=np.int64, count=int(indptr[-1]))
    return csr_matrix((np.ones(len(indices), dtype=bool), indices, indptr), shape=(n, n))


def strongly_connected_components(graph: csr_matrix | Sequence[Sequence[int]]) -> tuple[int, np.ndarray]:
    """``(n_components, labels)``: the SCC label of every node of ``graph``.

    ``graph`` is a square sparse adjacency matrix or successor lists.

    >>> n, labels = strongly_connected_components([[1], [0], [2], []])
    >>> n, bool(labels[0] == labels[1]), bool(labels[1] == labels[2])
    (3, True, False)
    """
    if not isinstance(graph, csr_matrix):
        graph = adjacency(graph)
    if graph.shape[0] == 0:
        return 0, np.zeros(0, dtype=np.int64)
    n, labels = connected_components(graph, directed=True, connection="strong")
    return int(n), labels.astype(np.int64, copy=False)


def cyclic_components(graph: csr_matrix | Sequence[Sequence[int]]) -> tuple[np.ndarray, np.ndarray]:
    """``(labels, cyclic)``: SCC labels and, per label, whether the component holds a cycle
    (more than one node, or one node with a self-loop).

    >>> labels, cyclic = cyclic_components([[1], [0], [2], []])
    >>> [bool(cyclic[labels[i]]) for i in range(4)]
    [True, True, True, False]
    """
    if not isinstance(graph, csr_matrix):
        graph = adjacency(graph)
    n_comp, labels = strongly_connected_components(graph)
    size = np.bincount(labels, minlength=n_comp)
    loops = graph.diagonal().astype(bool)
    cyclic = size > 1
    cyclic[labels[loops]] = True
    return labels, cyclic
