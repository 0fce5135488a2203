"""NSGA-II over designs and controller weights (paper IV, VI.A), resumable and distributed.

    result = run_codesign(load_preset("quick"), "runs/quick", workers=2)

One generation: parents by selTournamentDCD, single-point crossover at gene-group boundaries
(probability `crossover_probability` per pair), uniform mutation (`mutation_probability` per
gene), canonical form, evaluation of every offspring over every scenario through `run_sweep`
into the run's ResultStore, survivors by selNSGA2 over parents + offspring.

Never the same work twice: results are keyed by (design id, scenario id, options hash), so a
design seen before (a duplicate, or any design after a kill) is looked up, not solved. Never lost:
each result is committed as it arrives, and after every generation the population and the state
of `random` and numpy are pickled to checkpoints/gen_NNNN.pkl; `resume=True` restarts from the
last one, so a resumed run draws the same numbers and ends with the same front.

With the run file's `refine` (memetic.py), designs spread along the front are refined by gradient
after some generations and join the population off the grid, before the survivors are chosen
again by selNSGA2.

Run folder: run.yaml (the resolved run file), results.sqlite, checkpoints/, trajectories/
(<scenario_id>/<design_id>.npz, the warm starts), refinements/<design_id>/ (one per refined
design) and the outputs written by `front.export`.
"""

from __future__ import annotations

import contextlib
import copy
import os
import pickle
import random
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from deap import base, tools
from tqdm import tqdm

from morphdrone.store import ResultStore
from morphdrone.sweep import Task, options_hash, run_sweep

from . import memetic
from .config import RunConfig, load_initial_design
from .evaluate import Candidate, evaluate, trajectory_path
from .space import WING_GENES, CodesignError

CHECKPOINT_FORMAT = "morphdrone-codesign-checkpoint/1"
_GENE = {name: i for i, name in enumerate(WING_GENES)}  # a wing gene's place in the chromosome


class Fitness(base.Fitness):
    """(mean energy [J], mean mission time [s]), both minimised."""

    weights = (-1.0, -1.0)


class Individual(list):
    """A chromosome (gene indices) with its fitness and bookkeeping. A plain module-level class
    rather than deap.creator's, so checkpoints unpickle in any process."""

    # the defaults of checkpoints written before refinement existed
    offgrid: dict[str, float] = {}  # noqa: RUF012 (never changed in place: always replaced)
    refined_from: str = ""

    def __init__(self, genes: Any = ()) -> None:
        super().__init__(genes)
        self.fitness = Fitness()
        self.design_id: str = ""
        self.n_joints: int = 0
        self.n_failed: int = 0
        self.parents: tuple[tuple[str, int], ...] = ()  # (design id, joints) of the parents
        # wing values off the grid {gene name: value}, from a refinement (space.py)
        self.offgrid: dict[str, float] = {}
        self.refined_from: str = ""  # the design id this one was refined from


@dataclass
class GenerationRecord:
    generation: int
    front: list[tuple[float, float, str]]  # first front of the population (unique designs)
    population: list[tuple[float, float, str, int]]  # energy, time, design id, failed scenarios
    evaluated: list[tuple[float, float, str, int]] = field(default_factory=list)  # offspring
    tasks: int = 0
    solved: int = 0  # computed in this generation
    looked_up: int = 0  # already in the store: duplicates, or done before a kill
    failed: int = 0  # failed solves among `solved`
    skipped: int = 0  # scenarios not flown by designs that failed the screening scenario
    prechecked: int = 0  # failed solves among `failed` judged by the level-flight precheck
    new_designs: int = 0
    repeats: int = 0  # individuals equal to an earlier one of the same generation (not tasks)
    wall_time: float = 0.0  # of this generation (the part after a resume, if resumed)
    # the refinements after this generation: memetic.refine_candidate's outcomes (no records)
    refined: tuple[dict[str, Any], ...] = ()
    refine_time: float = 0.0  # wall time of the refinements, in wall_time


@dataclass
class RunResult:
    out_dir: Path
    config: RunConfig
    population: list[Individual]
    history: list[GenerationRecord]
    resumed_from: int | None = None  # generation of the checkpoint a resume started from
    wall_time: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def front(self) -> list[Individual]:
        """The non-dominated designs of the final population, one per design id."""
        return pareto_individuals(self.population)


def pareto_individuals(population: list[Individual]) -> list[Individual]:
    seen: dict[str, Individual] = {}
    for ind in tools.sortNondominated(population, len(population), first_front_only=True)[0]:
        seen.setdefault(ind.design_id, ind)
    return sorted(seen.values(), key=lambda i: (i.fitness.values, i.design_id))


class _ReportingStore(ResultStore):
    """The run's store, as run_sweep sees it: calls back on every result it commits (the progress
    bar), and treats a stored *error* (the evaluator raised or its worker died: a broken install,
    not a design that cannot fly) as missing, so that it is computed again and replaced."""

    def __init__(
        self, path: str | os.PathLike, on_put: Any = None, screening: bool = False
    ) -> None:
        super().__init__(path)
        self.on_put = on_put
        self.screening = screening

    def is_error(self, design_id: str, scenario_id: str, options_hash: str) -> bool:
        """A stored error, or a scenario skipped by screening when this run does not screen."""
        r = self.get(design_id, scenario_id, options_hash)
        if r is None:
            return False
        return bool(r["extra"].get("error")) or (
            not self.screening and bool(r["extra"].get("skipped"))
        )

    def missing(self, keys: Any, options_hash: str | None = None) -> list[tuple[str, ...]]:
        keys = [tuple(k) for k in keys]
        todo = set(super().missing(keys, options_hash))
        out = []
        for k in keys:
            full = k if options_hash is None else (*k, options_hash)
            if k in todo or self.is_error(*full):
                out.append(k)
        return out

    def put(
        self,
        design_id: str,
        scenario_id: str,
        options_hash: str,
        result: Any,
        *,
        replace: bool = False,
    ) -> bool:
        replace = replace or self.is_error(design_id, scenario_id, options_hash)
        ok = super().put(design_id, scenario_id, options_hash, result, replace=replace)
        if self.on_put is not None:
            self.on_put(result)
        return ok


class CodesignRun:
    """One run folder. Use `run_codesign()`; this class holds the state between generations."""

    def __init__(
        self,
        config: RunConfig,
        out_dir: Path,
        workers: int = 2,
        scheduler: Any = None,
        progress: bool = True,
    ) -> None:
        self.config = config
        self.out_dir = Path(out_dir)
        self.workers = workers
        self.scheduler = scheduler
        self.progress = progress
        self.space = config.design_space
        self.scenarios = config.load_scenarios()
        self.scenario_ids = [s.scenario_id() for s in self.scenarios]
        self.options = config.sweep_options()
        self.ohash = options_hash(self.options)
        self.traj_dir = self.out_dir / "trajectories"
        self.store = _ReportingStore(self.out_dir / "results.sqlite", screening=config.screening)
        self.history: list[GenerationRecord] = []
        self._designs: dict[str, Any] = {}
        self._random_state: Any = None  # the search's own stream of `random` and numpy numbers
        self._numpy_state: Any = None

    @contextlib.contextmanager
    def _search_random(self) -> Iterator[None]:
        """Swap the search's random states in for DEAP's operators (which use the global `random`)
        and out again, so that nothing else drawing from `random` meanwhile (Dask in this
        process, the store's retry jitter) changes the search's numbers."""
        outside = random.getstate(), np.random.get_state()
        random.setstate(self._random_state)
        np.random.set_state(self._numpy_state)
        try:
            yield
        finally:
            self._random_state, self._numpy_state = random.getstate(), np.random.get_state()
            random.setstate(outside[0])
            np.random.set_state(outside[1])

    def seed(self, seed: int) -> None:
        outside = random.getstate(), np.random.get_state()
        random.seed(seed)
        np.random.seed(seed)
        self._random_state, self._numpy_state = random.getstate(), np.random.get_state()
        random.setstate(outside[0])
        np.random.set_state(outside[1])

    # ---- individuals ------------------------------------------------------------------------

    def _identify(self, ind: Individual) -> Any:
        design = self.space.decode(ind, ind.offgrid)
        ind.design_id = design.design_id()
        ind.n_joints = len(design.joints)
        self._designs[ind.design_id] = design
        return design

    def initial_individual(self, text: str) -> Individual:
        """One of the run file's initial designs, as its canonical chromosome."""
        ind = Individual(self.space.encode(load_initial_design(text)))
        self.space.canonicalize(ind)
        self._identify(ind)
        return ind

    def new_individual(self) -> Individual:
        ind = Individual(random.randint(0, up) for up in self.space.upper)
        self.space.canonicalize(ind)
        self._identify(ind)
        return ind

    def variation(self, population: list[Individual]) -> list[Individual]:
        cfg = self.config
        offspring = [copy.deepcopy(i) for i in tools.selTournamentDCD(population, len(population))]
        cuts, upper, rate = self.space.cut_points, self.space.upper, cfg.mutation_rate
        for a, b in zip(offspring[::2], offspring[1::2], strict=True):
            pa, pb = (a.design_id, a.n_joints), (b.design_id, b.n_joints)
            a.parents, b.parents = (pa,), (pb,)
            if random.random() < cfg.crossover_probability and cuts:
                cut = random.choice(cuts)
                a[cut:], b[cut:] = b[cut:], a[cut:]
                a.parents, b.parents = (pa, pb), (pb, pa)
                # off-grid wing values travel with their genes
                moved = {n for n in WING_GENES if _GENE[n] >= cut}
                a.offgrid, b.offgrid = (
                    {**{n: v for n, v in a.offgrid.items() if n not in moved},
                     **{n: v for n, v in b.offgrid.items() if n in moved}},
                    {**{n: v for n, v in b.offgrid.items() if n not in moved},
                     **{n: v for n, v in a.offgrid.items() if n in moved}},
                )  # fmt: skip
            for child in (a, b):
                before = list(child)
                tools.mutUniformInt(child, low=0, up=upper, indpb=rate)
                # a mutated wing gene takes its new grid value
                kept = [n for n in child.offgrid if child[_GENE[n]] == before[_GENE[n]]]
                child.offgrid = {n: child.offgrid[n] for n in kept}
                child.refined_from = ""
                self.space.canonicalize(child)
                del child.fitness.values
                self._identify(child)
        return offspring

    # ---- evaluation -------------------------------------------------------------------------

    def _warm_start(self, ind: Individual, scenario_id: str) -> tuple[str | None, str | None]:
        """Where the solve of this scenario starts from: with warm_start own, the design's own
        trajectory of the first scenario (solved in an earlier screening phase, so the file
        need not exist yet); with true, a parent's trajectory for this scenario when the parent
        has as many joints."""
        if not self.config.warm_start:
            return None, None
        if self.config.warm_start == "own":
            first = self.scenario_ids[0]
            if scenario_id == first:
                return None, None
            return str(trajectory_path(self.traj_dir, ind.design_id, first)), ind.design_id
        for pid, pjoints in ind.parents:
            if pid != ind.design_id and pjoints == ind.n_joints:
                p = trajectory_path(self.traj_dir, pid, scenario_id)
                if p.is_file():
                    return str(p), pid
        return None, None

    def evaluate(self, individuals: list[Individual], generation: int) -> GenerationRecord:
        t0 = time.perf_counter()
        unique: dict[str, Individual] = {}
        for ind in individuals:
            unique.setdefault(ind.design_id, ind)
        known = self.store.design_ids()
        tasks = []
        for did, ind in unique.items():
            design = self._designs.get(did) or self._identify(ind)
            for sc, sid in zip(self.scenarios, self.scenario_ids, strict=True):
                warm, warm_from = self._warm_start(ind, sid)
                cand = Candidate(design, str(self.traj_dir), warm, warm_from)
                tasks.append(Task(cand, sc, did, sid))
        todo = self.store.missing([(t.design_id, t.scenario_id) for t in tasks], self.ohash)
        rec = GenerationRecord(
            generation,
            [],
            [],
            tasks=len(tasks),
            looked_up=len(tasks) - len(todo),
            new_designs=sum(d not in known for d in unique),
            repeats=len(individuals) - len(unique),
        )
        front_size = len(self.history[-1].front) if self.history else 0
        bar = tqdm(
            total=len(tasks),
            initial=rec.looked_up,
            desc=f"gen {generation}/{self.config.generations}",
            unit="TO",
            file=sys.stderr,
            disable=not self.progress,
            dynamic_ncols=True,
            leave=True,
        )
        bar.set_postfix(failed=0, front=front_size, refresh=False)

        errors: list[str] = []

        def on_put(result: Any) -> None:
            if result.get("skipped"):
                rec.skipped += 1
            else:
                rec.solved += 1
                rec.failed += not result.get("success")
                rec.prechecked += bool(result.get("prechecked"))
            if result.get("error"):
                errors.append(str(result.get("status")))
            bar.set_postfix(failed=rec.failed, front=front_size, refresh=False)
            bar.update(1)

        self.store.on_put = on_put
        try:
            phases = [tasks]
            if self.config.screening == "all" and len(self.scenario_ids) > 1:
                # one scenario after the other
                phases = [[t for t in tasks if t.scenario_id == sid] for sid in self.scenario_ids]
            elif self.config.screening and len(self.scenario_ids) > 1:  # the first, then the rest
                first = self.scenario_ids[0]
                phases = [[t for t in tasks if t.scenario_id == first],
                          [t for t in tasks if t.scenario_id != first]]  # fmt: skip
            for phase, phase_tasks in enumerate(phases):
                if phase >= 1:
                    phase_tasks = self._screen(phase_tasks)
                if self.store.missing([(t.design_id, t.scenario_id) for t in phase_tasks],
                                      self.ohash):  # fmt: skip
                    run_sweep(
                        phase_tasks,
                        evaluate,
                        self.store,
                        workers=self.workers,
                        scheduler=self.scheduler,
                        progress=False,
                        options=self.options,
                    )
        finally:
            self.store.on_put = None
            bar.close()
        if errors and len(errors) == rec.solved:
            # Every evaluation raised: the installation is broken, not the designs. Stop before
            # the checkpoint; a resume computes these again (stored errors count as missing).
            raise CodesignError(
                f"generation {generation}: all {len(errors)} evaluations raised instead of "
                f"solving (first: {errors[0]}); fix the installation and continue with --resume "
                f"{self.out_dir}"
            )
        self._assign_fitness(list(unique.values()))
        rec.evaluated = [(*i.fitness.values, i.design_id, i.n_failed) for i in unique.values()]
        for ind in individuals:  # duplicates share the first one's fitness
            first = unique[ind.design_id]
            if ind is not first:
                ind.fitness.values, ind.n_failed = first.fitness.values, first.n_failed
        rec.wall_time = time.perf_counter() - t0
        return rec

    def _screen(self, tasks: list[Task]) -> list[Task]:
        """The tasks of designs that flew the scenarios screened before theirs (the first, or
        with screening "all" every earlier one); for the others, the task's scenario is stored
        as failed without a solve (extra.skipped), so fitness, resume and the store's record stay
        complete."""

        def has_failed(design_id: str, sid: str) -> bool:
            # an evaluator error is not a verdict on the design
            r = self.store.get(design_id, sid, self.ohash)
            return r is not None and not r["success"] and not r["extra"].get("error")

        keep = []
        for t in tasks:
            if self.config.screening == "all":
                before = self.scenario_ids[: self.scenario_ids.index(t.scenario_id)]
            else:
                before = self.scenario_ids[:1]
            failed = next((sid for sid in before if has_failed(t.design_id, sid)), None)
            if failed is None:
                keep.append(t)
            elif self.store.get(t.design_id, t.scenario_id, self.ohash) is None:
                status = f"not flown: failed the screening scenario {failed}"
                self.store.put(t.design_id, t.scenario_id, self.ohash,
                               {"success": False, "status": status, "skipped": True})  # fmt: skip
        return keep

    def _assign_fitness(self, individuals: list[Individual]) -> None:
        fail = self.config.failure_value
        for ind in individuals:
            energy, mtime, failed = [], [], 0
            for sid in self.scenario_ids:
                r = self.store.get(ind.design_id, sid, self.ohash)
                if r is None:
                    raise RuntimeError(
                        f"no stored result for design {ind.design_id}, "
                        f"scenario {sid} after the sweep"
                    )
                ok = r["success"] and r["energy"] is not None and r["mission_time"] is not None
                energy.append(r["energy"] if ok else fail)
                mtime.append(r["mission_time"] if ok else fail)
                failed += not ok
            ind.fitness.values = (float(np.mean(energy)), float(np.mean(mtime)))
            ind.n_failed = failed

    def record(self, rec: GenerationRecord, population: list[Individual]) -> GenerationRecord:
        rec.front = [(*i.fitness.values, i.design_id) for i in pareto_individuals(population)]
        rec.population = [(*i.fitness.values, i.design_id, i.n_failed) for i in population]
        self.history.append(rec)
        if self.progress:
            tqdm.write(
                f"gen {rec.generation}/{self.config.generations}: {rec.new_designs} new "
                f"designs, {rec.solved} solves ({rec.failed} failed"
                + (f", {rec.prechecked} by the level-flight precheck" if rec.prechecked else "")
                + "), "
                + (f"{rec.skipped} skipped by screening, " if rec.skipped else "")
                + f"{rec.looked_up} looked up, front {len(rec.front)}, {rec.wall_time:.1f} s",
                file=sys.stderr,
            )
        return rec

    # ---- refinement (memetic.py) ------------------------------------------------------------

    def refine(self, population: list[Individual], rec: GenerationRecord) -> list[Individual]:
        """Refine designs of the population's front, add them and choose the survivors again."""
        t0 = time.perf_counter()
        refined = self.refine_front(population, rec)
        if refined:
            population = tools.selNSGA2(population + refined, self.config.population)
        rec.refine_time = time.perf_counter() - t0
        rec.wall_time += rec.refine_time
        return population

    def refine_front(self, population: list[Individual], rec: GenerationRecord) -> list[Individual]:
        """The refined individuals of the designs `memetic.choose` takes (looked up when this
        generation's refinements are stored), their fitness assigned."""
        settings = self.config.refine
        key = memetic.meta_key(rec.generation)
        state = self.store.get_meta(key) or {}
        if "chosen" not in state:
            before = {o["parent"] for r in self.history for o in r.refined}
            chosen = memetic.choose(pareto_individuals(population), settings.designs, before)
            state = {"chosen": [i.design_id for i in chosen], "outcomes": {}}
            self.store.set_meta(key, state)
        by_id = {i.design_id: i for i in population}
        chosen = [by_id[d] for d in state["chosen"]]
        todo = [i for i in chosen if i.design_id not in state["outcomes"]]
        if todo:
            self._run_refinements(todo, state, key)
        new, outcomes = [], []
        for parent in chosen:
            outcome = state["outcomes"][parent.design_id]
            outcomes.append(outcome)
            if "error" in outcome or outcome["refined"] == parent.design_id:  # nothing new
                continue
            child = Individual(parent)
            for name, value in outcome["wing"].items():
                child[_GENE[name]] = self.space.snap(name, value)
            child.offgrid = {n: v for n, v in outcome["wing"].items()
                             if abs(self.space.wing[n][child[_GENE[n]]] - v) > 1e-9}  # fmt: skip
            child.refined_from = parent.design_id
            child.parents = ((parent.design_id, parent.n_joints),)
            self._identify(child)
            if child.design_id != outcome["refined"]:
                raise RuntimeError(
                    f"the refinement of {parent.design_id} gave design {outcome['refined']}, its "
                    f"individual decodes to {child.design_id}"
                )
            new.append(child)
        self._assign_fitness(new)
        rec.refined = tuple(outcomes)
        rec.evaluated += [(*i.fitness.values, i.design_id, i.n_failed) for i in new]
        return new

    def _run_refinements(self, todo: list[Individual], state: dict[str, Any], key: str) -> None:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        from morphdrone.sweep import kill_pool, worker_context

        settings = self.config.refine
        workers = min(self.workers, len(todo))
        if self.scheduler is not None and self.progress:
            tqdm.write(f"refinement runs on {workers} local processes, not on the Dask scheduler",
                       file=sys.stderr)  # fmt: skip
        bar = tqdm(total=len(todo), desc="refine", unit="design", file=sys.stderr,
                   disable=not self.progress, dynamic_ncols=True, leave=True)  # fmt: skip
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=worker_context())
        try:
            futures = {
                pool.submit(
                    memetic.refine_candidate,
                    self._designs[ind.design_id],
                    list(self.config.scenarios),
                    self.options,
                    settings.parameters,
                    settings.steps,
                    str(self.traj_dir),
                    str(self.out_dir / "refinements" / ind.design_id),
                ): ind
                for ind in todo
            }
            for future in as_completed(futures):
                ind = futures[future]
                try:
                    outcome = future.result()
                except Exception as exc:  # a worker that died: the refinement is lost, not the run
                    outcome = {"parent": ind.design_id, "error": f"refinement raised: {exc!r}"}
                records = outcome.pop("records", {})
                if records:
                    self.store.put_design(outcome["refined"], outcome.pop("design_yaml"))
                    for sid, result in records.items():
                        self.store.put(outcome["refined"], sid, self.ohash, result)
                state["outcomes"][ind.design_id] = outcome
                self.store.set_meta(key, state)  # after the results: a kill keeps both or neither
                bar.update(1)
                if self.progress:
                    tqdm.write(_describe_refinement(outcome), file=sys.stderr)
        except BaseException:
            # Ctrl-C or an error of ours: stop the refinements now; the finished ones are stored
            kill_pool(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
            bar.close()

    # ---- checkpoints ------------------------------------------------------------------------

    def save_checkpoint(self, generation: int, population: list[Individual]) -> Path:
        state = {
            "format": CHECKPOINT_FORMAT,
            "generation": generation,
            "config_hash": self.config.config_hash(),
            "population": population,
            "random_state": self._random_state,
            "numpy_state": self._numpy_state,
            "history": self.history,
            "results": self.store.count(),
        }
        folder = self.out_dir / "checkpoints"
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"gen_{generation:04d}.pkl"
        tmp = folder / f".gen_{generation:04d}.{os.getpid()}.tmp"
        with open(tmp, "wb") as f:  # write, sync, rename: a kill leaves the old or the new file
            pickle.dump(state, f, protocol=pickle.HIGHEST_PROTOCOL)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        self.store.set_meta("codesign/last_generation", generation)
        return path

    def load_checkpoint(self) -> dict[str, Any] | None:
        """The newest readable checkpoint of this run, or None."""
        folder = self.out_dir / "checkpoints"
        for path in sorted(folder.glob("gen_*.pkl"), reverse=True) if folder.is_dir() else []:
            try:
                with open(path, "rb") as f:
                    state = pickle.load(f)
            except (OSError, EOFError, pickle.UnpicklingError, AttributeError) as exc:
                print(f"warning: skipping unreadable checkpoint {path}: {exc}", file=sys.stderr)
                continue
            if state.get("format") != CHECKPOINT_FORMAT:
                continue
            if state["config_hash"] != self.config.config_hash():
                raise CodesignError(
                    f"{path}: written for another run file (config hash {state['config_hash']}, "
                    f"run.yaml now {self.config.config_hash()}); run.yaml must not change"
                )
            return state
        return None

    # ---- the loop ---------------------------------------------------------------------------

    def run(self, resume: bool = False) -> RunResult:
        t0 = time.perf_counter()
        cfg = self.config
        state = self.load_checkpoint() if resume else None
        resumed_from = None
        if state is not None:
            population: list[Individual] = state["population"]
            self.history = list(state["history"])
            self._random_state, self._numpy_state = state["random_state"], state["numpy_state"]
            for ind in population:
                self._identify(ind)
            start = resumed_from = int(state["generation"])
            if self.progress:
                print(f"resuming {self.out_dir} after generation {start}", file=sys.stderr)
        else:
            self.seed(cfg.seed)
            with self._search_random():
                population = [self.initial_individual(d) for d in cfg.initial_designs]
                population += [
                    self.new_individual() for _ in range(cfg.population - len(population))
                ]
            rec = self.evaluate(population, 0)
            population = tools.selNSGA2(population, cfg.population)  # sets crowding distances
            if cfg.refine.due(0, cfg.generations):
                population = self.refine(population, rec)
            self.record(rec, population)
            self.save_checkpoint(0, population)
            start = 0
        for gen in range(start + 1, cfg.generations + 1):
            with self._search_random():
                offspring = self.variation(population)
            rec = self.evaluate(offspring, gen)
            population = tools.selNSGA2(population + offspring, cfg.population)
            if cfg.refine.due(gen, cfg.generations):
                population = self.refine(population, rec)
            self.record(rec, population)
            self.save_checkpoint(gen, population)
        return RunResult(
            self.out_dir, cfg, population, self.history, resumed_from, time.perf_counter() - t0
        )

    def close(self) -> None:
        self.store.close()


def _describe_refinement(outcome: dict[str, Any]) -> str:
    if "error" in outcome:
        return f"refine {outcome['parent']}: not refined: {outcome['error']}"
    before, after = outcome["objective"]
    return (
        f"refine {outcome['parent']} -> {outcome['refined']}: objective {before:.4g} -> "
        f"{after:.4g} ({100 * (after / before - 1):+.2f} %), {outcome['steps']} steps "
        f"({outcome['stop_reason']}), {outcome['wall_time']:.1f} s"
    )


def prepare_run_dir(out_dir: str | Path, config: RunConfig | None, resume: bool) -> RunConfig:
    """Check the folder and return the run's configuration: a new run writes run.yaml (and must
    not find one), a resumed run reads it (and a given config must match it)."""
    out = Path(out_dir)
    run_file = out / "run.yaml"
    if resume:
        if not run_file.is_file():
            raise CodesignError(f"--resume {out}: no run.yaml there (not a co-design run folder)")
        stored = RunConfig.from_yaml(run_file)
        if config is not None and config.config_hash() != stored.config_hash():
            raise CodesignError(
                f"--resume {out}: the given run file differs from {run_file}; resume takes the "
                "settings of the run folder (drop --config/--preset/--seed)"
            )
        return stored
    if config is None:
        raise CodesignError("a new run needs a configuration (a preset or a run file)")
    if run_file.exists():
        raise CodesignError(
            f"{out} already holds a co-design run (run.yaml); continue it with --resume {out} "
            "or choose another --out"
        )
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / ".run.yaml.tmp"
    tmp.write_text(config.to_yaml())
    os.replace(tmp, run_file)
    return config


def run_codesign(
    config: RunConfig | None,
    out_dir: str | Path,
    *,
    workers: int = 2,
    scheduler: Any = None,
    progress: bool = True,
    resume: bool = False,
    export: bool = True,
    pick: str | None = None,
) -> RunResult:
    """Run (or, with resume=True, continue) a co-design search in `out_dir`.

    scheduler: None (local processes), a Dask scheduler address, a distributed.Client or a
    cluster object. export: write the front, designs, URDFs and plots (see front.export).
    """
    config = prepare_run_dir(out_dir, config, resume)
    client, own = _client(scheduler)
    run = CodesignRun(config, Path(out_dir), workers, client, progress)
    try:
        run.store.set_meta("codesign/config", config.to_dict())
        run.store.set_meta("codesign/options_hash", run.ohash)
        result = run.run(resume=resume)
        if export:
            from .front import export as export_outputs

            result.extra.update(export_outputs(result, run.store, pick=pick))
        return result
    finally:
        run.close()
        if own:
            client.close()


def _client(scheduler: Any) -> tuple[Any, bool]:
    # One Dask client for the whole run (run_sweep would open one per generation otherwise).
    if scheduler is None:
        return None, False
    from distributed import Client

    if isinstance(scheduler, Client):
        return scheduler, False
    if isinstance(scheduler, str) or hasattr(scheduler, "scheduler_address"):
        return Client(scheduler), True
    raise TypeError(f"scheduler must be None, an address, a Client or a cluster; got {scheduler!r}")
