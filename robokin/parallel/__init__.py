"""One executor interface for the heavy jobs (reachability maps, workspace, studies).

A job is a list of small, picklable *tasks*, a module-level function ``fn(task)``
that turns one task into a partial result, and a reduction folded over the
partial results **in task order**, so the answer never depends on which worker
ran what or when:

    from robokin.parallel import executor_for, run_job
    with executor_for(workers=None, dask=None) as ex:      # local processes, all cores
        total = run_job(ex, fn, tasks, reduce=add, initial=0.0)

Engines (chosen by name, one signature):

- ``local``: a :class:`concurrent.futures.ProcessPoolExecutor` (all cores by
  default; ``workers=1`` runs in this process), a progress bar on stderr when
  it is a terminal.
- ``dask``: a Dask distributed scheduler at a user-given address
  (``--dask tcp://host:8786``), through ``distributed.Client``; every wait on
  it is bounded (``--dask-timeout``, :mod:`robokin.parallel.dask_executor`).

Identical results for the same seed: chunk boundaries come from the job (its
size and cost), never from the number of workers, and chunk k draws its random
numbers from ``SeedSequence(seed).spawn(n)[k]`` (:func:`chunk_seeds`).
Only a bounded window of chunks is in flight, and partial results are folded as
soon as their predecessors are in, so the raw samples are never all in memory.
"""

from robokin.parallel.chunks import chunk_seeds, chunk_slices
from robokin.parallel.dask_executor import DaskExecutor
from robokin.parallel.executor import (
    ENGINES,
    Executor,
    LocalExecutor,
    executor_for,
    run_job,
)

__all__ = [
    "ENGINES",
    "DaskExecutor",
    "Executor",
    "LocalExecutor",
    "chunk_seeds",
    "chunk_slices",
    "executor_for",
    "run_job",
]
