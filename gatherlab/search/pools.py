"""Where a search's tasks run: ``--jobs N`` worker processes on this machine, or
the workers of a Dask cluster (``--executor dask --address``). Every search hands
its tasks out in a fixed order and takes the results in that order, so its answer
is the same with any pool."""
from __future__ import annotations

from ..errors import GatherlabError
from ..guard import stop_pool, worker_init, worker_state

EXECUTORS = ("process", "dask")
MAX_JOBS = 256


def check_executor(executor: str, address) -> None:
    """``--executor`` and ``--address``, checked together."""
    if executor not in EXECUTORS:
        raise GatherlabError(f"--executor is process or dask, got {executor!r}")
    if executor == "dask" and not address:
        raise GatherlabError("--executor dask needs --address tcp://HOST:PORT of a Dask scheduler")
    if address and executor != "dask":
        raise GatherlabError("--address is the Dask scheduler's: use it with --executor dask")


def _with_state(state: dict, fn, *args):
    """A task on a Dask worker, under the limits of the search that sent it."""
    worker_init(state)
    return fn(*args)


class ProcessPool:
    """``--jobs N`` on this machine: a pool of worker processes."""

    def __init__(self, jobs: int):
        from concurrent.futures import ProcessPoolExecutor

        self.size = jobs
        # the workers get this process's limits, stop quietly on Ctrl-C or SIGTERM (the search reports the
        # interrupt, once), and end when this process dies, even of kill -9
        self.ex = ProcessPoolExecutor(max_workers=jobs, initializer=worker_init, initargs=(worker_state(),))

    def submit(self, fn, *args):
        return self.ex.submit(fn, *args)

    def map(self, fn, arglists) -> list:
        return [f.result() for f in [self.ex.submit(fn, *a) for a in arglists]]

    def close(self, interrupted: bool = False) -> None:
        """Shut the pool down; interrupted, at once: the workers' tasks in flight
        are given up (their results were not yet the hunt's) and the workers
        stopped, so Ctrl-C or SIGTERM never waits for a long chunk."""
        stop_pool(self.ex, interrupted)


class DaskPool:
    """``--executor dask --address tcp://HOST:PORT``: the workers of a Dask cluster."""

    def __init__(self, address: str):
        try:
            from distributed import Client
        except ImportError:
            raise GatherlabError("--executor dask needs dask.distributed: pip install 'gatherlab[cluster]'") from None
        try:
            self.client = Client(address, timeout=10)
        except (OSError, TimeoutError, ValueError) as e:
            raise GatherlabError(f"--address {address}: no Dask scheduler answered ({e})") from None
        self.size = max(1, sum(self.client.nthreads().values()))
        self.state = {**worker_state(), "parent": None}  # (the pid of this process is not the workers' machine's)

    def submit(self, fn, *args):
        return self.client.submit(_with_state, self.state, fn, *args, pure=False)

    def map(self, fn, arglists) -> list:
        return self.client.gather([self.submit(fn, *a) for a in arglists])

    def close(self, interrupted: bool = False) -> None:
        self.client.close()
