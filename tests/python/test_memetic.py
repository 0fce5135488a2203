"""The memetic co-design (run file `refine`, `morphdrone codesign --refine K`): off-grid wing
values in the chromosome, their inheritance through crossover and mutation, the refine settings
and their errors, and a small search with the real solver in which refined designs join the
population, reach the front, keep their results in the store and are looked up on resume."""

from __future__ import annotations

import copy
import csv
import json

import pytest
import yaml
from deap import tools
from morphdrone.codesign import CodesignError, CodesignRun, DesignSpace, RunConfig, run_codesign
from morphdrone.codesign.config import RefineSettings
from morphdrone.codesign.memetic import choose
from morphdrone.codesign.space import WING_GENES
from morphdrone.design import Design, load_example
from morphdrone.store import ResultStore

MISSIONS = ["slalom:v=10,pitch=0", "slalom:v=12,pitch=0"]


def test_offgrid_values_replace_the_grid_values_and_are_checked():
    space = DesignSpace.paper()
    genes = space.encode(load_example("twist"))
    on_grid = space.decode(genes)
    off = space.decode(genes, {"chord": 0.2123, "yaw": -1.5})
    assert off.wing.chord == 0.2123 and off.wing.yaw == -1.5
    assert off.wing.x == on_grid.wing.x and off.joints == on_grid.joints
    assert off.design_id() != on_grid.design_id()
    assert space.wing["chord"][space.snap("chord", 0.2123)] == 0.2
    assert space.wing["yaw"][space.snap("yaw", -1.5)] == -2.0
    with pytest.raises(CodesignError, match="only wing genes"):
        space.decode(genes, {"span": 0.5})
    with pytest.raises(CodesignError, match="outside the allowed range"):
        space.decode(genes, {"chord": 0.9})


def _surrogate_run(tmp_path, **over) -> CodesignRun:
    data = {"name": "t", "population": 8, "generations": 2, "seed": 5, "scenarios": [MISSIONS[0]],
            "evaluator": "surrogate", "crossover_probability": 1.0, **over}  # fmt: skip
    run = CodesignRun(RunConfig.from_dict(data), tmp_path, workers=1, progress=False)
    run.seed(5)
    return run


def _beside(values: tuple[float, ...], index: int) -> float:
    """A value off the grid, nearest to values[index] and inside the range."""
    step = values[1] - values[0]
    return values[index] + (0.1 if index + 1 < len(values) else -0.1) * step


def test_offgrid_values_travel_with_their_genes_and_mutation_drops_them(tmp_path):
    run = _surrogate_run(tmp_path, mutation_probability=0.3)
    with run._search_random():
        population = [run.new_individual() for _ in range(8)]
    for k, ind in enumerate(population):
        ind.fitness.values = (float(k), float(8 - k))  # one front: every individual survives
        if k % 2 == 0:  # chord and yaw off the grid, beside their genes' grid values
            ind.offgrid = {n: _beside(run.space.wing[n], ind[WING_GENES.index(n)])
                           for n in ("chord", "yaw")}  # fmt: skip
            ind.refined_from = "parent"
            run._identify(ind)
    population = tools.selNSGA2(population, 8)
    parents = {i.design_id: dict(i.offgrid) for i in population}
    offered = {(n, v) for off in parents.values() for n, v in off.items()}
    with run._search_random():
        children = run.variation(population)
    carried = 0
    for child in children:
        assert child.refined_from == ""  # a child is the search's, not a refinement
        design = run.space.decode(child, child.offgrid)
        for name, value in child.offgrid.items():
            assert (name, value) in offered  # inherited, never made up
            assert child[WING_GENES.index(name)] == run.space.snap(name, value)
            assert getattr(design.wing, name) == value
            carried += 1
        assert child.design_id == design.design_id()
    assert carried > 0  # seed 5: some off-grid values survive crossover and mutation
    # a mutated gene lost its value: fewer carried than the parents offered, pairwise
    assert carried < 2 * sum(len(o) for o in parents.values())


def test_refine_settings_and_their_errors(tmp_path):
    base = {"scenarios": [MISSIONS[0]]}
    plain = RunConfig.from_dict(base)
    assert "refine" not in plain.to_dict()  # the hash of runs without refinement is unchanged
    cfg = RunConfig.from_dict({**base, "refine": {"designs": 2, "every": 3}})
    assert cfg.refine == RefineSettings(designs=2, every=3)
    assert RunConfig.from_dict(cfg.to_dict()) == cfg
    assert [g for g in range(8) if cfg.refine.due(g, 7)] == [3, 6, 7]
    assert [g for g in range(8) if RefineSettings(designs=1).due(g, 7)] == [7]
    for bad, message in [
        ({"designs": -1}, r"refine.designs must be an integer >= 0"),
        ({"designs": 1, "steps": 0}, r"refine.steps must be an integer >= 1"),
        ({"designs": 1, "parameters": ["span"]}, r"'span' is not one of chord"),
        ({"designs": 1, "parameters": []}, r"non-empty list"),
        ({"designs": 1, "often": 2}, r"unknown key\(s\) often"),
        ([1], r"must be a mapping"),
    ]:
        with pytest.raises(CodesignError, match=message):
            RunConfig.from_dict({**base, "refine": bad})
    with pytest.raises(CodesignError, match="needs evaluator: solver"):
        RunConfig.from_dict({**base, "evaluator": "surrogate", "refine": {"designs": 1}})


def test_the_command_line_refuses_refine_flags_without_designs(tmp_path, capsys):
    from morphdrone.cli import main

    argv = ["codesign", "--refine-every", "2", "--out", str(tmp_path / "r"), "--no-progress"]
    assert main(argv) == 2
    assert "--refine-every and --refine-steps need designs to refine" in capsys.readouterr().err


def test_choose_spreads_along_the_front_and_skips_failed_and_refined():
    class Ind:
        def __init__(self, i, failed=0):
            self.design_id, self.n_failed = f"d{i}", failed
            self.fitness = type("F", (), {"values": (float(i), float(10 - i))})()

    front = [Ind(i) for i in range(7)] + [Ind(7, failed=1)]
    assert [i.design_id for i in choose(front, 3, set())] == ["d0", "d3", "d6"]
    assert [i.design_id for i in choose(front, 3, {"d0"})] == ["d1", "d3", "d6"]
    assert len(choose(front, 10, set())) == 7  # never a design that failed a scenario


@pytest.fixture(scope="module")
def memetic_run(tmp_path_factory):
    """Two examples and two random designs, one generation, then the two front designs refined
    over two slaloms in two BFGS steps each (measured: about 10 s on 2 workers)."""
    out = tmp_path_factory.mktemp("memetic") / "run"
    config = RunConfig.from_dict({
        "preset": "quick", "population": 4, "generations": 1, "scenarios": MISSIONS,
        "initial_designs": ["twist", "sweep_twist"], "refine": {"designs": 2, "steps": 2},
    })  # fmt: skip
    result = run_codesign(config, out, workers=2, progress=False)
    return out, result


def test_refined_designs_join_the_population_and_reach_the_front(memetic_run):
    out, result = memetic_run
    summary = result.extra
    refinements = summary["refinements"]
    assert len(refinements) == 2 and all("error" not in r for r in refinements)
    for r in refinements:  # each refined design flies both slaloms better than its parent
        before, after = r["objective"]
        assert after < before
        back = Design.from_yaml(out / "refinements" / r["parent"] / "refined.yaml")
        assert back.design_id() == r["refined"]
    assert summary["front_refined"] >= 1 and summary["front_off_grid"] >= 1
    rows = list(csv.DictReader((out / "front.csv").open()))
    refined_rows = [row for row in rows if row["refined_from"]]
    assert refined_rows and all(row["off_grid"] for row in refined_rows)
    with ResultStore(out / "results.sqlite") as store:
        ohash = store.get_meta("codesign/options_hash")
        for r in refinements:
            # named as the run names every design, in the store as in front/ and refinements/
            assert yaml.safe_load(store.design_yaml(r["refined"]))["name"] == f"cd_{r['refined']}"
            for mission in MISSIONS:
                from morphdrone.scenarios import load_scenario

                stored = store.get(r["refined"], load_scenario(mission).scenario_id(), ohash)
                assert stored is not None and stored["success"]
                assert stored["extra"]["attempts"][0].startswith("refinement check")
    refined_ids = {r["refined"] for r in refinements}
    assert refined_ids & {i.design_id for i in result.front}


def test_a_resumed_run_looks_its_refinements_up(memetic_run, tmp_path):
    out, result = memetic_run
    resumed = tmp_path / "resumed"
    import shutil

    shutil.copytree(out, resumed)
    (resumed / "checkpoints" / "gen_0001.pkl").unlink()  # as if killed after the refinement
    reports = sorted((resumed / "refinements").glob("*/refine.json"))
    stamps = [p.stat().st_mtime_ns for p in reports]
    again = run_codesign(None, resumed, workers=2, progress=False, resume=True)
    assert [p.stat().st_mtime_ns for p in reports] == stamps  # not refined again
    assert [(i.design_id, i.fitness.values) for i in again.front] == [
        (i.design_id, i.fitness.values) for i in result.front
    ]
    state = yaml.safe_load((resumed / "run.yaml").read_text())
    assert state["refine"]["designs"] == 2
    assert json.loads((resumed / "summary.json").read_text())["front_refined"] >= 1
    assert copy.deepcopy(again.front[0]).offgrid == again.front[0].offgrid
