"""Run many (design, scenario) evaluations in parallel, resumably, into a ResultStore.

    summary = run_sweep(tasks, evaluate, store, workers=2)              # local processes
    summary = run_sweep(tasks, evaluate, store, scheduler="tcp://h:8786")  # a Dask cluster

`evaluate(design, scenario, options) -> dict` is any picklable top-level function returning the
fields of the results table (`success`, `status`, `mission_time`, `energy`, ...; see
morphdrone.store.RESULT_FIELDS). Only the parent process writes to the store, each result as it
arrives, so a killed sweep loses only the tasks in flight and a rerun does only what is missing.

Tasks are `Task` objects or (design, scenario) pairs. Ids come from the objects: `design_id()` /
`scenario_id()` methods (or attributes), else `id`; their `to_yaml()`, when they have one, is
stored alongside.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import multiprocessing
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

from tqdm import tqdm

from .store import ResultStore

Evaluate = Callable[[Any, Any, Any], Mapping[str, Any]]


@dataclass(frozen=True)
class Task:
    """One evaluation: a design flown in a scenario. The ids key the result in the store."""

    design: Any
    scenario: Any
    design_id: str
    scenario_id: str

    @classmethod
    def of(cls, design: Any, scenario: Any) -> Task:
        return cls(design, scenario, object_id(design, "design"), object_id(scenario, "scenario"))


@dataclass
class SweepSummary:
    """What a run_sweep call did. `failed` counts stored results with success False (including
    `errors`, the tasks whose evaluate raised or whose worker died)."""

    total: int = 0
    skipped: int = 0  # already in the store (resume)
    done: int = 0  # stored by this call
    succeeded: int = 0
    failed: int = 0
    errors: int = 0
    wall_time: float = 0.0
    backend: str = ""
    options_hash: str = ""
    failures: list[tuple[str, str, str]] = field(default_factory=list)  # (design, scenario, status)


def object_id(obj: Any, kind: str) -> str:
    """The id of a design/scenario: `<kind>_id` method or attribute, else `id`."""
    for attr in (f"{kind}_id", "id"):
        v = getattr(obj, attr, None)
        if v is not None:
            v = v() if callable(v) else v
            if not isinstance(v, str) or not v:
                raise TypeError(f"{kind} {obj!r}: {attr} must be a non-empty string, got {v!r}")
            return v
    raise TypeError(
        f"{kind} {type(obj).__name__}: needs an id, a {kind}_id() method or a {kind}_id/id "
        "attribute (a non-empty string); or pass Task(design, scenario, design_id, scenario_id)"
    )


def _yaml_of(obj: Any) -> str | None:
    to_yaml = getattr(obj, "to_yaml", None)
    return to_yaml() if callable(to_yaml) else None


def _options_dict(options: Any) -> Any:
    if options is None:
        return {}
    if hasattr(options, "to_dict"):
        return options.to_dict()
    if hasattr(options, "__dataclass_fields__"):
        import dataclasses

        return dataclasses.asdict(options)
    return options


def options_hash(options: Any) -> str:
    """16-hex-digit hash of the options as sorted JSON (None and {} hash alike)."""
    try:
        text = json.dumps(_options_dict(options), sort_keys=True, separators=(",", ":"))
    except TypeError as e:
        raise TypeError(
            f"options must be JSON-serialisable (a dict of numbers/strings/lists, or an object "
            f"with to_dict()) so that results can be keyed by them: {e}"
        ) from None
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _run_task(evaluate: Evaluate, design: Any, scenario: Any, options: Any) -> dict[str, Any]:
    # Runs in the worker. An exception becomes a failed result here, so nothing unpicklable has
    # to travel back and the parent never sees an evaluate error as a crash.
    t0 = time.perf_counter()
    try:
        out = evaluate(design, scenario, options)
        if not isinstance(out, Mapping):
            raise TypeError(f"evaluate returned {type(out).__name__}, expected a dict of fields")
        res = dict(out)
        res.setdefault("success", True)
        res.setdefault("status", "ok" if res["success"] else "failed")
    except (Exception, SystemExit) as e:  # any evaluate failure is a result, by design
        res = {
            "success": False,
            "status": f"{type(e).__name__}: {e}",
            "traceback": traceback.format_exc(limit=20),
            "error": True,
        }
    res.setdefault("solve_time", time.perf_counter() - t0)
    return res


def _crash_result(why: str) -> dict[str, Any]:
    return {"success": False, "status": why, "error": True}


def worker_context() -> multiprocessing.context.BaseContext:
    # Never fork: the parent may hold threads (tqdm, Dask, sqlite) and a loaded Ipopt. The
    # forkserver imports the solver once, so that the workers of each new pool (a co-design
    # starts one per screening phase, five per generation) fork from it ready to solve instead
    # of importing it again (about 0.5 s per worker).
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    if ctx.get_start_method() == "forkserver":
        ctx.set_forkserver_preload(["morphdrone.solver"])
    return ctx


def run_sweep(
    tasks: Iterable[Task | tuple[Any, Any]],
    evaluate: Evaluate,
    store: ResultStore,
    workers: int = 2,
    scheduler: Any = None,
    progress: bool = True,
    options: Any = None,
    max_crashes: int = 2,
) -> SweepSummary:
    """Evaluate every task not yet in `store` and store each result as it arrives.

    workers: local processes (ignored with a scheduler). scheduler: None (local
    ProcessPoolExecutor), a Dask scheduler address string, a distributed.Client or a cluster
    (e.g. LocalCluster). options: passed to evaluate and hashed into the results key.
    max_crashes: a task in flight when a local worker process dies this many times is stored as
    failed instead of being retried. Ctrl-C stops at once (in-flight tasks are lost, everything
    stored stays) and re-raises KeyboardInterrupt.
    """
    t0 = time.perf_counter()
    if not callable(evaluate):
        raise TypeError(
            f"evaluate must be a callable (design, scenario, options), got {evaluate!r}"
        )
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    ohash = options_hash(options)
    all_tasks = _unique_tasks(tasks)
    summary = SweepSummary(total=len(all_tasks), options_hash=ohash)

    # Register what is being computed, so the store is self-describing (YAML only for new ones:
    # dumping 972 scenarios costs a second on every resume otherwise).
    known_d, known_s = store.design_ids(), store.scenario_ids()
    new_d = {t.design_id: t.design for t in all_tasks if t.design_id not in known_d}
    new_s = {t.scenario_id: t.scenario for t in all_tasks if t.scenario_id not in known_s}
    store.put_designs((i, _yaml_of(d)) for i, d in new_d.items())
    store.put_scenarios((i, getattr(s, "name", None), _yaml_of(s)) for i, s in new_s.items())
    todo_keys = set(store.missing([(t.design_id, t.scenario_id) for t in all_tasks], ohash))
    todo = [t for t in all_tasks if (t.design_id, t.scenario_id) in todo_keys]
    summary.skipped = len(all_tasks) - len(todo)

    bar = tqdm(
        total=len(todo),
        desc="sweep",
        unit="task",
        file=sys.stderr,
        disable=not progress,
        smoothing=0.1,
        dynamic_ncols=True,
    )

    def record(task: Task, res: Mapping[str, Any]) -> None:
        store.put(task.design_id, task.scenario_id, ohash, res)
        summary.done += 1
        if res.get("success"):
            summary.succeeded += 1
        else:
            summary.failed += 1
            summary.errors += bool(res.get("error"))
            summary.failures.append((task.design_id, task.scenario_id, str(res.get("status"))))
        bar.set_postfix(failed=summary.failed, refresh=False)
        bar.update(1)

    try:
        if todo:
            if scheduler is None:
                summary.backend = f"local processes x{workers}"
                _run_local(todo, evaluate, options, workers, record, max_crashes)
            else:
                summary.backend = "dask"
                _run_dask(todo, evaluate, options, scheduler, record)
    finally:
        bar.close()
        summary.wall_time = time.perf_counter() - t0
    return summary


def _unique_tasks(tasks: Iterable[Task | tuple[Any, Any]]) -> list[Task]:
    out: dict[tuple[str, str], Task] = {}
    for t in tasks:
        if not isinstance(t, Task):
            try:
                design, scenario = t
            except (TypeError, ValueError):
                raise TypeError(
                    f"a task is a Task or a (design, scenario) pair, got {t!r}"
                ) from None
            t = Task.of(design, scenario)
        out.setdefault((t.design_id, t.scenario_id), t)  # duplicates would be computed once anyway
    return list(out.values())


def _run_local(
    todo: list[Task],
    evaluate: Evaluate,
    options: Any,
    workers: int,
    record: Callable[[Task, Mapping[str, Any]], None],
    max_crashes: int,
) -> None:
    queue: deque[Task] = deque(todo)
    # Tasks that were in flight when a worker died. We cannot tell which one killed it, so they
    # are rerun one at a time: a crash then names its culprit, which gets max_crashes attempts.
    suspects: deque[Task] = deque()
    crashes: dict[tuple[str, str], int] = {}
    window = 2 * workers  # few tasks queued ahead: an interrupt loses little, workers never idle
    while queue or suspects:
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=worker_context())
        inflight: dict[Future, Task] = {}
        crashed: list[Task] = []
        try:
            _check_pool_starts(pool)
            while (queue or suspects or inflight) and not crashed:
                source, limit = (suspects, 1) if suspects else (queue, window)
                while source and len(inflight) < limit:
                    t = source.popleft()
                    try:
                        fut = pool.submit(_run_task, evaluate, t.design, t.scenario, options)
                    except BrokenProcessPool:
                        source.appendleft(t)
                        break
                    inflight[fut] = t
                if not inflight:
                    crashed.append(source.popleft())  # the pool broke before anything ran
                    break
                finished, _ = wait(inflight, return_when=FIRST_COMPLETED)
                for fut in finished:
                    task = inflight.pop(fut)
                    try:
                        res = fut.result()
                    except BrokenProcessPool:
                        crashed.append(task)
                        continue
                    record(task, res)
            crashed += inflight.values()
            inflight.clear()
            if len(crashed) == 1:
                task = crashed[0]
                key = (task.design_id, task.scenario_id)
                crashes[key] = crashes.get(key, 0) + 1
                if crashes[key] >= max_crashes:
                    why = f"worker process died while evaluating this task ({crashes[key]} times)"
                    record(task, _crash_result(why))
                else:
                    suspects.appendleft(task)
            else:
                suspects.extendleft(reversed(crashed))
        except BaseException:
            # Ctrl-C or an error of ours: stop now; in-flight work is lost, stored results stay.
            kill_pool(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _ping() -> int:
    return 0


def _check_pool_starts(pool: ProcessPoolExecutor) -> None:
    # A pool that cannot even start a worker must not turn every task into a stored "worker
    # died" failure (which a resume would then skip): fail loudly instead.
    try:
        pool.submit(_ping).result()
    except BrokenProcessPool:
        raise RuntimeError(
            "run_sweep: local worker processes die at start-up, before running any task. "
            "The usual cause is a script that calls run_sweep at import time: put the call under "
            "`if __name__ == '__main__':` (workers are started with "
            f"{worker_context().get_start_method()}, which re-imports the main module)."
        ) from None


def kill_pool(pool: ProcessPoolExecutor) -> None:
    # shutdown() would wait for running tasks (possibly minutes of optimisation): kill them.
    for p in list(getattr(pool, "_processes", {}).values()):
        if p.is_alive():
            p.kill()
    pool.shutdown(wait=False, cancel_futures=True)


def _run_dask(
    todo: list[Task],
    evaluate: Evaluate,
    options: Any,
    scheduler: Any,
    record: Callable[[Task, Mapping[str, Any]], None],
) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ImportError(
            "scheduler=... needs Dask distributed: pip install 'dask[distributed]'"
        ) from None

    own_client = False
    if isinstance(scheduler, Client):
        client = scheduler
    elif isinstance(scheduler, str) or hasattr(scheduler, "scheduler_address"):
        client, own_client = Client(scheduler), True  # an address or a cluster object
    else:
        raise TypeError(
            "scheduler must be None (local processes), a Dask scheduler address string, a "
            f"distributed.Client or a cluster such as LocalCluster; got {scheduler!r}"
        )
    inflight: dict[str, tuple[Any, Task]] = {}
    try:
        nthreads = sum(client.nthreads().values()) or 1
        pending: Iterator[Task] = iter(todo)

        def submit(t: Task) -> Any:
            fut = client.submit(_run_task, evaluate, t.design, t.scenario, options, pure=False)
            inflight[fut.key] = (fut, t)
            return fut

        # Keep about two tasks per worker thread queued, as for the local pool.
        ac = as_completed([submit(t) for t in itertools.islice(pending, 2 * nthreads)])
        for fut in ac:
            _, task = inflight.pop(fut.key)
            if fut.status == "finished":
                res = fut.result()
            else:  # KilledWorker (a worker died repeatedly on it), cancelled, lost
                exc = fut.exception() if fut.status == "error" else fut.status
                res = _crash_result(f"dask task failed: {type(exc).__name__}: {exc}")
            fut.release()
            record(task, res)
            nxt = next(pending, None)
            if nxt is not None:
                ac.add(submit(nxt))
    except BaseException:
        if inflight:
            client.cancel([f for f, _ in inflight.values()], force=True)
        raise
    finally:
        if own_client:
            client.close()
