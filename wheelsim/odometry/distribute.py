"""Running a drift study's blocks in this process or on Dask (``wheelsim[dask]``).

The unit of work is a fixed block of runs (:data:`wheelsim.odometry.perturb.BLOCK`), seeded
by its index; chunks are contiguous groups of blocks, and the blocks' moments are merged in
block order on the caller's side. So the result is the same to the last bit in this process,
on a LocalCluster of any size, or on a remote scheduler.
"""

from __future__ import annotations

from typing import Any

from ..errors import OptionError
from .drift import Moments, Study, blocks_of, combine, run_blocks

INSTALL_HINT = "install the optional extra: pip install 'wheelsim[dask]' (dask.distributed)"
TASK_RUN_STEPS = 2_000_000
"""Run-steps per task, about a quarter of a second of one core: small enough that the
workers finish together (a slow one holds up the end by one task), large enough that Dask's
per-task cost (a few ms) stays in the noise."""


def _dask() -> Any:
    try:
        import distributed
    except ImportError:
        raise OptionError("running on several workers needs dask.distributed, which is not installed",
                          source="workers", hint=INSTALL_HINT) from None
    return distributed


def chunks(blocks: list[tuple[int, int]], parts: int) -> list[list[tuple[int, int]]]:
    """``blocks`` cut into at most ``parts`` contiguous, near-equal groups."""
    parts = max(1, min(parts, len(blocks)))
    size, extra = divmod(len(blocks), parts)
    out, start = [], 0
    for i in range(parts):
        stop = start + size + (i < extra)
        out.append(blocks[start:stop])
        start = stop
    return out


def run_study(study: Study, runs: int, workers: int | None = None, scheduler: str | None = None) -> Moments:
    """The merged moments of ``runs`` runs of ``study``.

    ``workers``: start a local dask.distributed cluster of that many single-threaded worker
    processes for this study. ``scheduler``: the address of a running Dask scheduler
    (``tcp://host:8786``). Neither: in this process.
    """
    blocks = blocks_of(runs)
    if workers is None and scheduler is None:
        return combine(run_blocks(study, blocks))
    if workers is not None and scheduler is not None:
        raise OptionError("give workers or a scheduler address, not both", source="workers")
    if workers is not None and (isinstance(workers, bool) or not 1 <= workers <= 256):
        raise OptionError(f"workers must be a whole number from 1 to 256, got {workers!r}", source="workers")
    distributed = _dask()
    if scheduler is not None:
        try:
            client = distributed.Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise OptionError(f"cannot reach the Dask scheduler: {exc}", source="scheduler",
                              hint="give its address, e.g. tcp://127.0.0.1:8786") from None
        with client:
            return _on(client, study, blocks, max(1, len(client.scheduler_info().get("workers", {}))))
    with _start_method():
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=":0", silence_logs=40)
    with cluster, distributed.Client(cluster) as client:
        return _on(client, study, blocks, int(workers or 1))


def _start_method() -> Any:
    """Dask configuration for a study's local cluster.

    Its worker processes start by forkserver where the platform has it: a clean
    single-threaded server that has imported Dask once forks each worker, which starts and
    stops in a fraction of the time of a fresh interpreter per worker (spawn, Dask's
    default), the fixed cost of every ``workers`` study. And they keep glibc's own trimming
    of freed memory: Dask's MALLOC_TRIM_THRESHOLD_ of 64 KiB, meant for long-lived clusters,
    hands every freed array back to the system and makes the next one fresh pages, which
    cost a study's worker about a tenth of its time.
    """
    import multiprocessing

    import dask

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    config: dict[str, Any] = {"distributed.nanny.pre-spawn-environ": environ}
    if "forkserver" in multiprocessing.get_all_start_methods():
        config["distributed.worker.multiprocessing-method"] = "forkserver"
    return dask.config.set(config)


def _on(client: Any, study: Study, blocks: list[tuple[int, int]], workers: int) -> Moments:
    shared = client.scatter(study, broadcast=True)
    # many tasks per worker, so that none waits for a slow one at the end
    work = sum(size for _, size in blocks) * study.steps
    pieces = chunks(blocks, max(2 * workers, work // TASK_RUN_STEPS))
    futures = client.map(run_blocks, [shared] * len(pieces), pieces, pure=False)
    parts = [moment for result in client.gather(futures) for moment in result]
    return combine(parts)
