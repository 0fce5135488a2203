"""Designs mission by mission: how much less energy and time one needs than another on the
validation missions both solved (the paper's comparison of co-designed drones with bix3).

    python -m morphdrone.reports.paired RUN_A RUN_B        # one design per run: A against B
    python -m morphdrone.reports.paired RUN --baseline bix3  # every design of RUN against bix3
    python -m morphdrone.reports.paired RUN_A RUN_B ... --baseline bix3

Runs are folders (or stores) of `validate` or `compare`; designs are named as they were named
there, and missions are matched by scenario name. Prints, for each design against the baseline,
the median and quartiles of E / E_baseline - 1 and t / t_baseline - 1 and how often it needs
less. Designs flown with other solver options or other aerodynamics (the paper's tables against
morphdrone's models) are never paired: that is an error naming the difference.
`morphdrone compare` runs the sweep and this comparison in one command.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..store import ResultStore


@dataclass(frozen=True)
class PairedComparison:
    design_a: str
    design_b: str
    missions: int  # solved by both
    only_a: int  # solved by A only
    only_b: int
    energy_ratio: np.ndarray  # E_A / E_B - 1 per common mission
    time_ratio: np.ndarray
    common: tuple[str, ...] = ()  # the missions both solved, in the order of the ratios
    values_a: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (E, t) per mission
    values_b: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def stats(self) -> dict[str, float]:
        """Quartiles of the changes (fractions: -0.5 is half) and the share of the missions
        where A needs less."""
        out = {}
        for key, v in (("energy", self.energy_ratio), ("time", self.time_ratio)):
            q25, q50, q75 = np.percentile(v, [25, 50, 75]) if v.size else (np.nan,) * 3
            out.update(
                {
                    f"{key}_change_q25": float(q25),
                    f"{key}_change_median": float(q50),
                    f"{key}_change_q75": float(q75),
                    f"{key}_less_share": float(np.mean(v < 0)) if v.size else np.nan,
                }
            )
        return out  # fmt: skip

    def text(self) -> str:
        def q(v: np.ndarray) -> str:
            p25, p50, p75 = np.percentile(v, [25, 50, 75]) * 100
            return f"median {p50:+.1f}% (quartiles {p25:+.1f}% .. {p75:+.1f}%)"

        return (
            f"{self.design_a} against {self.design_b} on the {self.missions} missions both solved "
            f"({self.only_a} solved by {self.design_a} only, {self.only_b} by "
            f"{self.design_b} only):\n"
            f"  energy {q(self.energy_ratio)}; less in "
            f"{np.mean(self.energy_ratio < 0) * 100:.0f}% of the missions\n"
            f"  time   {q(self.time_ratio)}; less in {np.mean(self.time_ratio < 0) * 100:.0f}%"
        )


Solved = dict[str, tuple[float, float]]  # scenario name -> (energy, mission time)


def _design_names(rows: list[dict]) -> dict[str, str]:
    """design id -> the name `validate` or `compare` stored with its results."""
    names: dict[str, str] = {}
    for r in rows:
        name = r.get("extra", {}).get("design_name")
        if name:
            names[r["design_id"]] = name
    return names


def solved_by_design(store: ResultStore) -> dict[str, Solved]:
    """Per design of the store (by the name `validate` gave it, else its id): the energy and
    mission time of each mission it solved."""
    out: dict[str, Solved] = {}
    rows = store.results()
    names = _design_names(rows)
    option_sets: dict[str, set[str]] = {}
    for r in rows:
        name = names.get(r["design_id"], r["design_id"])
        option_sets.setdefault(name, set()).add(r["options_hash"])
        solved = out.setdefault(name, {})
        if r["success"]:
            solved[r["scenario_name"]] = (r["energy"], r["mission_time"])
    for name, hashes in option_sets.items():
        if len(hashes) > 1:  # the same mission twice: which one to compare would be a guess
            raise ValueError(f"{store.path}: design {name!r} was flown with {len(hashes)} solver "
                             "option sets; compare runs made with one")  # fmt: skip
    return out


Settings = dict[str, Any]  # options_hash, options (when the store knows them), aerodynamics


def design_settings(store: ResultStore) -> dict[str, Settings]:
    """Per design of the store (named as in solved_by_design): the options hash its results
    were stored under, those options when the store's metadata records them, and which
    aerodynamics it flew with (morphdrone.paper_aero.aero_source of its stored YAML, or what a
    `compare` run recorded)."""
    from ..paper_aero import aero_source

    known = {}
    recorded: dict[str, str] = {}
    for key in ("validate", "compare"):
        meta = store.get_meta(key) or {}
        if meta.get("options_hash"):
            known[meta["options_hash"]] = meta.get("options")
        for d in meta.get("designs", []):
            if d.get("aerodynamics"):
                recorded[d["id"]] = d["aerodynamics"]["source"]
    out: dict[str, Settings] = {}
    rows = store.results()
    names = _design_names(rows)
    for r in rows:
        did = r["design_id"]
        h = r["options_hash"]
        aero = recorded.get(did) or aero_source(store.design_yaml(did))
        out.setdefault(names.get(did, did), {"options_hash": h, "options": known.get(h),
                                             "aerodynamics": aero})  # fmt: skip
    return out


def settings_differences(a: Settings, b: Settings) -> list[str]:
    """What differs between the settings two designs were flown with (empty: comparable)."""
    out = []
    if a["aerodynamics"] != b["aerodynamics"]:
        out.append(f"aerodynamics: {a['aerodynamics']} against {b['aerodynamics']}")
    if a["options_hash"] != b["options_hash"]:
        named = _option_differences(a.get("options"), b.get("options"))
        out.extend(
            named
            or [
                f"solver options (hash {a['options_hash']} against "
                f"{b['options_hash']}; the store records only its last run's)"
            ]
        )
    return out


def _option_differences(oa: Any, ob: Any) -> list[str]:
    if not (isinstance(oa, dict) and isinstance(ob, dict)):
        return []
    fa, fb = _flat(oa), _flat(ob)
    keys = sorted(k for k in set(fa) | set(fb) if fa.get(k) != fb.get(k))
    return [f"{k}: {fa.get(k, '(unset)')} against {fb.get(k, '(unset)')}" for k in keys]


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def check_comparable(name_a: str, a: Settings, name_b: str, b: Settings) -> None:
    diff = settings_differences(a, b)
    if diff:
        raise ValueError(f"{name_a} and {name_b} were flown with different settings, so they are "
                         f"not paired: {'; '.join(diff)}")  # fmt: skip


def _pick(store: ResultStore, design: str | None) -> tuple[str, Solved]:
    designs = solved_by_design(store)
    if design is None:
        if len(designs) != 1:
            raise ValueError(f"{store.path}: holds {len(designs)} designs ({', '.join(designs)}); "
                             "name the one to compare")  # fmt: skip
        (design,) = designs
    if design not in designs:
        raise ValueError(f"{store.path}: no design {design!r}; it holds {', '.join(designs)}")
    return design, designs[design]


def compare_solved(name_a: str, a: Solved, name_b: str, b: Solved,
                   empty_ok: bool = False) -> PairedComparison:  # fmt: skip
    """A against B on the missions both solved (none: an error unless `empty_ok`)."""
    common = sorted(set(a) & set(b))
    if not common and not empty_ok:
        raise ValueError(f"no mission was solved by both {name_a} and {name_b}")
    va = np.array([a[k] for k in common], dtype=float).reshape(-1, 2)
    vb = np.array([b[k] for k in common], dtype=float).reshape(-1, 2)
    ratio = va / vb - 1.0
    return PairedComparison(name_a, name_b, len(common), len(set(a) - set(b)),
                            len(set(b) - set(a)), ratio[:, 0], ratio[:, 1], tuple(common), va,
                            vb)  # fmt: skip


def compare(store_a: ResultStore, store_b: ResultStore, design_a: str | None = None,
            design_b: str | None = None) -> PairedComparison:  # fmt: skip
    """Design A of store A against design B of store B (each may be left out when its store
    holds one design)."""
    name_a, a = _pick(store_a, design_a)
    name_b, b = _pick(store_b, design_b)
    check_comparable(name_a, design_settings(store_a)[name_a], name_b,
                     design_settings(store_b)[name_b])  # fmt: skip
    return compare_solved(name_a, a, name_b, b)


def against_baseline(stores: list[ResultStore], baseline: str) -> list[PairedComparison]:
    """Every design of the stores against `baseline`, in the order they appear."""
    pooled: dict[str, Solved] = {}
    settings: dict[str, Settings] = {}
    for store in stores:
        for name, solved in solved_by_design(store).items():
            if name in pooled:
                raise ValueError(f"design {name!r} is in more than one of the runs")
            pooled[name] = solved
        settings.update(design_settings(store))
    if baseline not in pooled:
        raise ValueError(f"no design {baseline!r} in the runs; they hold {', '.join(pooled)}")
    for name in pooled:
        if name != baseline:
            check_comparable(name, settings[name], baseline, settings[baseline])
    return [compare_solved(name, solved, baseline, pooled[baseline])
            for name, solved in pooled.items() if name != baseline]  # fmt: skip


def _store(path: str) -> ResultStore:
    from ..validate import STORE_NAME

    p = Path(path)
    if p.is_dir():
        p = p / STORE_NAME
    if not p.is_file():
        raise ValueError(f"{path}: no result store (a folder written by morphdrone validate)")
    return ResultStore(p)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", metavar="RUN",
                    help="validate run folders (or their results.sqlite)")  # fmt: skip
    ap.add_argument("--baseline", metavar="DESIGN",
                    help="compare every other design of the runs against this one (without it: "
                    "two runs of one design each, the first against the second)")  # fmt: skip
    args = ap.parse_args(argv)
    try:
        stores = [_store(r) for r in args.runs]
        if args.baseline is not None:
            results = against_baseline(stores, args.baseline)
        elif len(stores) == 2:
            results = [compare(*stores)]
        else:
            raise ValueError("give two runs of one design each, or --baseline DESIGN")
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print("\n".join(c.text() for c in results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
