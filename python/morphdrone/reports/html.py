"""`morphdrone report RUN_DIR`: one self-contained HTML page of a run folder.

Everything is inside the file: figures as base64 PNG, tables as HTML, and the interactive 3D view
with the plotly.js bundle inlined (about 4.5 MB), so the page opens offline and can be mailed.

A run folder is either
- a `validate` folder (results.sqlite): per-design table, Fig. 9 box plots, success by scenario
  parameter, solver statuses, and one mission (`mission`/`design`, default: the first successful
  result that has a trajectory file) with its plots and the 3D view; or
- a `fly` folder (trajectory.npz, design.yaml, scenario.yaml): the mission's summary, plots and 3D.

The page records script errors in `<html data-errors="N">` and sets `data-view3d="ready"` once
the 3D view has drawn (`"no-webgl"` when the browser has no WebGL): the tests read these back
from headless Chromium.
"""

from __future__ import annotations

import base64
import html
import json
import math
import tempfile
from collections import Counter, defaultdict
from collections.abc import Sequence
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from .. import __version__

REPORT_NAME = "report.html"

_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th { background: #f0f0f0; } td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; } .grid { display: flex; flex-wrap: wrap; gap: 8px; }
.grid img { max-width: 590px; } .note { color: #666; font-size: 0.85em; }
#view3d { width: 100%; height: 640px; border: 1px solid #ddd; }
code { background: #f5f5f5; padding: 0 3px; }
"""

# First script of the page: count every uncaught error or rejected promise, before plotly runs.
_ERROR_HOOK = """
window.__reportErrors = [];
function __reportError(msg) {
  window.__reportErrors.push(String(msg));
  document.documentElement.setAttribute('data-errors', String(window.__reportErrors.length));
}
window.addEventListener('error', function (e) { __reportError(e.message); });
window.addEventListener('unhandledrejection', function (e) { __reportError(e.reason); });
document.documentElement.setAttribute('data-errors', '0');
"""

_DRAW_3D = """
(function () {
  var root = document.documentElement;
  var gd = document.getElementById('view3d');
  var fig = JSON.parse(document.getElementById('view3d-data').textContent);
  var gl = document.createElement('canvas');
  if (!(gl.getContext('webgl') || gl.getContext('experimental-webgl'))) {
    gd.innerHTML = '<p class="note">This browser has no WebGL: the 3D view cannot be drawn.</p>';
    root.setAttribute('data-view3d', 'no-webgl');
    return;
  }
  Plotly.newPlot(gd, fig.data, fig.layout, {responsive: true, displaylogo: false})
    .then(function () {
      var ok = gd.querySelector('canvas') !== null;
      root.setAttribute('data-view3d', ok ? 'ready' : 'no-canvas');
    })
    .catch(function (err) { __reportError(err); root.setAttribute('data-view3d', 'error'); });
})();
"""


# -- small HTML helpers --------------------------------------------------------------------------


def _esc(x: Any) -> str:
    return html.escape(str(x))


def _fmt(x: Any, spec: str = ".3f") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "&ndash;"
    if isinstance(x, float):
        return format(x, spec)
    return _esc(x)


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    head = "".join(f"<th>{_esc(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _img(path: Path, alt: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{_esc(alt)}" title="{_esc(alt)}" src="data:image/png;base64,{data}">'


def _json_script(obj_json: str, element_id: str) -> str:
    # "</" inside a <script> would end it early: escape it (JSON allows "<\\/").
    safe = obj_json.replace("</", "<\\/")
    return f'<script type="application/json" id="{element_id}">{safe}</script>'


def _plotly_bundle() -> str:
    try:
        from plotly.offline import get_plotlyjs
    except ImportError:
        raise ImportError("the report's 3D view needs plotly: pip install plotly") from None
    return get_plotlyjs()


# -- sections ------------------------------------------------------------------------------------


def _mission_section(traj: Any, scenario: Any, design: Any, label: str) -> tuple[str, str]:
    """(HTML of the mission's summary and plots, JSON of its 3D figure)."""
    from .plots import MISSION_PLOTS, write_mission_plots
    from .view3d import figure_3d

    summary = traj.summary()
    rows = [[_esc(k), _fmt(v, ".4g") if isinstance(v, float) else _esc(v)]
            for k, v in summary.items()]  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="morphdrone-report-") as tmp:
        paths = write_mission_plots(traj, scenario, design, tmp)
        imgs = "".join(_img(paths[name], name) for name in MISSION_PLOTS)
    fig = figure_3d(traj, scenario, design)
    body = (
        f"<h2 id='mission'>Mission: {_esc(label)}</h2>"
        + _table(["quantity", "value"], rows)
        + "<h3>3D view</h3><p class='note'>Drag to rotate, scroll to zoom. Path coloured by "
        "speed; the drone is drawn 3 times its size every 10 knots; obstacles red, checkpoint "
        "boxes green (at least 0.5 m wide so they show).</p><div id='view3d'></div>"
        + f"<h3>Figures</h3><div class='grid'>{imgs}</div>"
    )
    return body, fig.to_json()


def _param_table(results: list[dict[str, Any]], names: dict[str, str]) -> str:
    """Success rate per design against each parameter of the validation family."""
    from ..scenarios import parse_name

    counts: dict[tuple[str, str, float], list[int]] = defaultdict(lambda: [0, 0])
    for r in results:
        try:
            family, params = parse_name(r.get("scenario_name") or "")
        except ValueError:
            continue
        if family != "validation":
            continue
        for key, val in params.items():
            c = counts[(r["design_id"], key, val)]
            c[0] += bool(r["success"])
            c[1] += 1
    if not counts:
        return ""
    out = ["<h2>Success rate by scenario parameter</h2>"]
    designs = list(dict.fromkeys(r["design_id"] for r in results))
    for key in ("d", "gamma", "r", "v", "pitch"):
        vals = sorted({k[2] for k in counts if k[1] == key})
        rows = []
        for did in designs:
            cells = []
            for val in vals:
                ok, n = counts.get((did, key, val), [0, 0])
                cells.append(f"{ok}/{n} ({ok / n:.0%})" if n else "&ndash;")
            rows.append([_esc(names.get(did, did)), *cells])
        out.append(_table([key, *(f"{v:g}" for v in vals)], rows))
    return "".join(out)


def _status_table(results: list[dict[str, Any]], names: dict[str, str]) -> str:
    per: dict[str, Counter] = defaultdict(Counter)
    for r in results:
        per[r["design_id"]][str(r["status"])[:80]] += 1
    rows = [[_esc(names.get(d, d)), _esc(s), n] for d, c in per.items()
            for s, n in c.most_common()]  # fmt: skip
    return "<h2>Solver statuses</h2>" + _table(["design", "status", "count"], rows)


def _design_from_yaml_text(text: str, run: Path | None = None) -> Any:
    import yaml

    from ..design import design_from_dict

    # Relative model paths (a compare run's fitted paper tables) are relative to the run folder.
    return design_from_dict(yaml.safe_load(text), source_dir=run)


def _pick_mission(results: list[dict[str, Any]], names: dict[str, str], mission: str | None,
                  design: str | None) -> dict[str, Any] | None:  # fmt: skip
    def matches(r: dict[str, Any]) -> bool:
        if mission and r.get("scenario_name") != mission and r["scenario_id"] != mission:
            return False
        if design and design not in (r["design_id"], names.get(r["design_id"])):
            return False
        return bool(r.get("trajectory_path"))

    candidates = [r for r in results if matches(r)]
    if (mission or design) and not candidates:
        raise ValueError(
            f"report: no stored trajectory for mission {mission or '(any)'} and design "
            f"{design or '(any)'} in this run folder"
        )
    ok = [r for r in candidates if r["success"]]
    return (ok or candidates or [None])[0]


def _compare_section(store: Any, meta: dict[str, Any]) -> str:
    """The designs against the baseline, mission by mission (a `morphdrone compare` folder)."""
    from .. import compare as c

    rows = c.pair_rows(store, meta)
    published = meta.get("published") and any(r.published_energy_change is not None
                                               for r in rows)  # fmt: skip

    def pct(x: float | None) -> str:
        return _fmt(None if x is None else x * 100, "+.1f") + (
            "%" if x is not None and math.isfinite(x) else ""
        )

    def change(r: Any, key: str) -> str:
        return (f"{pct(getattr(r, f'{key}_change_median'))} ({pct(getattr(r, f'{key}_change_q25'))}"
                f" .. {pct(getattr(r, f'{key}_change_q75'))})")  # fmt: skip

    header = [
        "design",
        "solved",
        "baseline solved",
        "paired",
        "energy change, median (quartiles)",
        "less energy in",
        "time change, median (quartiles)",
        "less time in",
    ]
    if published:
        header += ["paper: energy", "paper: time"]
    table_rows = []
    for r in rows:
        cells = [_esc(r.design), f"{r.solved}/{r.missions}", f"{r.baseline_solved}/{r.missions}",
                 r.paired, change(r, "energy"), _fmt(r.energy_less_share, ".0%"),
                 change(r, "time"), _fmt(r.time_less_share, ".0%")]  # fmt: skip
        if published:
            cells += [_fmt(r.published_energy_change, "+.0f") + "%",
                      _fmt(r.published_time_change, "+.0f") + "%"]  # fmt: skip
        table_rows.append(cells)
    aero = ", ".join(f"{_esc(d['name'])}: {_esc(d['aerodynamics']['source'])}"
                     for d in meta["designs"])  # fmt: skip
    note = (f"Each design against {_esc(meta['baseline']['name'])} on the missions both solved "
            f"(changes: design / baseline - 1). Aerodynamics: {aero}.")  # fmt: skip
    if published:
        note += (
            " Paper: medians of the published runs over its 972 missions; its text: "
            f"{_esc(c.PAPER_TEXT)}."
        )
    out = [
        f"<h2 id='compare'>Against the baseline</h2><p class='note'>{note}</p>",
        _table(header, table_rows),
    ]
    if rows:
        with tempfile.TemporaryDirectory(prefix="morphdrone-report-") as tmp:
            fig = c.write_figure(rows, Path(tmp) / c.FIGURE_NAME)
            out.append(
                "<h3>Energy and time over d, each design beside the baseline (paper "
                "Fig. 9)</h3>" + _img(fig, "compare_boxes")
            )
    return "".join(out)


def _validate_report(run: Path, mission: str | None, design: str | None) -> tuple[str, str, str]:
    from .. import validate as v
    from ..scenarios import Scenario, load_scenario
    from ..solver import Trajectory
    from ..store import ResultStore

    store = ResultStore(run / v.STORE_NAME)
    meta = store.get_meta("validate") or {}
    ohash = meta.get("options_hash")
    results = [r for r in store.results() if ohash is None or r["options_hash"] == ohash]
    rows = v.summarize(store, ohash)
    names = {r.design_id: r.name for r in rows}
    parts = [
        "<h2>Summary per design</h2><p class='note'>Statistics over the successful solves; "
        "d is the scenario's length (paper Fig. 8).</p>",
        _table(
            ["design", "id", "ok / n", "success", "E/d mean [J/m]", "E/d median [J/m]",
             "t/d mean [s/m]", "t/d median [s/m]", "solve time median [s]"],
            [[_esc(r.name), f"<code>{_esc(r.design_id)}</code>", f"{r.succeeded}/{r.tasks}",
              _fmt(r.success_rate, ".1%"), _fmt(s["energy_per_d_mean"]),
              _fmt(s["energy_per_d_median"]), _fmt(s["time_per_d_mean"], ".4f"),
              _fmt(s["time_per_d_median"], ".4f"), _fmt(s["solve_time_median"], ".2f")]
             for r in rows for s in [r.stats()]],
        ),
    ]  # fmt: skip
    if rows:
        with tempfile.TemporaryDirectory(prefix="morphdrone-report-") as tmp:
            boxes = v.write_boxes(rows, Path(tmp) / v.BOXES_NAME)
            parts.append("<h2>Energy and time over d (paper Fig. 9)</h2>" + _img(boxes, "boxes"))
    compare_meta = store.get_meta("compare")
    if compare_meta:
        parts.append(_compare_section(store, compare_meta))
    parts.append(_param_table(results, names))
    parts.append(_status_table(results, names))
    fig_json = ""
    chosen = _pick_mission(results, names, mission, design)
    if chosen is not None:
        traj = Trajectory.load(run / chosen["trajectory_path"])
        sid = chosen["scenario_id"]
        text = store.scenario_yaml(sid)
        scenario = Scenario.from_yaml(text) if text else load_scenario(chosen["scenario_name"])
        drone = _design_from_yaml_text(store.design_yaml(chosen["design_id"]) or "", run)
        label = f"{drone.name} in {scenario.name}" + ("" if chosen["success"] else " (FAILED)")
        body, fig_json = _mission_section(traj, scenario, drone, label)
        parts.append(body)
    else:
        parts.append("<h2>Mission</h2><p>No trajectory file in this run folder.</p>")
    n_designs = len(rows)
    head = (f"{len(results)} results, {n_designs} design(s), {meta.get('scenarios', '?')} "
            f"scenarios; solve options {_esc(json.dumps(meta.get('options', {})))}")  # fmt: skip
    return head, "".join(parts), fig_json


def _fly_report(run: Path) -> tuple[str, str, str]:
    from ..design import design_from_yaml
    from ..scenarios import load_scenario
    from ..solver import Trajectory

    for name in ("trajectory.npz", "design.yaml", "scenario.yaml"):
        if not (run / name).is_file():
            raise ValueError(f"report: {run} has no {name} (rerun `morphdrone fly` into it)")
    traj = Trajectory.load(run / "trajectory.npz")
    design = design_from_yaml(run / "design.yaml")
    scenario = load_scenario(str(run / "scenario.yaml"))
    label = f"{design.name} in {scenario.name}" + ("" if traj.success else " (FAILED)")
    body, fig_json = _mission_section(traj, scenario, design, label)
    return f"one mission: {_esc(label)}", body, fig_json


def write_report(run_dir: str | Path, out: str | Path | None = None, mission: str | None = None,
                 design: str | None = None) -> Path:  # fmt: skip
    """Write the report of a `validate` or `fly` run folder; returns the HTML file's path."""
    from .. import validate as v

    run = Path(run_dir)
    if not run.is_dir():
        raise ValueError(f"report: run folder {run_dir} does not exist")
    if (run / v.STORE_NAME).is_file():
        kind = "validation"
        head, body, fig_json = _validate_report(run, mission, design)
    elif (run / "trajectory.npz").is_file():
        if mission or design:
            raise ValueError("report: --mission/--design select within a validate folder only")
        kind = "mission"
        head, body, fig_json = _fly_report(run)
    else:
        raise ValueError(
            f"report: {run_dir} is not a run folder (no {v.STORE_NAME} from `morphdrone validate`, "
            "no trajectory.npz from `morphdrone fly`)"
        )
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    scripts = f"<script>{_plotly_bundle()}</script>" if fig_json else ""
    if fig_json:
        scripts += _json_script(fig_json, "view3d-data") + f"<script>{_DRAW_3D}</script>"
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>morphdrone {kind} report: {_esc(run.resolve().name)}</title>
<script>{_ERROR_HOOK}</script>
<style>{_CSS}</style></head>
<body>
<h1>morphdrone {kind} report</h1>
<p class="note">Run folder <code>{_esc(run.resolve())}</code>; {head}.
Generated {stamp} by morphdrone {_esc(__version__)}.</p>
{body}
{scripts}
</body></html>
"""
    path = Path(out) if out else run / REPORT_NAME
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page, encoding="utf-8")
    return path
