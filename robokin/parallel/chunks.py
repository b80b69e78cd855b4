"""Chunks sized from the job, and one independent seed per chunk."""

from __future__ import annotations

import numpy as np


def chunk_slices(
    n_items: int, cost_per_item: float = 1.0, target_cost: float = 2.0e4, max_chunks: int = 4096
) -> list[slice]:
    """Split ``n_items`` into contiguous chunks of about ``target_cost`` each.

    The split depends on the job only (never on the number of workers), so a
    seeded job gives the same chunks, hence the same result, on any engine.

    Args:
        n_items: Number of work items (voxels, samples...).
        cost_per_item: Relative cost of one item (e.g. IK queries per voxel).
        target_cost: Cost units per chunk (large enough to amortise the
            per-task overhead of a process pool or a Dask scheduler, ~1 ms).
        max_chunks: Upper bound on the number of chunks.

    Returns:
        Slices covering range(n_items) in order (empty list for no items).
    """
    n_items = int(n_items)
    if n_items <= 0:
        return []
    per = max(1, int(target_cost / max(float(cost_per_item), 1e-12)))
    n_chunks = min(max_chunks, -(-n_items // per))
    edges = np.linspace(0, n_items, n_chunks + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def chunk_seeds(seed, n: int) -> list[np.random.SeedSequence]:
    """``n`` independent child seeds of ``SeedSequence(seed)`` (one per chunk).

    ``seed`` is an int, None, or a SeedSequence (whose children are spawned).
    """
    if isinstance(seed, np.random.SeedSequence):
        return seed.spawn(int(n))
    return np.random.SeedSequence(seed).spawn(int(n))


__all__ = ["chunk_seeds", "chunk_slices"]
