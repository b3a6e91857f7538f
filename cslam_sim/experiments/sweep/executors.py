"""Where a sweep's runs execute: in this process, in local worker processes, or on a Dask
cluster (``local``: a ``LocalCluster`` started here; ``tcp://...``: a running scheduler).

Every executor calls the same task, :func:`run_task`, once per run: it validates the
scenario, runs it with BLAS/OpenMP/OpenCV pinned to one thread, and returns a small
picklable outcome (the run's metrics, never its arrays). A run that raises comes back as
``status: failed`` with a one-line error and its traceback; the executor goes on with the
others. The outcome is handed to ``on_result`` as soon as it lands, so the caller can write
it to disk before the next run finishes.

Local workers are processes that die with the sweep: SIGTERM or SIGINT to the sweep
terminates them before it exits (:class:`SweepInterrupted`), and on Linux a worker also
receives SIGTERM from the kernel if the sweep is killed outright (``PR_SET_PDEATHSIG``).
On Linux the command line forks them from its own process once that has imported the
simulator single-threaded (:func:`early_workers`), so the import is paid once, not once
per worker; a worker started later (a replacement) is forked too while that process is
still single-threaded with the simulator imported, so it is ready at once. Elsewhere, and
from a process that runs threads (a sweep started from Python, usually), they are spawned.

A lost worker loses no run: a local worker that dies mid-run (killed, out of memory) is
replaced, and its run is started again on the replacement, up to :data:`LOST_RUN_RETRIES`
times (then it is recorded as failed); a run is recorded only from the outcome a worker
sent, so none is recorded twice. On Dask the scheduler does the same (its
``distributed.scheduler.allowed-failures``), and each run's result is released once it
is recorded, so a worker lost later does not make Dask compute a recorded run again.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator
from typing import Any

from cslam_sim.errors import ConfigError

ONE_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                  "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
"""Environment variables that pin the numerical libraries to one thread at import."""

OnResult = Callable[[Any, dict], None]
"""``on_result(spec, outcome)``: called in the sweep's process as each run finishes."""

OnLost = Callable[[Any, str, int], None]
"""``on_lost(spec, why, attempt)``: a local worker died during ``spec``'s run (``why``:
e.g. ``killed by SIGKILL``), which is started again as attempt number ``attempt``."""

LOST_RUN_RETRIES = 3
"""How many times a run whose worker died during it is started again before it is
recorded as failed (Dask's default ``distributed.scheduler.allowed-failures``, which the
``LocalCluster`` is given too): a run that kills every worker it lands on (one that
needs more memory than the machine has) ends, and a worker killed from outside costs
one retry."""


class SweepInterrupted(KeyboardInterrupt):
    """SIGTERM or SIGINT reached the sweep; its workers have been stopped."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


# -- the task --------------------------------------------------------------------------

@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """BLAS, OpenMP and OpenCV limited to one thread inside the block (restored after), so
    a run gives the same numbers in any process and workers do not oversubscribe cores."""
    from threadpoolctl import threadpool_limits

    cv2: Any = None
    with contextlib.suppress(ImportError):
        import cv2  # type: ignore[no-redef]
    before = cv2.getNumThreads() if cv2 is not None else None
    if cv2 is not None:
        cv2.setNumThreads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        if cv2 is not None:
            cv2.setNumThreads(before)


def run_task(data: dict, cache_dir: str | None = None) -> dict:
    """One run, never raising: ``{status: ok, metrics}`` or ``{status: failed, error,
    traceback}``, plus the run's own ``cpu_s`` and ``wall_s`` (this process's time).
    ``cache_dir``: the sweep's score cache folder (reused scores; same metrics)."""
    cpu0, wall0 = time.process_time(), time.perf_counter()
    try:
        from cslam_sim.experiments.run.mission import run_scenario
        from cslam_sim.experiments.run.score_cache import ScoreCache
        from cslam_sim.io.jsonsafe import to_jsonable
        from cslam_sim.scenario import scenario_from_dict

        cache = ScoreCache(cache_dir) if cache_dir else None
        with one_thread():
            metrics = run_scenario(scenario_from_dict(data), score_cache=cache, reuse_sensing=True).metrics
        out: dict = {"status": "ok", "metrics": to_jsonable(metrics)}
    except Exception as exc:  # noqa: BLE001 - a failed run is recorded, not fatal
        if _RECEIVED:
            # the interrupt landed in a library's C code, which turned it into another
            # error: the run was stopped, it did not fail (recording it would skip it on resume)
            raise SweepInterrupted(_RECEIVED[-1]) from exc
        out = {"status": "failed", "error": one_line_error(exc), "traceback": traceback.format_exc()}
    out["cpu_s"] = time.process_time() - cpu0
    out["wall_s"] = time.perf_counter() - wall0
    return out


def one_line_error(exc: BaseException) -> str:
    """``Type: message`` on one line (the first line of the message, at most 300 chars)."""
    text = str(exc).strip().splitlines()
    msg = f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
    return msg if len(msg) <= 300 else msg[:297] + "..."


def failed(error: str) -> dict:
    """The outcome of a run whose worker did not return one."""
    return {"status": "failed", "error": error, "traceback": error + "\n", "cpu_s": None, "wall_s": None}


# -- signals ---------------------------------------------------------------------------

_RECEIVED: list[int] = []
"""Signals :func:`stop_on_signals` caught in this process (cleared when it is entered)."""


@contextlib.contextmanager
def stop_on_signals() -> Iterator[None]:
    """Turn SIGTERM (and SIGINT) into :class:`SweepInterrupted` in the main thread, so the
    executors' ``finally`` blocks stop their workers before the process exits."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        _RECEIVED.append(signum)
        raise SweepInterrupted(signum)

    _RECEIVED.clear()
    previous = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


# -- in this process -------------------------------------------------------------------

def run_inline(todo: list, on_result: OnResult, cache_dir: str | None = None) -> None:
    """Run one after another in this process."""
    for spec in todo:
        on_result(spec, run_task(spec.data, cache_dir))


# -- local worker processes ------------------------------------------------------------

WORKER_NAME = "cslam-worker"
"""A local worker's process name (``ps``, ``top``, ``/proc/PID/comm`` on Linux)."""


def _die_with_parent(parent_pid: int) -> None:
    """Ask the kernel to SIGTERM this process when its parent dies, and name it (Linux)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes

            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
            libc.prctl(15, WORKER_NAME.encode(), 0, 0, 0)  # 15 = PR_SET_NAME
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


def _worker_main(conn: Any, parent_pid: int) -> None:
    """A local worker: import the simulator, then receive ``(index, task, data, cache_dir)``
    and send back ``(index, task(data, cache_dir))``; stop on ``None`` or when the sweep's
    end of the pipe closes."""
    _die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    with contextlib.suppress(ImportError):  # ahead of the first run; a real error shows there
        import cslam_sim.experiments.run.mission  # noqa: F401
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        index, task, data, cache_dir = msg
        conn.send((index, task(data, cache_dir)))


class _Worker:
    def __init__(self, ctx: Any) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, os.getpid()), daemon=True,
                                name="cslam-sweep-worker")
        self.proc.start()
        child.close()
        self.task: int | None = None
        """The index of the run this worker holds (None: idle)."""
        self.delivered = False
        """Whether its run reached the worker (False: the pipe was broken when it was sent)."""
        self.group: Any = None
        """The group of the last run this worker was given (``run_processes``)."""

    def stop(self, timeout_s: float) -> None:
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(timeout_s)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(timeout_s)
        self.conn.close()


def _fork_is_safe() -> bool:
    """Forking copies this process, which is safe while it runs a single thread (no BLAS
    or OpenMP pool, no helper thread holding a lock); Linux only."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        return len(os.listdir("/proc/self/task")) == 1
    except OSError:
        return False


@contextlib.contextmanager
def early_workers(n: int) -> Iterator[list[_Worker]]:
    """Start ``n`` local workers now (none if ``n`` < 2), for :func:`run_processes`'s
    ``started``; those not taken are stopped on exit.

    On Linux this process first imports the simulator with the numerical libraries pinned
    to one thread, so it stays single-threaded, and forks the workers: they share its
    imports instead of each importing everything again (on two cores that is seconds of
    CPU the runs would wait for). Elsewhere, or if this process already runs threads, the
    workers are spawned."""
    import multiprocessing as mp

    started: list[_Worker] = []
    try:
        if n > 1:
            with _pinned_env():
                if sys.platform.startswith("linux"):
                    import cslam_sim.experiments.run.mission  # noqa: F401 - the forked workers inherit it
                ctx = mp.get_context("fork" if _fork_is_safe() else "spawn")
                started.extend(_Worker(ctx) for _ in range(n))
        yield started
    finally:
        for w in started:
            w.stop(2.0)


@contextlib.contextmanager
def _pinned_env() -> Iterator[None]:
    """Spawned children inherit this environment: one thread for every numeric library."""
    saved = {k: os.environ.get(k) for k in ONE_THREAD_ENV}
    os.environ.update({k: "1" for k in ONE_THREAD_ENV})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def next_task(queue: deque, groups: list, mine: Any, others: set) -> int:
    """The queued run a free worker takes: the first of its own last group (``mine``), else
    the first of a group no other worker is on (``others``), else the first in the queue.
    A group is a set of runs that sense alike, so a worker keeps replaying its sensing and
    two workers do not sense the same mission twice. Removes it from ``queue``."""
    pick = next((i for i in queue if groups[i] == mine), None) if mine is not None else None
    if pick is None:
        pick = next((i for i in queue if groups[i] not in others), queue[0])
    queue.remove(pick)
    return pick


def run_processes(todo: list, on_result: OnResult, workers: int, cache_dir: str | None = None,
                  started: list[_Worker] | None = None,
                  group: Callable[[Any], Any] | None = None, on_lost: OnLost | None = None,
                  task: Callable[[dict, str | None], dict] = run_task,
                  retries: int = LOST_RUN_RETRIES) -> None:
    """Run on ``workers`` local processes, one run at a time per worker: first the live ones
    of ``started`` (taken from that list), then new ones (forked where :func:`_fork_is_safe`
    and the simulator is imported, else spawned). ``group(spec)``: runs
    of one group go to the same worker where they can (:func:`next_task`); without it, in
    order. ``task``: what a worker calls per run (:func:`run_task`; a module-level function).

    A worker that dies during a run is replaced and the run goes to the replacement first
    (``on_lost`` is told); after ``retries`` such restarts a further death records the run
    as failed (``WorkerDied``). Only an outcome a worker sent is recorded, so every run is
    passed to ``on_result`` exactly once."""
    import multiprocessing as mp
    from multiprocessing.connection import wait

    queue = deque(range(len(todo)))
    lost: deque[int] = deque()  # runs whose worker died during them: started again first
    deaths = [0] * len(todo)
    groups = [group(spec) for spec in todo] if group is not None else list(range(len(todo)))
    pool: list[_Worker] = []

    def start() -> _Worker:
        while started:
            w = started.pop(0)
            if w.proc.is_alive():
                pool.append(w)
                return w
            w.stop(1.0)
        # forked if safe and the simulator is imported (ready at once, nothing to import)
        fork = _fork_is_safe() and "cslam_sim.experiments.run.mission" in sys.modules
        with _pinned_env():
            w = _Worker(mp.get_context("fork" if fork else "spawn"))
        pool.append(w)
        return w

    def assign(w: _Worker) -> None:
        if lost:
            w.task = lost.popleft()
        elif queue:
            others = {groups[x.task] for x in pool if x is not w and x.task is not None}
            w.task = next_task(queue, groups, w.group, others)
        else:
            w.task = None
            return
        w.group = groups[w.task]
        try:
            w.conn.send((w.task, task, todo[w.task].data, cache_dir))
            w.delivered = True
        except OSError:  # the worker died while idle: its sentinel is ready, handled below
            w.delivered = False

    def worker_died(w: _Worker) -> None:
        index = w.task
        assert index is not None
        w.proc.join(1.0)
        code = w.proc.exitcode
        why = f"killed by {signal.Signals(-code).name}" if code and code < 0 else f"exit code {code}"
        w.stop(1.0)
        pool.remove(w)
        if w.delivered:
            deaths[index] += 1
        if deaths[index] > retries:
            on_result(todo[index], failed(f"WorkerDied: the worker process died during the run, "
                                          f"{deaths[index]} times (the last: {why})"))
        else:
            lost.append(index)
            if on_lost is not None and w.delivered:
                on_lost(todo[index], why, deaths[index] + 1)
        if lost or queue:
            assign(start())

    try:
        for _ in range(min(workers, len(todo))):
            assign(start())
        while any(w.task is not None for w in pool):
            busy = [w for w in pool if w.task is not None]
            ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy]))
            for w in busy:
                if w.conn in ready:
                    try:
                        index, outcome = w.conn.recv()
                    except (EOFError, OSError):
                        worker_died(w)
                        continue
                elif w.proc.sentinel in ready:
                    worker_died(w)
                    continue
                else:
                    continue
                on_result(todo[index], outcome)
                assign(w)
        for w in pool:
            with contextlib.suppress(OSError):
                w.conn.send(None)
    finally:
        for w in pool:
            w.stop(2.0)


# -- Dask ------------------------------------------------------------------------------

def check_scheduler(address: str) -> None:
    """``local`` or a scheduler URL (``tcp://host:port``, ``tls://``, ``inproc://``...)."""
    if address != "local" and "://" not in address:
        raise ConfigError("--scheduler", f"{address!r}: give 'local' or a scheduler address like tcp://host:8786")


def run_dask(todo: list, on_result: OnResult, scheduler: str, workers: int,
             cache_dir: str | None = None) -> None:
    """Run one Dask task per run: on a ``LocalCluster`` of ``workers`` single-threaded
    processes (``scheduler='local'``) or on the scheduler at that address.

    A worker lost mid-run is the scheduler's to handle: it starts the run again on another
    worker (the ``LocalCluster``'s nanny also restarts the lost one), and a run that was on
    :data:`LOST_RUN_RETRIES` + 1 lost workers comes back as ``KilledWorker``, recorded as
    failed. Each run's future is released as soon as it is recorded, so losing the worker
    that holds a recorded result does not make the scheduler compute that run again."""
    check_scheduler(scheduler)
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ConfigError("--scheduler", "needs Dask: pip install 'cslam_sim[distributed]'") from None
    cluster = None
    client = None
    pending: dict = {}  # key -> future of the runs not recorded yet
    try:
        if scheduler == "local":
            import dask

            # the workers' sampling profiler costs CPU and a run needs none of it
            settings = {"distributed.worker.profile.enabled": False,
                        "distributed.scheduler.allowed-failures": LOST_RUN_RETRIES}
            with _pinned_env(), dask.config.set(settings):
                cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                                       dashboard_address=None, env={k: "1" for k in ONE_THREAD_ENV})
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise ConfigError("--scheduler", f"cannot reach {scheduler} ({exc})") from None
        by_key = {}
        for spec in todo:
            fut = client.submit(run_task, spec.data, cache_dir, key=f"cslam-run-{spec.run_id}", pure=False)
            pending[fut.key] = fut
            by_key[fut.key] = spec
        done = as_completed(list(pending.values()))
        for fut in done:
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker: fail this run only
                outcome = failed(one_line_error(exc))
            on_result(by_key[fut.key], outcome)
            # the last reference: the scheduler forgets the result (no recompute if its worker goes)
            del pending[fut.key]
            fut.release()
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                if pending:
                    client.cancel(list(pending.values()))
            with contextlib.suppress(Exception):
                client.close()
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()
