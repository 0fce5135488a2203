"""Co-design (issue #7): chromosome and canonical form, run files, the NSGA-II loop with the
store, determinism, resume after kill -9, outputs; one small search with the real solver.

The search-machinery tests use the closed-form `surrogate` evaluator (milliseconds per
evaluation, optionally slowed down with evaluator_delay) so that they run in seconds; the end-to-end
test flies a real (short) validation mission.
"""

from __future__ import annotations

import itertools
import json
import os
import pickle
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from morphdrone.codesign import (
    CodesignError,
    CodesignRun,
    DesignSpace,
    RunConfig,
    hypervolume,
    knee_index,
    load_preset,
    nondominated,
    pick_index,
    run_codesign,
)
from morphdrone.codesign.config import describe_differences, preset_names
from morphdrone.design import Design, load_example
from morphdrone.design.design import WING_Y
from morphdrone.scenarios import codesign_scenarios, load_scenario
from morphdrone.store import ResultStore

SCENARIO = "validation:d=30,gamma=10,r=0,v=10,pitch=0"


def surrogate_config(**over) -> dict:
    cfg = {
        "name": "test",
        "population": 8,
        "generations": 3,
        "seed": 3,
        "scenarios": [SCENARIO],
        "evaluator": "surrogate",
        "design_space": {},
    }
    cfg.update(over)
    return cfg


def write_config(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data))
    return path


def front_of(out: Path) -> list[tuple]:
    summary = json.loads((out / "summary.json").read_text())
    return [(f["design_id"], round(f["energy"], 9), round(f["mission_time"], 9))
            for f in summary["front"]]  # fmt: skip


def final_state(out: Path) -> tuple:
    """Front, final population and per-generation fronts from the last checkpoint."""
    last = sorted((out / "checkpoints").glob("gen_*.pkl"))[-1]
    with open(last, "rb") as f:
        state = pickle.load(f)
    pop = [(list(i), i.fitness.values) for i in state["population"]]
    fronts = [r.front for r in state["history"]]
    return front_of(out), pop, fronts, state["generation"]


# ---- chromosome ------------------------------------------------------------------------------


def test_paper_chromosome_layout():
    space = DesignSpace.paper()
    names = [g.name for g in space.genes]
    assert names[:7] == ["x", "z", "roll", "pitch", "yaw", "chord", "aspect_ratio"]
    assert names[7:13] == [f"joint_{k}_{w}" for k in (1, 2, 3) for w in ("kind", "servomotor")]
    assert names[13:] == ["propulsion_unit", "controller_weight"]
    assert space.n_genes == 15
    sizes = {g.name: g.size for g in space.genes}
    assert sizes == {"x": 7, "z": 7, "roll": 11, "pitch": 11, "yaw": 11, "chord": 7,
                     "aspect_ratio": 7, "joint_1_kind": 4, "joint_1_servomotor": 15,
                     "joint_2_kind": 4, "joint_2_servomotor": 15, "joint_3_kind": 4,
                     "joint_3_servomotor": 15, "propulsion_unit": 7,
                     "controller_weight": 7}  # fmt: skip
    assert space.joint_kinds == ("fixed", "dihedral", "sweep", "twist")
    assert space.controller_weights == (1, 5, 10, 20, 50, 75, 100)
    # crossover cuts only between groups: position | orientation | size | j1 | j2 | j3 | prop | psi
    assert space.cut_points == [2, 5, 7, 9, 11, 13, 14]
    c = [6, 0, 10, 0, 5, 6, 6, 3, 14, 0, 0, 0, 0, 6, 6]
    d = space.decode(c)
    assert (d.wing.x, d.wing.z, d.wing.roll, d.wing.pitch, d.wing.yaw) == (-0.1, -0.03, 10, -10, 0)
    assert (d.wing.chord, d.wing.aspect_ratio, d.controller_weight) == (0.4, 5.0, 100.0)
    assert [(j.kind, j.servomotor) for j in d.joints] == [("twist", "XD540-T270-R")]
    assert d.wing.root_placement("right").translation[1] == -WING_Y  # y is not a gene
    assert load_preset("paper").mutation_rate == pytest.approx(1 / 15)
    for name in ("twist", "dihedral_sweep_twist"):  # the shipped examples are in the space
        ex = load_example(name)
        assert space.decode(space.encode(ex)).design_id() == ex.design_id()


def test_canonical_form():
    space = DesignSpace.paper()
    w = [0] * 7
    tail = [2, 3]
    # fixed (0) joints move to the end, the other joints keep their order, fixed servo -> 0
    c = w + [0, 9, 2, 4, 3, 1] + tail
    assert space.canonical(w + [0, 9, 2, 4, 3, 1] + tail) == w + [2, 4, 3, 1, 0, 0] + tail
    assert space.canonical(w + [2, 4, 0, 5, 3, 1] + tail) == w + [2, 4, 3, 1, 0, 0] + tail
    assert space.canonical(w + [0, 3, 0, 8, 0, 1] + tail) == w + [0] * 6 + tail
    assert space.canonical(c) == space.canonical(space.canonical(c))
    # order of the moving joints matters: sweep-then-twist is another drone than twist-then-sweep
    assert space.canonical(w + [2, 4, 3, 1, 0, 0] + tail) != space.canonical(
        w + [3, 1, 2, 4, 0, 0] + tail
    )
    # equal drones <=> equal canonical chromosomes, over every chromosome of a small space
    small = DesignSpace.from_dict({"x": [-0.3], "z": [0.0], "roll": [0], "pitch": [0],
                                   "yaw": [0], "chord": [0.2], "aspect_ratio": [4],
                                   "servomotors": ["XL330-M288-T", "XC330-T288-T"],
                                   "propulsion_units": ["T-motor LF40 5150 prop"],
                                   "controller_weights": [20]})  # fmt: skip
    seen: dict[str, tuple] = {}
    for ch in itertools.product(*(range(up + 1) for up in small.upper)):  # all 512
        canon = tuple(small.canonical(ch))
        did = small.decode(ch).design_id()
        assert seen.setdefault(did, canon) == canon  # one drone, one canonical chromosome
    assert len(set(seen.values())) == len(seen)  # and no two drones share one
    assert len(seen) == small.size == 1 + 6 + 36 + 216  # 0..3 joints of 3 kinds x 2 servos


# ---- run files -------------------------------------------------------------------------------


def test_presets():
    assert preset_names() == ["paper", "paper-fast", "quick"]
    # paper: the paper's search and the published code's solver settings, no shortcut
    paper = load_preset("paper")
    assert (paper.population, paper.generations, paper.crossover_probability) == (100, 100, 0.9)
    assert paper.mutation_rate == pytest.approx(1 / 15)
    assert set(paper.scenarios) == {s.name for s in codesign_scenarios()}
    assert not paper.screening and not paper.precheck and not paper.warm_start
    assert paper.initial_designs == ()  # a random first generation
    opts = paper.solve_options()
    assert opts.joint_acceleration_weight == 0.0  # the paper's cost
    assert (opts.tolerance, opts.acceptable_tolerance, opts.max_iterations) == (1e-3, 1.0, 1000)
    assert opts.acceptable_is_success and not opts.retry and opts.max_restoration_iterations == 0
    assert {k: float(v) for k, v in opts.ipopt.items()} == {
        "dual_inf_tol": 1000.0, "compl_inf_tol": 1e-2, "constr_viol_tol": 1e-4,
        "acceptable_iter": 2.0, "acceptable_compl_inf_tol": 1.0}  # fmt: skip
    assert paper.design_space.size > 10**13
    assert paper.design_space.wing["aspect_ratio"] == (2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0)
    # paper-fast: the same search with the options that buy speed (docs/presets.md)
    fast = load_preset("paper-fast")
    assert (fast.population, fast.generations) == (100, 100)
    assert fast.design_space == paper.design_space and set(fast.scenarios) == set(paper.scenarios)
    assert fast.screening == "all" and fast.precheck and fast.scenarios[0] == "slalom:v=10,pitch=0"
    bounds = {"max_iterations": 200, "retry": False, "max_restoration_iterations": 30}
    assert {k: fast.solver[k] for k in bounds} == bounds
    # an acceptable-level solve counts, as feasible as a converged one (Ipopt's constr_viol_tol)
    assert fast.solver["acceptable_is_success"] and fast.solve_options().acceptable_is_success
    assert float(fast.solver["ipopt"]["acceptable_constr_viol_tol"]) == 1e-4
    # a small cost keeps the joint accelerations off their bounds (docs/optimiser.md)
    assert fast.solve_options().joint_acceleration_weight == 0.01
    # quick: paper-fast made small, with a first generation that holds designs that fly
    quick = load_preset("quick")
    assert quick.population % 4 == 0 and quick.population <= 24 and quick.generations <= 6
    assert quick.solver == fast.solver and quick.design_space == fast.design_space
    assert (quick.screening, quick.precheck) == (fast.screening, fast.precheck)
    assert quick.scenarios == fast.scenarios
    assert quick.initial_designs == ("twist", "sweep_twist", "dihedral_sweep_twist")


def test_old_paper_runs_are_recognised(tmp_path):
    """A run folder written by the preset once called `paper` (now `paper-fast`) is refused by
    the new `paper` preset with the keys that differ and a word on the rename."""
    old = load_preset("paper-fast").replace(name="paper")
    new = load_preset("paper")
    text = describe_differences(old, new, limit=50)
    assert "solver.max_iterations: 200 there, 1000 now" in text
    assert "then called 'paper', now 'paper-fast'" in text
    assert "then called" not in describe_differences(new, old)


@pytest.mark.parametrize(
    "change, words",
    [
        ({"design_space": {"servomotors": ["XL330-M288-T", "NoSuchServo"]}},
         ["design_space.servomotors[1]", "NoSuchServo", "XL330-M077-T"]),
        ({"design_space": {"propulsion_units": ["Rocket"]}},
         ["design_space.propulsion_units[0]", "Rocket", "known"]),
        ({"design_space": {"chord": []}}, ["design_space.chord", "empty"]),
        ({"design_space": {"chord": {"min": 0.3, "max": 0.2, "step": 0.05}}},
         ["design_space.chord", "empty", "min 0.3 > max 0.2"]),
        ({"design_space": {"chord": [0.5]}}, ["design_space.chord", "0.5", "[0.1, 0.4]"]),
        ({"design_space": {"propulsion_units": []}}, ["design_space.propulsion_units", "empty"]),
        ({"design_space": {"servomotors": []}}, ["design_space.servomotors", "empty"]),
        ({"design_space": {"joint_kinds": ["fixed", "flap"]}},
         ["design_space.joint_kinds[1]", "flap", "dihedral"]),
        ({"design_space": {"wingspan": 1}}, ["design_space.wingspan", "allowed"]),
        ({"population": 10}, ["population = 10", "multiple of 4", "selTournamentDCD", "8 or 12"]),
        ({"initial_designs": ["nosuchdrone"]}, ["initial_designs[0]", "nosuchdrone", "twist"]),
        ({"initial_designs": ["twist"], "design_space": {"chord": [0.1]}},
         ["initial_designs[0]", "wing.chord", "not in the design space"]),
        ({"population": 2}, ["population", ">= 4"]),
        ({"mutation_probability": "1/0"}, ["mutation_probability"]),
        ({"crossover_probability": 1.5}, ["crossover_probability", "[0, 1]"]),
        ({"scenarios": []}, ["scenarios", "non-empty"]),
        ({"scenarios": ["slalm:v=8"]}, ["scenarios[0]", "slalm"]),
        ({"solver": {"max_cpu": 3}}, ["solver.max_cpu", "max_cpu_time"]),
        ({"solver": {"ipopt": {"mu_stratgy": "monotone"}}},
         ["solver", "unknown Ipopt option 'mu_stratgy'"]),
        ({"evaluator": "magic"}, ["evaluator", "solver, surrogate"]),
        ({"populaton": 8}, ["populaton", "allowed"]),
        ({"warm_start": "parent"}, ["warm_start", "'parent'", "own"]),
        ({"warm_start": "own", "screening": False}, ["warm_start: own", "needs screening"]),
    ],
)  # fmt: skip
def test_bad_run_files(tmp_path, change, words):
    data = surrogate_config()
    for k, v in change.items():
        data[k] = {**data.get(k, {}), **v} if isinstance(v, dict) and k == "design_space" else v
    path = write_config(tmp_path / "run.yaml", data)
    with pytest.raises(CodesignError) as err:
        RunConfig.from_yaml(path)
    msg = str(err.value)
    assert str(path) in msg
    for w in words:
        assert w in msg, msg


def test_bad_run_file_cli_exit_code(tmp_path):
    path = write_config(tmp_path / "bad.yaml", surrogate_config(population=6))
    r = subprocess.run([sys.executable, "-m", "morphdrone.cli", "codesign", "--config", str(path),
                        "--out", str(tmp_path / "out")], capture_output=True, text=True,
                       env=_env(), timeout=60)  # fmt: skip
    assert r.returncode == 2
    assert "population = 6" in r.stderr and r.stdout == ""
    assert not (tmp_path / "out").exists()


def test_run_file_preset_override_and_round_trip(tmp_path):
    # the preset's initial designs do not fit the narrowed space: the run file drops them
    data = {"preset": "quick", "population": 8, "generations": 1, "initial_designs": [],
            "design_space": {"chord": [0.2, 0.25]}}  # fmt: skip
    cfg = RunConfig.from_yaml(write_config(tmp_path / "r.yaml", data))
    assert (cfg.population, cfg.generations) == (8, 1)
    assert cfg.design_space.wing["chord"] == (0.2, 0.25)
    assert cfg.design_space.wing["x"] == load_preset("quick").design_space.wing["x"]
    again = RunConfig.from_dict(yaml.safe_load(cfg.to_yaml()))
    assert again == cfg and again.config_hash() == cfg.config_hash()


# ---- GA operators --------------------------------------------------------------------------


def test_crossover_cuts_at_group_boundaries(tmp_path):
    cfg = RunConfig.from_dict(surrogate_config(crossover_probability=1.0, mutation_probability=0))
    run = CodesignRun(cfg, tmp_path, progress=False)
    random.seed(5)  # outside run(), the operators draw from the global `random`
    pop = [run.new_individual() for _ in range(8)]
    for i, ind in enumerate(pop):
        ind.fitness.values = (float(i), float(8 - i))  # one front, so DCD uses crowding
        ind.fitness.crowding_dist = float(i)
    by_id = {ind.design_id: list(ind) for ind in pop}
    space = cfg.design_space
    for child in run.variation(pop):
        (pa, _), (pb, _) = child.parents
        a, b = by_id[pa], by_id[pb]
        options = [space.canonical(a[:k] + b[k:]) for k in space.cut_points]
        assert list(child) in options
    run.close()


# ---- the search with the surrogate evaluator ------------------------------------------------


def test_search_store_duplicates_and_outputs(tmp_path):
    cfg = RunConfig.from_dict(surrogate_config())
    res = run_codesign(cfg, tmp_path / "run", workers=2, progress=False, pick="knee")
    out = tmp_path / "run"
    s = res.extra
    store = ResultStore(out / "results.sqlite")
    # every design x scenario once in the store; later duplicates were looked up
    assert store.count() == s["stored_results"] == s["solves"] == s["evaluated_designs"]
    assert s["looked_up"] > 0
    assert s["solves"] + s["looked_up"] + s["repeats"] == cfg.population * (cfg.generations + 1)
    assert len(store.design_ids()) == s["evaluated_designs"]
    assert store.get_meta("codesign/last_generation") == 3
    # outputs
    rows = (out / "front.csv").read_text().splitlines()
    assert len(rows) == 1 + len(res.front) and rows[0].startswith("rank,design_id,energy")
    for ind in res.front:
        d = Design.from_yaml(out / "front" / f"{ind.design_id}.yaml")
        assert d.design_id() == ind.design_id
        assert (out / "front" / f"{ind.design_id}.urdf").read_text().startswith("<robot")
    for png in ("fronts", "hypervolume", "front_parameters"):
        assert (out / "plots" / f"{png}.png").read_bytes()[:4] == b"\x89PNG"
    picked = Design.from_yaml(out / "picked.yaml")
    assert picked.design_id() in {i.design_id for i in res.front}
    assert s["picked"]["pick"] == "knee"
    hv = s["hypervolume"]
    assert len(hv) == cfg.generations + 1 and hv[-1] > 0
    # the front is non-dominated within everything evaluated
    evaluated = (out / "evaluated.csv").read_text().splitlines()[1:]
    pts = [tuple(map(float, r.split(",")[2:4])) for r in evaluated]
    assert len(pts) == s["evaluated_designs"]
    best = {pts[i] for i in nondominated(pts)}
    assert {tuple(i.fitness.values) for i in res.front} <= best


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory) -> tuple:
    """An uninterrupted surrogate run (seed 3, 8 x 3 generations), one worker."""
    out = tmp_path_factory.mktemp("reference") / "run"
    run_codesign(RunConfig.from_dict(surrogate_config()), out, workers=1, progress=False)
    return final_state(out)


def test_same_seed_same_front(tmp_path, reference_run):
    for k, seed in enumerate((3, 4)):
        run_codesign(RunConfig.from_dict(surrogate_config(seed=seed)), tmp_path / f"r{k}",
                     workers=2, progress=False)  # fmt: skip
    # 1 or 2 workers: the order in which results arrive does not matter
    assert final_state(tmp_path / "r0") == reference_run
    assert final_state(tmp_path / "r1")[1] != reference_run[1]


def test_screening_skips_the_other_scenarios_of_designs_that_fail_the_first(tmp_path):
    two = [SCENARIO, "validation:d=40,gamma=0,r=0,v=10,pitch=0"]
    plain = tmp_path / "plain"
    screened = tmp_path / "screened"
    run_codesign(RunConfig.from_dict(surrogate_config(scenarios=two)), plain, workers=1,
                 progress=False)  # fmt: skip
    run_codesign(RunConfig.from_dict(surrogate_config(scenarios=two, screening=True)), screened,
                 workers=1, progress=False)  # fmt: skip
    # the surrogate fails a design on every scenario or none: screening changes no fitness
    assert final_state(screened)[:2] == final_state(plain)[:2]
    with ResultStore(screened / "results.sqlite") as store:
        rows = store.results()
    first, second = (load_scenario(s).scenario_id() for s in two)
    by_design: dict = {}
    for r in rows:
        by_design.setdefault(r["design_id"], {})[r["scenario_id"]] = r
    failed = [d for d, r in by_design.items() if not r[first]["success"]]
    flown = [d for d, r in by_design.items() if r[first]["success"]]
    assert failed and flown
    for d in failed:  # stored, failed, marked as not flown
        assert not by_design[d][second]["success"]
        assert by_design[d][second]["extra"].get("skipped")
        assert "screening" in by_design[d][second]["status"]
    for d in flown:
        assert not by_design[d][second]["extra"].get("skipped")
    # a run that does not screen treats the skipped rows as missing and solves them
    from morphdrone.codesign.nsga import _ReportingStore

    ohash = rows[0]["options_hash"]
    keys = [(d, second) for d in failed]
    assert (
        _ReportingStore(screened / "results.sqlite", screening=False).missing(keys, ohash) == keys
    )
    assert _ReportingStore(screened / "results.sqlite", screening=True).missing(keys, ohash) == []


def test_screening_all_stops_a_design_at_its_first_failed_scenario(tmp_path):
    # the surrogate fails designs that stall above the initial speed: those stalling between
    # 7 and 10 m/s fly the first and third scenarios and fail the second
    three = [SCENARIO, "validation:d=40,gamma=0,r=0,v=7,pitch=0",
             "validation:d=50,gamma=0,r=0,v=10,pitch=0"]  # fmt: skip
    runs = {}
    for mode in (True, "all"):
        out = tmp_path / str(mode)
        run_codesign(RunConfig.from_dict(surrogate_config(scenarios=three, screening=mode)), out,
                     workers=1, progress=False)  # fmt: skip
        with ResultStore(out / "results.sqlite") as store:
            by_design: dict = {}
            for r in store.results():
                by_design.setdefault(r["design_id"], {})[r["scenario_id"]] = r
        runs[mode] = by_design
    first, second, third = (load_scenario(s).scenario_id() for s in three)
    stopped = 0
    for mode, by_design in runs.items():
        for results in by_design.values():
            if not results[first]["success"] or results[second]["success"]:
                continue
            # failed the second scenario after flying the first
            if mode == "all":
                assert results[third]["extra"].get("skipped")
                assert second in results[third]["status"]
                stopped += 1
            else:  # screening on the first scenario only: the third is flown
                assert results[third]["success"]
    assert stopped > 0
    with pytest.raises(CodesignError, match="screening must be true"):
        RunConfig.from_dict(surrogate_config(screening="second"))


def test_dask_scheduler_same_front(tmp_path, reference_run):
    # in-process workers: Dask draws from the global `random` while the search runs; the
    # search keeps its own random state, so the front is the same
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster:  # fmt: skip
        res = run_codesign(RunConfig.from_dict(surrogate_config()), tmp_path / "dask",
                           scheduler=cluster, progress=False)  # fmt: skip
    assert final_state(tmp_path / "dask") == reference_run
    assert res.extra["solves"] == res.extra["stored_results"]


def _env() -> dict:
    # the subprocess imports the same morphdrone as this test: the installed package (with its
    # compiled core) when the suite runs against an install, the source tree in a checkout
    import morphdrone

    env = dict(os.environ)
    here = str(Path(morphdrone.__file__).resolve().parents[1])
    env["PYTHONPATH"] = here + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _start(args: list[str]) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "morphdrone.cli", "codesign", "--workers", "2", *args]
    # own session: kill -9 takes the worker processes too, like a node going down
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env(),
                            start_new_session=True)  # fmt: skip


def _count(out: Path) -> int:
    db = out / "results.sqlite"
    if not db.exists():
        return 0
    with ResultStore(db) as s:
        return s.count()


def _checkpoint_results(out: Path, gen: int) -> int | None:
    p = out / "checkpoints" / f"gen_{gen:04d}.pkl"
    if not p.exists():
        return None
    with open(p, "rb") as f:
        return pickle.load(f)["results"]


def _kill(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)  # the whole session: the run and its workers
    proc.wait(timeout=30)


def _wait(proc: subprocess.Popen, cond, deadline: float) -> None:
    while not cond():
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline, "timed out waiting to kill the run"
        time.sleep(0.005)


def test_resume_after_kill_between_and_inside_generations(tmp_path, reference_run):
    """kill -9 right after generation 1's checkpoint, resume; kill -9 again in the middle of
    generation 2 (some of its results stored), resume to the end: the same front, population
    and history as the uninterrupted run, and no result computed twice."""
    # the delay only slows the evaluations down enough to be killed between two of them
    cfg = write_config(tmp_path / "cfg.yaml", surrogate_config(evaluator_delay=0.2))
    out = tmp_path / "killed"
    deadline = time.monotonic() + 60
    proc = _start(["--config", str(cfg), "--out", str(out)])
    try:
        _wait(proc, lambda: _checkpoint_results(out, 1) is not None, deadline)
        _kill(proc)
    finally:
        _kill(proc)
    n1 = _checkpoint_results(out, 1)
    assert _count(out) == n1  # killed between generations 1 and 2

    proc = _start(["--resume", str(out)])
    try:
        _wait(proc, lambda: _count(out) > n1, deadline)
        _kill(proc)
    finally:
        _kill(proc)
    assert _checkpoint_results(out, 2) is None  # killed inside generation 2
    assert _count(out) > n1

    r = subprocess.run([sys.executable, "-m", "morphdrone.cli", "codesign", "--resume", str(out)],
                       capture_output=True, text=True, env=_env(), timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["resumed_from_generation"] == 1
    assert "gen 2/3" in r.stderr and "gen 3/3" in r.stderr  # a progress bar per generation
    assert final_state(out) == reference_run
    # nothing computed twice: as many results as designs evaluated
    assert _count(out) == summary["evaluated_designs"] == len(ResultStore(out / "results.sqlite")
                                                                 .design_ids())  # fmt: skip


def test_evaluator_errors_stop_the_run_and_are_redone_on_resume(tmp_path, reference_run):
    """Exceptions (a broken install) are not infeasible designs: a generation where every
    evaluation raised stops the run before its checkpoint, and a resume computes them again."""
    cfg = write_config(tmp_path / "cfg.yaml", surrogate_config())
    out = tmp_path / "broken"
    cmd = [sys.executable, "-m", "morphdrone.cli", "codesign", "--no-progress"]
    # The broken install: a sitecustomize module, imported by every interpreter of the run (the
    # CLI, its forkserver and the workers), replaces the surrogate by one that raises.
    inject = tmp_path / "inject"
    inject.mkdir()
    (inject / "sitecustomize.py").write_text(
        # the module, not the package's function of the same name
        "import importlib\n\n"
        "evaluate = importlib.import_module('morphdrone.codesign.evaluate')\n\n\n"
        "def broken(*args, **kwargs):\n"
        "    raise RuntimeError('a broken installation')\n\n\n"
        "evaluate.surrogate = broken\n"
    )
    env = _env()
    env["PYTHONPATH"] = str(inject) + os.pathsep + env["PYTHONPATH"]
    r = subprocess.run(cmd + ["--config", str(cfg), "--out", str(out)], capture_output=True,
                       text=True, env=env, timeout=120)  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert "all 8 evaluations raised" in r.stderr and "--resume" in r.stderr
    assert not (out / "checkpoints").exists()
    rows = ResultStore(out / "results.sqlite").results()
    assert len(rows) == 8 and all(row["extra"].get("error") for row in rows)
    r = subprocess.run(cmd + ["--resume", str(out)], capture_output=True, text=True, env=_env(),
                       timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert final_state(out) == reference_run
    rows = ResultStore(out / "results.sqlite").results()
    assert not any(row["extra"].get("error") for row in rows)


def test_cli_continues_the_same_run_and_refuses_another(tmp_path):
    cfg = write_config(tmp_path / "cfg.yaml", surrogate_config(generations=1, population=4))
    out = tmp_path / "o"
    run_codesign(RunConfig.from_yaml(cfg), out, workers=1, progress=False)
    base = [sys.executable, "-m", "morphdrone.cli", "codesign", "--no-progress"]
    # the same run file into its folder: continued (here: nothing left to do), and said so
    r = subprocess.run(base + ["--config", str(cfg), "--out", str(out)], capture_output=True,
                       text=True, env=_env(), timeout=60)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert f"output: resuming the codesign run in {out}" in r.stderr
    # another run file: refused, with what differs and what to do
    r = subprocess.run(base + ["--config", str(cfg), "--out", str(out), "--seed", "9"],
                       capture_output=True, text=True, env=_env(), timeout=60)  # fmt: skip
    assert r.returncode == 2
    assert "seed: 3 there, 9 now" in r.stderr and f"--resume {out}" in r.stderr, r.stderr
    assert "--overwrite" in r.stderr
    r = subprocess.run(base + ["--resume", str(out), "--seed", "9"], capture_output=True,
                       text=True, env=_env(), timeout=60)  # fmt: skip
    assert r.returncode == 2 and "--seed" in r.stderr
    r = subprocess.run(base + ["--resume", str(tmp_path)], capture_output=True, text=True,
                       env=_env(), timeout=60)  # fmt: skip
    assert r.returncode == 2 and "run.yaml" in r.stderr


# ---- front utilities ------------------------------------------------------------------------


def test_front_utilities():
    pts = [(1.0, 3.0), (2.0, 1.0), (3.0, 3.0), (1.5, 2.0)]
    assert nondominated(pts) == [0, 1, 3]
    assert hypervolume([(1, 3), (2, 1)], (4, 4)) == pytest.approx(7.0)
    assert hypervolume([(5, 1)], (4, 4)) == 0.0
    front = [(0.0, 1.0), (0.1, 0.2), (1.0, 0.0)]
    assert knee_index(front) == 1
    assert pick_index(front, "min-energy") == 0 and pick_index(front, "min-time") == 2


# ---- the real solver ------------------------------------------------------------------------

REAL = {
    "name": "tiny",
    "population": 4,
    "generations": 2,
    "seed": 2,
    "scenarios": [SCENARIO],
    "solver": {"max_iterations": 150, "max_cpu_time": 20, "retry": False},
    "warm_start": True,
    # around the shipped example "twist", which flies this mission
    "design_space": {"x": [-0.35], "z": [0.02], "roll": [6], "pitch": [-6], "yaw": [2],
                     "chord": [0.2], "aspect_ratio": [4.0, 4.5], "joint_kinds": ["twist"],
                     "joint_slots": 1, "servomotors": ["XC330-M181-T"],
                     "propulsion_units": ["Hypetrain Blaster 2207 2450Kv Gemfan 5040"],
                     "controller_weights": [10, 20]},
}  # fmt: skip


def test_small_search_with_the_solver(tmp_path):
    cfg = RunConfig.from_dict(REAL)
    out = tmp_path / "tiny"
    res = run_codesign(cfg, out, workers=2, progress=False, pick="min-energy")
    s = res.extra
    assert s["evaluated_designs"] == s["solves"] <= cfg.design_space.size == 4
    store = ResultStore(out / "results.sqlite")
    rows = store.results()
    assert rows and any(r["success"] for r in rows)
    for r in rows:
        if r["success"]:
            assert r["energy"] > 0 and 2.0 < r["mission_time"] < 10.0
            assert Path(r["trajectory_path"]).is_file()  # kept for the children's warm starts
    assert s["front"] and s["front_feasible"] >= 1
    assert Design.from_yaml(out / "picked.yaml").joints[0].kind == "twist"
    assert s["solves"] + s["looked_up"] + s["repeats"] == cfg.population * (cfg.generations + 1)


def test_own_warm_start_flies_later_scenarios_from_the_first(tmp_path):
    # the same tiny search through two missions, the second started from the first's trajectory
    second = "validation:d=30,gamma=10,r=0,v=10,pitch=3"
    cfg = RunConfig.from_dict({**REAL, "scenarios": [SCENARIO, second], "warm_start": "own",
                               "screening": "all", "generations": 0})  # fmt: skip
    out = tmp_path / "own"
    run_codesign(cfg, out, workers=1, progress=False)
    rows = ResultStore(out / "results.sqlite").results()
    names = {r["scenario_id"]: r["scenario_name"] for r in rows}
    firsts = {r["design_id"]: r for r in rows if names[r["scenario_id"]] == SCENARIO}
    later = [r for r in rows if names[r["scenario_id"]] == second and r["iterations"]]
    assert any(f["success"] for f in firsts.values()) and later
    for r in later:  # flown only after the first succeeded, and from its trajectory
        assert firsts[r["design_id"]]["success"]
        extra = r["extra"]
        assert extra["warm_started"] and extra["warm_start_from"] == r["design_id"], extra
        assert extra["attempts"][0].startswith("own"), extra
    for f in firsts.values():
        assert not f["extra"]["warm_started"]
