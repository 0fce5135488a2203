"""`morphdrone compare DESIGN... --baseline bix3`: the paper's comparison of co-designed drones
with a fixed-wing baseline (the paper's Fig. 9) as one command.

It runs (or resumes) the validation sweep of the designs and the baseline into one run folder
(the store of `morphdrone validate`), pairs each design with the baseline mission by mission over
the missions both solved (morphdrone.reports.paired), prints the median and quartiles of the
energy and time changes, writes them as `compare.csv` and `compare.json`, and draws the paper's
Fig. 9 with each design beside the baseline (`compare_boxes.png`).

    from morphdrone.compare import run_compare
    result = run_compare(designs, baseline, scenarios, "results/compare", workers=2)
    print(format_table(result.rows))

With `paper_aero=FOLDER` every drone flies with the paper's aerodynamic tables
(morphdrone.paper_aero) instead of morphdrone's models. The run folder records which
aerodynamics and solver options it was made with (store metadata `compare`); a rerun into it
with other settings is refused, so results of the two kinds are never paired.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from .store import ResultStore

COMPARE_META = "compare"
TABLE_CSV = "compare.csv"
TABLE_JSON = "compare.json"
FIGURE_NAME = "compare_boxes.png"
PAPER_MISSIONS = 972

# The paper's results against bix3 over its 972 validation missions, medians of the published
# runs' records (energy change %, time change %). The paper's text states the range: "a decrease
# in average energy consumption by 37-74 % and a decrease in time to complete the scenario by
# 22-33 % compared to bix3".
PUBLISHED_MEDIANS: dict[str, tuple[float, float]] = {
    "opt1": (-75.0, -22.0),
    "opt2": (-59.0, -36.0),
    "opt3": (-58.0, -26.0),
    "opt4": (-39.0, -33.0),
}
PUBLISHED_BASELINE = "bix3"
PAPER_TEXT = "37-74 % less energy on average and 22-33 % less time than bix3"


@dataclass
class CompareRow:
    """One design against the baseline. Changes are fractions (-0.5: half the baseline's);
    NaN when no mission was paired."""

    design: str
    design_id: str
    baseline: str
    baseline_id: str
    missions: int  # missions of this comparison
    solved: int  # by the design
    baseline_solved: int
    paired: int  # solved by both
    energy_change_median: float
    energy_change_q25: float
    energy_change_q75: float
    energy_less_share: float  # share of the paired missions where the design needs less
    time_change_median: float
    time_change_q25: float
    time_change_q75: float
    time_less_share: float
    aerodynamics: str
    published_energy_change: float | None = None  # percent, the paper's (PUBLISHED_MEDIANS)
    published_time_change: float | None = None
    # per paired mission, for the figure: E/d [J/m], t/d [s/m]
    energy_per_d: list[float] = field(default_factory=list, repr=False)
    baseline_energy_per_d: list[float] = field(default_factory=list, repr=False)
    time_per_d: list[float] = field(default_factory=list, repr=False)
    baseline_time_per_d: list[float] = field(default_factory=list, repr=False)

    def record(self) -> dict[str, Any]:
        """The row without the per-mission lists, NaN as None (JSON, CSV)."""
        d = {k: v for k, v in asdict(self).items() if not isinstance(v, list)}
        return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in d.items()}


@dataclass
class CompareResult:
    rows: list[CompareRow]
    failed: dict[str, int]  # design name -> stored results that did not succeed
    errors: int  # tasks that broke in this call (exceptions, dead workers)
    paths: dict[str, Path]
    settings: dict[str, Any]
    published: bool  # the paper's figures apply (bix3 baseline, missions of the paper's sweep)
    coverage: int  # how many of the paper's 972 missions the comparison covers
    tasks: int = 0  # design x scenario tasks of the comparison
    diagnoses: list[Any] | None = None  # with diagnose=True: morphdrone.diagnose's verdicts


# -- settings -----------------------------------------------------------------------------------


def run_settings(options: Any, paper_tables: Any = None) -> dict[str, Any]:
    """What results of a compare run depend on besides the designs: aerodynamics and solver
    options. Two runs with other settings are never mixed in one folder."""
    from .paper_aero import sha256
    from .sweep import options_hash

    tables = {p.name: sha256(p) for p in paper_tables.files()} if paper_tables else {}
    return {
        "aerodynamics": "paper tables" if paper_tables else "design models",
        "paper_tables": tables,
        "options": options.to_dict(),
        "options_hash": options_hash(options),
    }


def settings_differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    from .reports.paired import _option_differences

    out = []
    if old.get("aerodynamics") != new["aerodynamics"]:
        out.append(f"aerodynamics: {old.get('aerodynamics')} there, {new['aerodynamics']} now")
    elif old.get("paper_tables", {}) != new["paper_tables"]:
        a, b = old.get("paper_tables", {}), new["paper_tables"]
        changed = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        out.append(f"the paper's tables differ: {', '.join(changed)} (added, removed or "
                   "changed)")  # fmt: skip
    if old.get("options_hash") != new["options_hash"]:
        named = _option_differences(old.get("options"), new["options"])
        out.extend(named or ["solver options"])
    return out


# -- pairing ------------------------------------------------------------------------------------


def pair_rows(store: ResultStore, meta: dict[str, Any] | None = None) -> list[CompareRow]:
    """Each design of the compare run recorded in `store` against its baseline, over the
    missions of that run both solved with that run's options."""
    from .reports.paired import compare_solved
    from .validate import scenario_length

    meta = meta or store.get_meta(COMPARE_META)
    if not meta:
        raise ValueError(f"{store.path}: not a compare run (no `{COMPARE_META}` metadata)")
    ohash = meta["options_hash"]
    scenarios = set(meta["scenario_ids"])
    designs = {d["id"]: d for d in meta["designs"]}
    base = meta["baseline"]
    solved: dict[str, dict[str, tuple[float, float]]] = {i: {} for i in designs}
    counts: dict[str, int] = dict.fromkeys(designs, 0)
    names: dict[str, str] = {}  # scenario id -> name (missions are paired by id)
    for r in store.results():
        did, sid = r["design_id"], r["scenario_id"]
        if did not in designs or sid not in scenarios or r["options_hash"] != ohash:
            continue
        counts[did] += 1
        names[sid] = r.get("scenario_name") or sid
        if r["success"] and r.get("energy") is not None and r.get("mission_time") is not None:
            solved[did][sid] = (float(r["energy"]), float(r["mission_time"]))
    lengths = {s: scenario_length(n, store.scenario_yaml(s)) for s, n in names.items()}
    published = meta.get("published", False)
    labels = _labels(meta["designs"])
    rows = []
    for d in meta["designs"]:
        if d["id"] == base["id"]:
            continue
        c = compare_solved(labels[d["id"]], solved[d["id"]], labels[base["id"]],
                           solved[base["id"]], empty_ok=True)  # fmt: skip
        s = c.stats()
        d_len = [lengths[m] for m in c.common]
        ref = PUBLISHED_MEDIANS.get(d["name"]) if published else None
        rows.append(CompareRow(
            design=labels[d["id"]], design_id=d["id"], baseline=labels[base["id"]],
            baseline_id=base["id"], missions=len(scenarios), solved=len(solved[d["id"]]),
            baseline_solved=len(solved[base["id"]]), paired=c.missions,
            **s, aerodynamics=d["aerodynamics"]["source"],
            published_energy_change=ref[0] if ref else None,
            published_time_change=ref[1] if ref else None,
            energy_per_d=[float(v[0] / x) for v, x in zip(c.values_a, d_len, strict=True)],
            baseline_energy_per_d=[float(v[0] / x) for v, x in zip(c.values_b, d_len, strict=True)],
            time_per_d=[float(v[1] / x) for v, x in zip(c.values_a, d_len, strict=True)],
            baseline_time_per_d=[float(v[1] / x) for v, x in zip(c.values_b, d_len, strict=True)],
        ))  # fmt: skip
    return rows


def _labels(designs: Sequence[dict[str, Any]]) -> dict[str, str]:
    """Design names, made unique with the id's start where two designs share one."""
    seen: dict[str, int] = {}
    for d in designs:
        seen[d["name"]] = seen.get(d["name"], 0) + 1
    return {d["id"]: d["name"] if seen[d["name"]] == 1 else f"{d['name']} ({d['id'][:6]})"
            for d in designs}  # fmt: skip


def _pct(x: float | None, spec: str = "+.1f") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x * 100:{spec}}%"


def format_table(rows: Sequence[CompareRow], published: bool = False, coverage: int = 0) -> str:
    """The comparison as plain text: changes are medians over the paired missions with the
    quartiles in brackets, then the share of missions where the design needs less."""
    head = (f"{'design':<20} {'solved':>7} {'base':>7} {'paired':>6}  "
            f"{'energy change [q1 .. q3]':<28} {'less':>5}  {'time change [q1 .. q3]':<28} "
            f"{'less':>5}")  # fmt: skip
    if published:
        head += f"  {'paper E':>8} {'paper t':>8}"
    lines = [head, "-" * len(head)]
    for r in rows:
        e = f"{_pct(r.energy_change_median)} [{_pct(r.energy_change_q25)} .. " \
            f"{_pct(r.energy_change_q75)}]"  # fmt: skip
        t = f"{_pct(r.time_change_median)} [{_pct(r.time_change_q25)} .. " \
            f"{_pct(r.time_change_q75)}]"  # fmt: skip
        line = (f"{r.design[:20]:<20} {f'{r.solved}/{r.missions}':>7} "
                f"{f'{r.baseline_solved}/{r.missions}':>7} {r.paired:>6}  {e:<28} "
                f"{_pct(r.energy_less_share, '.0f'):>5}  {t:<28} "
                f"{_pct(r.time_less_share, '.0f'):>5}")  # fmt: skip
        if published:
            pe, pt = r.published_energy_change, r.published_time_change
            line += (f"  {f'{pe:+.0f}%' if pe is not None else '-':>8} "
                     f"{f'{pt:+.0f}%' if pt is not None else '-':>8}")  # fmt: skip
        lines.append(line)
    base = rows[0].baseline if rows else "the baseline"
    lines.append(f"changes against {base}: median [quartiles] over the missions both solved; "
                 "less: share of those missions where the design needs less")  # fmt: skip
    if published:
        cover = (
            ""
            if coverage >= PAPER_MISSIONS
            else f" (this comparison covers {coverage} of those {PAPER_MISSIONS} missions)"
        )
        lines.append(
            f"paper E, paper t: medians of the published runs over the paper's "
            f"{PAPER_MISSIONS} missions{cover}; the paper's text: {PAPER_TEXT}"
        )
    return "\n".join(lines)


def write_table(rows: Sequence[CompareRow], run: Path, settings: dict[str, Any]) -> dict[str, Path]:
    """compare.csv (one line per design) and compare.json (the rows and the run's settings)."""
    records = [r.record() for r in rows]
    csv_path, json_path = run / TABLE_CSV, run / TABLE_JSON
    fields = list(records[0]) if records else list(CompareRow.__dataclass_fields__)
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[k for k in fields if not k.endswith("per_d")])
        w.writeheader()
        for rec in records:
            w.writerow({k: ("" if v is None else v) for k, v in rec.items()})
    json_path.write_text(json.dumps({"settings": settings, "rows": records}, indent=2))
    return {"csv": csv_path, "json": json_path}


def write_figure(rows: Sequence[CompareRow], path: Path) -> Path:
    from .reports.plots import plot_paired_boxes

    pairs = [{"label": r.design, "baseline": r.baseline, "energy_per_d": r.energy_per_d,
              "baseline_energy_per_d": r.baseline_energy_per_d, "time_per_d": r.time_per_d,
              "baseline_time_per_d": r.baseline_time_per_d} for r in rows]  # fmt: skip
    return plot_paired_boxes(pairs, path)


# -- the run ------------------------------------------------------------------------------------


def run_compare(
    designs: Sequence[Any],
    baseline: Any,
    scenarios: Sequence[Any],
    run_dir: str | Path,
    *,
    solve: dict[str, Any] | None = None,
    paper_aero: str | Path | None = None,
    workers: int = 2,
    scheduler: Any = None,
    trajectories: bool = True,
    progress: bool = True,
    task_timeout: float | None = None,
    paper_sweep: bool = False,
    diagnose: bool = False,
) -> CompareResult:
    """Run (or resume) the sweep of `designs` and `baseline` over `scenarios` into run_dir, then
    pair each design with the baseline. paper_aero: a folder of the paper's tables that every
    drone flies with. paper_sweep: the scenarios are (a part of) the paper's validation sweep, so
    the paper's figures are shown beside ours. diagnose: fly each failed solve again with one
    setting relaxed at a time (morphdrone.diagnose) and write failures.csv. Bad input raises
    ValueError before any solve."""
    from . import validate as v
    from .paper_aero import CACHE_DIR, PaperTables, aero_record, with_paper_aero

    run = Path(run_dir).resolve()
    options = v.ValidateOptions(solve=dict(solve or {}), task_timeout=task_timeout)
    options.solve_options().validate()
    tables = PaperTables.read(paper_aero) if paper_aero is not None else None
    if tables is not None:  # every table a drone needs, named before anything is fitted
        for d in [baseline, *designs]:
            tables.needed(d)
    settings = run_settings(options, tables)
    store_path = run / v.STORE_NAME
    if store_path.is_file():
        old = ResultStore(store_path).get_meta(COMPARE_META)
        diff = settings_differences(old, settings) if old else []
        if diff:
            raise ValueError(
                f"{run} holds a compare run with other settings ({'; '.join(diff)});"
                " its results would be mixed with these: use another --out"
            )
    if tables is not None:
        v.log(f"compare: fitting the paper's tables into {run / CACHE_DIR} (cached)")
        baseline = with_paper_aero(baseline, tables, run / CACHE_DIR)
        designs = [with_paper_aero(d, tables, run / CACHE_DIR) for d in designs]
    drones: dict[str, Any] = {}
    for d in [*designs, baseline]:
        drones.setdefault(d.design_id(), d)  # the baseline among the designs: one set of tasks
    base_id = baseline.design_id()
    if len(drones) < 2:
        raise ValueError("compare needs at least one design besides the baseline")
    summary, store, options = v.run_validation(
        list(drones.values()), scenarios, run, workers=workers, scheduler=scheduler,
        solve=solve, trajectories=trajectories, progress=progress, task_timeout=task_timeout,
    )  # fmt: skip
    published = paper_sweep and baseline.name == PUBLISHED_BASELINE
    meta = {
        **settings,
        "baseline": {"id": base_id, "name": baseline.name},
        "designs": [
            {"id": i, "name": d.name, "aerodynamics": aero_record(d)} for i, d in drones.items()
        ],  # fmt: skip
        "scenario_ids": [s.scenario_id() for s in scenarios],
        "published": published,
    }
    if meta["options_hash"] != v.options_hash(options):
        raise RuntimeError("compare: the settings' options hash is not the sweep's")  # a bug
    store.set_meta(COMPARE_META, meta)
    rows = pair_rows(store, meta)
    paths = write_table(rows, run, settings)
    paths["figure"] = write_figure(rows, run / FIGURE_NAME)
    paths["store"] = store_path
    keys = {(i, s.scenario_id()) for i in drones for s in scenarios}
    failed: dict[str, int] = {}
    for r in store.results():
        if (
            (r["design_id"], r["scenario_id"]) in keys
            and r["options_hash"] == meta["options_hash"]
            and not r["success"]
        ):
            name = drones[r["design_id"]].name
            failed[name] = failed.get(name, 0) + 1
    diagnoses = None
    if diagnose:
        from .diagnose import FAILURES_CSV, diagnose_failures

        diagnoses = diagnose_failures(store, drones, {s.scenario_id(): s for s in scenarios},
                                      options, run, workers=workers, scheduler=scheduler,
                                      progress=progress)  # fmt: skip
        paths["failures"] = run / FAILURES_CSV
    return CompareResult(rows, failed, summary.errors, paths, settings, published,
                         len(scenarios) if paper_sweep else 0, len(keys), diagnoses)  # fmt: skip
