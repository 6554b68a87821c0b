"""Where ``furscene batch`` runs its jobs: local spawn processes, a Ray cluster or a Dask cluster.

Each engine runs :func:`furscene.app.batch_render.render_job` in worker
processes that keep their renderer across jobs, and offers the same four
calls to the driver: ``submit(job)`` a handle, ``done(handles, timeout)``
the finished ``(handle, result)`` pairs, ``close()`` and, for a second
Ctrl-C, ``kill()``. A worker that dies gives a failed result, not an
exception. Ray and Dask are optional extras (``furscene[ray]``,
``furscene[dask]``); a missing one is a one-line error naming the extra.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from .batch_render import render_job

__all__ = ["ENGINES", "make_engine", "LocalEngine", "RayEngine", "DaskEngine"]

ENGINES = ("local", "ray", "dask")


def _failed(job: dict, error: str) -> dict:
    return {"key": job["key"], "hash": job["hash"], "line": job["line"], "ok": False, "error": error,
            "images": 0, "cold": False, "render_ms": 0.0, "ms": 0.0, "cpu_ms": 0.0}


def _package_root() -> str:
    return str(Path(__file__).resolve().parents[2])


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group: the parent stops the batch, the workers finish their job
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalEngine:
    """``workers`` processes on this machine, started with ``spawn`` (a forked GL context hangs)."""

    name = "local"

    def __init__(self, workers: int):
        self.workers = workers
        self._pool = self._new_pool()
        self._jobs: Dict[cf.Future, dict] = {}

    def _new_pool(self):
        return cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"),
                                      initializer=_ignore_sigint)

    def submit(self, job: dict):
        try:
            fut = self._pool.submit(render_job, job)
        except cf.process.BrokenProcessPool:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = self._new_pool()
            fut = self._pool.submit(render_job, job)
        self._jobs[fut] = job
        return fut

    def done(self, handles, timeout: float) -> List[Tuple[object, dict]]:
        finished, _ = cf.wait(handles, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        out = []
        for fut in finished:
            job = self._jobs.pop(fut)
            try:
                out.append((fut, fut.result()))
            except Exception as exc:  # noqa: BLE001  (the worker process died under this job)
                out.append((fut, _failed(job, f"worker process died: {type(exc).__name__}: {exc}".strip())))
        return out

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def kill(self) -> None:
        # no public call ends a ProcessPoolExecutor's busy workers before Python 3.14's terminate_workers
        for proc in list(getattr(self._pool, "_processes", {}).values()):
            proc.terminate()
        self._pool.shutdown(wait=False, cancel_futures=True)


class RayEngine:
    """Ray tasks: ``address`` an existing cluster, else a local one of ``workers`` CPUs; Ray keeps each
    worker process (and so its renderer) across tasks."""

    name = "ray"

    def __init__(self, workers: int, address: Optional[str] = None):
        try:
            import ray
        except ImportError:
            raise ValueError("--engine ray needs Ray: pip install 'furscene[ray]'") from None
        self._ray = ray
        self._own = not ray.is_initialized()
        if self._own:
            if address:
                ray.init(address=address, logging_level="ERROR", log_to_driver=False)
            else:
                path = os.pathsep.join(p for p in (_package_root(), os.environ.get("PYTHONPATH")) if p)
                ray.init(num_cpus=workers, include_dashboard=False, logging_level="ERROR", log_to_driver=False,
                         runtime_env={"env_vars": {"PYTHONPATH": path}})
        self.workers = int(ray.cluster_resources().get("CPU", workers)) if address else workers
        self._task = ray.remote(num_cpus=1, max_retries=0)(render_job)
        self._jobs: Dict[object, dict] = {}

    def submit(self, job: dict):
        ref = self._task.remote(job)
        self._jobs[ref] = job
        return ref

    def done(self, handles, timeout: float):
        ready, _ = self._ray.wait(list(handles), num_returns=1, timeout=timeout)
        if ready:   # all that are ready, not only the first
            ready, _ = self._ray.wait(list(handles), num_returns=len(handles), timeout=0)
        out = []
        for ref in ready:
            job = self._jobs.pop(ref)
            try:
                out.append((ref, self._ray.get(ref)))
            except Exception as exc:  # noqa: BLE001
                out.append((ref, _failed(job, f"ray worker failed: {type(exc).__name__}")))
        return out

    def close(self) -> None:
        if self._own:
            self._ray.shutdown()

    def kill(self) -> None:
        for ref in list(self._jobs):
            try:
                self._ray.cancel(ref, force=True)
            except Exception:  # noqa: BLE001
                pass
        self.close()


class DaskEngine:
    """Dask ``distributed``: ``address`` a scheduler, else a LocalCluster of ``workers`` processes with one
    thread each (one renderer each)."""

    name = "dask"

    def __init__(self, workers: int, address: Optional[str] = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ValueError("--engine dask needs Dask distributed: pip install 'furscene[dask]'") from None
        self._cluster = None
        if address:
            self._client = Client(address)
            info = self._client.scheduler_info()
            self.workers = sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()) or workers
        else:
            self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                         dashboard_address=None)
            self._client = Client(self._cluster)
            self.workers = workers
        self._jobs: Dict[object, dict] = {}

    def submit(self, job: dict):
        fut = self._client.submit(render_job, job, pure=False)
        self._jobs[fut] = job
        return fut

    def done(self, handles, timeout: float):
        end = time.monotonic() + timeout
        while True:
            ready = [f for f in handles if f.done()]
            if ready or time.monotonic() >= end:
                break
            time.sleep(0.02)
        out = []
        for fut in ready:
            job = self._jobs.pop(fut)
            try:
                out.append((fut, fut.result()))
            except Exception as exc:  # noqa: BLE001
                out.append((fut, _failed(job, f"dask worker failed: {type(exc).__name__}")))
        return out

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def kill(self) -> None:
        try:
            self._client.cancel(list(self._jobs), force=True)
        except Exception:  # noqa: BLE001
            pass
        self.close()


def make_engine(name: str, workers: int, address: Optional[str] = None):
    """The engine ``name`` (one of :data:`ENGINES`)."""
    if name == "local":
        if address:
            raise ValueError("--address is for --engine ray or dask")
        return LocalEngine(workers)
    if name == "ray":
        return RayEngine(workers, address)
    if name == "dask":
        return DaskEngine(workers, address)
    raise ValueError(f"unknown engine {name!r} (use {', '.join(ENGINES)})")
