"""The initial-state check against the solver, on the missions a run stored.

For every (design, scenario) result of a `validate` or `codesign` run folder (precheck
rejections and screened-out pairs left out), asks `initial_state_infeasibility` whether the start
can be held, and counts the flagged missions by their stored outcome. A flagged mission that the
stored solve succeeded on would be a wrong claim of the check; the time and iterations the
stored solves spent on the flagged failures are what the check now saves.

    PYTHONPATH=python python bench/check_initial_states.py /work/runs/paper_s9
"""

from __future__ import annotations

import argparse
import collections
import sqlite3
import sys
from pathlib import Path

import yaml


def main() -> None:
    from morphdrone.design import design_from_dict
    from morphdrone.scenarios import Scenario, load_scenario
    from morphdrone.solver import initial_state_infeasibility

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path, help="a validate or codesign run folder, or its store")
    args = ap.parse_args()
    store = args.run / "results.sqlite" if args.run.is_dir() else args.run
    if not store.is_file():
        raise SystemExit(f"{args.run}: no result store (results.sqlite) there")
    db = sqlite3.connect(f"file:{store}?mode=ro", uri=True)  # read only: never touch the run
    designs = dict(db.execute("select design_id, yaml from designs"))
    scenarios = {sid: (name, text) for sid, name, text in
                 db.execute("select scenario_id, name, yaml from scenarios")}  # fmt: skip
    rows = db.execute(
        "select design_id, scenario_id, success, solve_time, iterations from results where status "
        "not like 'not flown%' and not coalesce(json_extract(extra, '$.prechecked'), 0)"
    ).fetchall()  # fmt: skip
    loaded: dict[str, object] = {}
    counts: collections.Counter = collections.Counter()
    spent = [0.0, 0]
    wrong = []
    for design_id, scenario_id, success, solve_time, iterations in rows:
        if design_id not in loaded:
            loaded[design_id] = design_from_dict(yaml.safe_load(designs[design_id]))
        if scenario_id not in loaded:
            name, text = scenarios[scenario_id]
            loaded[scenario_id] = Scenario.from_yaml(text) if text else load_scenario(name)
        why = initial_state_infeasibility(loaded[design_id], loaded[scenario_id])
        name = getattr(loaded[design_id], "name", design_id)
        counts[(name, bool(why), bool(success))] += 1
        if why and success:
            wrong.append((name, scenarios[scenario_id][0]))
        elif why:
            spent[0] += solve_time or 0.0
            spent[1] += iterations or 0
    print("design | missions | flagged, failed | flagged, succeeded (wrong) | not flagged, failed")
    print("---|---|---|---|---")
    names = list(dict.fromkeys(k[0] for k in counts))
    for name in names if len(names) <= 20 else []:  # a co-design run: the totals only
        row = [counts[(name, f, s)] for f, s in ((True, False), (True, True), (False, False))]
        print(f"{name} | {sum(v for k, v in counts.items() if k[0] == name)} | "
              f"{row[0]} | {row[1]} | {row[2]}")  # fmt: skip
    total = [sum(v for k, v in counts.items() if k[1:] == fs)
             for fs in ((True, False), (True, True), (False, False))]  # fmt: skip
    print(f"all {len(names)} designs | {len(rows)} | {total[0]} | {total[1]} | {total[2]}")
    print(f"\nthe stored solves of the flagged failures: {spent[0]:.0f} s, {spent[1]} iterations "
          f"(of {sum(r[3] or 0.0 for r in rows):.0f} s in all)")  # fmt: skip
    for name, scenario in wrong:
        print(f"wrong claim: {name} on {scenario}", file=sys.stderr)
    sys.exit(1 if wrong else 0)


if __name__ == "__main__":
    main()
