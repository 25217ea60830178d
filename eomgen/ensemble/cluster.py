"""Where an ensemble's chunks run: in this process one after the other, or on a Dask cluster
(a LocalCluster started here, or a running scheduler). Dask is imported only for a cluster, so
eomgen works without it (`pip install eomgen[dask]`)."""

from __future__ import annotations

import contextlib
import logging
import os
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from eomgen.errors import SpecError

DEFAULT_TIMEOUT = 10.0  # s to wait for a scheduler to answer
RETRIES = 2  # a chunk whose task fails (a worker lost, an error outside a member) runs again
INSTALL_HINT = "pip install 'eomgen[dask]' (Dask and dask.distributed)"

J = TypeVar("J")
C = TypeVar("C")
R = TypeVar("R")
V = TypeVar("V")
CACHED_VALUES = 8  # compiled or derived systems a worker keeps between chunks


class WorkerCache(Generic[V]):
    """Values built once per key in a worker process, shared by its threads (and by in-process
    workers); when CACHED_VALUES are held, a new key drops them all."""

    def __init__(self) -> None:
        self._values: dict[str, V] = {}
        self._lock = threading.Lock()

    def get(self, key: str, build: Callable[[], V]) -> V:
        """The value of `key`, built by `build()` the first time."""
        with self._lock:
            if key not in self._values:
                if len(self._values) >= CACHED_VALUES:
                    self._values.clear()
                self._values[key] = build()
            return self._values[key]

    def put(self, key: str, value: V) -> None:
        """Keep `value` for `key` unless one is already held."""
        with self._lock:
            self._values.setdefault(key, value)


@dataclass(frozen=True)
class ChunkFailure:
    """A chunk whose task still failed after RETRIES more tries: why."""

    message: str


def distributed_module() -> Any:
    """dask.distributed, or a SpecError saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise SpecError(None, "--dask needs Dask, which is not installed", INSTALL_HINT) from None
    return distributed


@contextlib.contextmanager
def connect(
    address: str | None = None, workers: int | None = None, timeout: float = DEFAULT_TIMEOUT
) -> Iterator[Any]:
    """A dask.distributed Client: of a LocalCluster of `workers` single-threaded processes
    (default: one per core) started here and stopped on exit, or of the scheduler at `address`
    (e.g. tcp://10.0.0.5:8786), given up with a SpecError when it does not answer in `timeout`
    seconds."""
    distributed = distributed_module()
    if address is None:
        count = workers if workers is not None else os.cpu_count() or 1
        if count < 1:
            raise SpecError(None, f"--workers must be at least 1, got {count}", "e.g. --workers 2")
        with (
            distributed.LocalCluster(
                n_workers=count,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port: 8787 may belong to another cluster
                silence_logs=logging.CRITICAL,
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            yield client
        return
    if not timeout > 0:
        raise SpecError(None, f"--dask-timeout must be > 0, got {timeout:g}", "e.g. 10")
    try:
        client = distributed.Client(address, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise SpecError(
            None,
            f"--dask {address}: no Dask scheduler answered within {timeout:g} s ({exc})",
            "start one with `dask scheduler` and `dask worker ADDRESS`, check the address and "
            "port, or give --dask without an address for a cluster on this machine",
        ) from None
    except (ValueError, TypeError) as exc:
        raise SpecError(
            None, f"--dask: '{address}' is not a scheduler address ({exc})", "e.g. tcp://host:8786"
        ) from None
    with client:
        yield client


def run_chunks(
    function: Callable[[C, J], R], job: J, chunks: Sequence[C], client: Any = None
) -> list[R | ChunkFailure]:
    """function(chunk, job) for every chunk, in the chunks' order: here when `client` is None,
    else as one task per chunk on the client's cluster (the job sent to each worker once), each
    retried RETRIES times before it is given up as a ChunkFailure."""
    if client is None:
        return [function(chunk, job) for chunk in chunks]
    distributed = distributed_module()
    shared = client.scatter(job, broadcast=True, hash=False)
    parts = client.scatter(list(chunks), hash=False)  # data, not part of the task graph
    futures = client.map(function, parts, [shared] * len(parts), retries=RETRIES, pure=False)
    distributed.wait(futures)
    results: list[R | ChunkFailure] = []
    for future in futures:
        if future.status == "finished":
            results.append(future.result())
        else:
            error = future.exception()
            results.append(ChunkFailure(f"{type(error).__name__}: {error}"))
    client.cancel([*futures, *parts, shared])
    return results


def chunked(count: int, size: int | None, client: Any = None) -> list[range]:
    """0..count-1 in consecutive ranges of `size` (default: about four per worker, so that a
    slow chunk does not hold the others up; one range without a cluster)."""
    if size is None:
        workers = len(client.scheduler_info().get("workers", {})) if client is not None else 0
        size = -(-count // (4 * workers)) if workers else count
    if size < 1:
        raise SpecError(None, f"--chunk must be at least 1, got {size}", "e.g. --chunk 16")
    return [range(start, min(start + size, count)) for start in range(0, count, size)]
