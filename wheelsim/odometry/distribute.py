"""Running a drift study's blocks in this process or on Dask (``wheelsim[dask]``).

The unit of work is a fixed block of runs (:data:`wheelsim.odometry.perturb.BLOCK`), seeded
by its index; chunks are contiguous groups of blocks, and the blocks' moments are merged in
block order on the caller's side. So the result is the same to the last bit in this process,
on a LocalCluster of any size, or on a remote scheduler.
"""

from __future__ import annotations

import threading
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
        client = _connect(distributed, scheduler)
        with client:
            return _on(client, study, blocks, max(1, len(client.scheduler_info().get("workers", {}))))
    with _start_method():
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=":0", silence_logs=40)
    with cluster, distributed.Client(cluster) as client:
        return _on(client, study, blocks, int(workers or 1))


CONNECT_SECONDS = 10.0
"""How long a scheduler has to accept the connection, and again (plus a second) to answer Dask's handshake."""


def _connect(distributed: Any, scheduler: str, seconds: float = CONNECT_SECONDS) -> Any:
    """A Client of the scheduler at ``scheduler``, or an OptionError naming ``scheduler``.

    Dask's own timeout covers the connection, not the handshake after it: a server that
    accepts and stays silent (any HTTP server) would hang the study for ever, and one that
    answers with something else has its bytes read as a frame length (an exabyte
    allocation). So the client is made on a thread that gets a deadline, and whatever it
    raises is the address's fault, said in one line.
    """
    result: list[Any] = []

    def connect() -> None:
        try:
            result.append(distributed.Client(scheduler, timeout=f"{seconds:g}s"))
        except Exception as exc:  # anything a wrong address or a foreign server makes the client raise
            result.append(exc)

    thread = threading.Thread(target=connect, name="wheelsim-dask-connect", daemon=True)
    thread.start()
    deadline = 2 * seconds + 1
    thread.join(deadline)
    hint = "give a Dask scheduler's address, e.g. tcp://127.0.0.1:8786"
    if not result:
        raise OptionError(f"{scheduler} accepted the connection but gave no Dask handshake within "
                          f"{deadline:g} s: is it a Dask scheduler?", source="scheduler", hint=hint)
    if isinstance(result[0], BaseException):
        exc = result[0]
        reason = " ".join(str(exc).split())[:200] or type(exc).__name__
        if isinstance(exc, MemoryError):
            reason = "it answered with something that is not Dask's protocol"
        raise OptionError(f"cannot use the Dask scheduler at {scheduler}: {reason}", source="scheduler",
                          hint=hint)
    return result[0]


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
