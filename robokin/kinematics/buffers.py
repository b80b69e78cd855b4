"""Output arrays of the batch engines, whose memory is reused once the caller lets go.

A large new array costs the kernel a page fault and the zeroing of every page
on first touch: for 1e6 full poses (128 MB) about as long as the compiled FK
itself. :func:`empty` hands out arrays of memory that earlier outputs gave
back: each array's base is a small holder object, and when the caller drops
the array and every view of it, the holder returns its memory to a bounded
pool (at most ``MAX_POOLED`` blocks, ``MAX_POOL_BYTES`` in all) instead of to
the operating system. Small arrays (below ``MIN_BYTES``) are plain
``np.empty``: malloc reuses those by itself. :func:`clear` empties the pool.

The arrays are ordinary C-contiguous float64 arrays (``flags.owndata`` is
False, as for any view); nothing is shared while a caller holds one.
"""

from __future__ import annotations

import numpy as np

MIN_BYTES = 8 << 20  # pooled from 8 MiB on
MAX_POOLED = 2  # blocks kept for reuse
MAX_POOL_BYTES = 1 << 30  # and at most 1 GiB in all

_pool: list[np.ndarray] = []  # free blocks (flat uint8 arrays owning their pages)


class _Holder:
    """The base of one handed-out array: owns its block, gives it back when collected."""

    def __init__(self, block: np.ndarray, shape: tuple[int, ...]):
        self.block = block
        self.__array_interface__ = {
            "data": (block.ctypes.data, False),
            "shape": shape,
            "typestr": "<f8",
            "version": 3,
        }

    def __del__(self):
        try:
            _give_back(self.block)
        except Exception:  # noqa: BLE001, S110 (interpreter shutdown: let the memory go)
            pass


def _give_back(block: np.ndarray) -> None:
    if len(_pool) >= MAX_POOLED or pooled_bytes() + block.nbytes > MAX_POOL_BYTES:
        return
    _pool.append(block)


def _take(nbytes: int) -> np.ndarray | None:
    """The smallest free block of nbytes to 2 nbytes (so a big block serves no small request)."""
    fits = [b for b in list(_pool) if nbytes <= b.nbytes <= 2 * nbytes]
    for block in sorted(fits, key=lambda b: b.nbytes):
        try:
            _pool.remove(block)  # another thread may have taken it
        except ValueError:
            continue
        return block
    return None


def empty(shape: tuple[int, ...]) -> np.ndarray:
    """An uninitialised C-contiguous float64 array of ``shape`` (pooled memory if large)."""
    shape = tuple(int(s) for s in shape)
    nbytes = 8 * int(np.prod(shape, dtype=np.int64))
    if nbytes < MIN_BYTES:
        return np.empty(shape)
    block = _take(nbytes)
    if block is None:
        block = np.empty(nbytes, dtype=np.uint8)
    return np.asarray(_Holder(block, shape))


def pooled_bytes() -> int:
    """Bytes held for reuse."""
    return sum(b.nbytes for b in list(_pool))


def clear() -> None:
    """Give the pooled memory back to the operating system."""
    _pool.clear()


__all__ = ["MAX_POOLED", "MAX_POOL_BYTES", "MIN_BYTES", "clear", "empty", "pooled_bytes"]
