"""Static HTML report of a run: the summary table and one page per episode.

Each episode page shows, for every agent that ran it, the instruction, its metrics, the top-down
map (rooms, furniture, doors, reference path, the agent's path and the candidates it was offered,
and an LLM agent's cognitive map), the panorama strip of every step with the candidates marked
(re-rendered by replaying the recorded actions, so a run made without images still gets them)
and, when the agent wrote one, its trace (prompts, answers, choices).

    python -m agents.report runs/compare            # a vlnce-compare or vlnce-eval folder
    python -m agents.report runs/compare --episodes 5 --resolution 96
"""

from __future__ import annotations

import argparse
import html
import json
import sys
from pathlib import Path

import numpy as np

from agents.runner import load_records, summarize_records
from agents.tables import (  # noqa: F401 (re-exported)
    CI_KEYS,
    COLUMNS,
    comparison_table,
    ok_records,
    paired_rows,
    seed_groups,
    seed_rows,
    table_html,
    table_markdown,
    with_intervals,
)
from vlnce_gym.sensors.topdown import place_label

MAP_SCALE = 60  # pixels per metre of the report's maps
CSS = """body{font-family:sans-serif;margin:1.5em;max-width:1400px;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}
th{background:#eee}td:first-child,th:first-child{text-align:left}.agent{border-top:2px solid #888;margin-top:1.5em}
img{max-width:100%;image-rendering:auto}figure{display:inline-block;margin:4px 12px 4px 0}.strip{display:block;margin:2px 0 8px}
.ok{color:#070}.bad{color:#a00}.note{color:#666}pre{white-space:pre-wrap;background:#f6f6f6;padding:6px;font-size:85%}
.instr{font-size:110%;background:#f3f7ff;padding:8px;border-left:4px solid #36c}
.row{display:flex;gap:14px;align-items:flex-start}.mapcol{flex:0 0 44%}.steps{flex:1;min-width:0}
.steps div{font-size:85%;color:#444}
table.trace td,table.trace th,.agent table td,.agent table th{text-align:left;vertical-align:top;font-size:90%}table.trace pre{margin:0}"""


def _page(title: str, body: str) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{CSS}</style></head><body>{body}</body></html>\n")


def find_runs(folder: Path) -> dict[str, Path]:
    """Agent name -> run folder (one with run.json + episodes.jsonl): the folder or its children."""
    folder = Path(folder)
    if (folder / "episodes.jsonl").exists():
        return {_agent_name(folder): folder}
    runs = {_agent_name(d): d for d in sorted(folder.iterdir()) if (d / "episodes.jsonl").exists()}
    order = []
    if (folder / "summary.json").exists():  # vlnce-compare's --agents order
        try:
            order = [a["agent"] for a in json.loads((folder / "summary.json").read_text()).get("agents", [])]
        except (json.JSONDecodeError, AttributeError, KeyError, TypeError):
            order = []
    runs = dict(sorted(runs.items(), key=lambda kv: (order.index(kv[0]) if kv[0] in order else len(order), kv[0])))
    if not runs:
        raise ValueError(f"{folder} holds no episodes.jsonl (nor do its sub-folders); point the "
                         "report at a vlnce-eval or vlnce-compare --out folder.")
    return runs


def _agent_name(run: Path) -> str:
    meta = run / "run.json"
    if not meta.exists():
        return run.name
    data = json.loads(meta.read_text())
    return data.get("name") or data.get("agent", run.name)


def _save(img: np.ndarray, path: Path, quality: int = 85) -> None:
    from PIL import Image

    Image.fromarray(img).save(path, quality=quality, optimize=True)


class _Replayer:
    """Re-renders an episode's panoramas by replaying its actions in one shared env."""

    def __init__(self, env_kwargs: dict, resolution: int) -> None:
        import gymnasium as gym

        kw = {k: v for k, v in env_kwargs.items() if k not in ("render", "sensor")}
        sensor = dict(env_kwargs.get("sensor", {}), width=resolution, height=resolution)
        self.env = gym.make("VLNCE-Waypoint-v0", render=True, sensor=sensor, **kw)

    def strips(self, record: dict) -> tuple[list[np.ndarray], bool]:
        """One strip per step (with the action taken marked); whether the replay matched."""
        from vlnce_gym.recording import panorama_strip

        obs, info = self.env.reset(options={"episode_index": record["episode_index"]})
        out, poses = [], [info["agent_pose"]]
        for action in record.get("actions", []):
            out.append(panorama_strip(obs["rgb"], obs["candidates"], chosen=action))
            obs, _, term, trunc, info = self.env.step(action)
            poses.append(info["agent_pose"])
            if term or trunc:
                break
        want = np.asarray(record.get("poses", poses))[:, :2]
        got = np.asarray(poses)[:, :2]
        return out, want.shape == got.shape and bool(np.allclose(want, got, atol=1e-2))


def _trace_html(trace: dict | None) -> str:
    if not trace:
        return ""
    parts = ["<h4>Agent trace</h4>"]
    steps = trace.get("steps") or []
    if steps:
        parts.append("<table class='trace'><tr><th>step</th><th>sub-instruction</th><th>choice</th>"
                     "<th>answer</th><th>prompt</th></tr>")
        for s in steps:
            shown = ("step", "sub_instruction", "prompt", "answer", "choice")
            extra = {k: v for k, v in s.items() if k not in shown}
            choice = s.get("choice", s.get("action", ""))
            prompt = html.escape(str(s.get("prompt", "")))
            more = (f"<details><summary>more ({html.escape(', '.join(extra))})</summary><pre>"
                    f"{html.escape(json.dumps(extra, default=str))}</pre></details>") if extra else ""
            parts.append(f"<tr><td>{s.get('step', '')}</td><td>{html.escape(str(s.get('sub_instruction', '')))}</td>"
                         f"<td>{html.escape(str(choice))}</td>"
                         f"<td><pre>{html.escape(str(s.get('answer', '')))}</pre></td>"
                         f"<td><details><summary>prompt</summary><pre>{prompt}</pre></details>{more}</td></tr>")
        parts.append("</table>")
    cmap = trace.get("cognitive_map") or {}
    if cmap.get("places"):
        parts.append("<h4>Cognitive map</h4><table><tr><th>place</th><th>step</th><th>room</th><th>objects</th></tr>")
        for p in cmap["places"]:
            parts.append(f"<tr><td>{html.escape(place_label(p.get('id')))}</td><td>{p.get('step', '')}</td>"
                         f"<td>{html.escape(str(p.get('room', '')))}</td>"
                         f"<td>{html.escape(', '.join(map(str, p.get('objects', []))))}</td></tr>")
        parts.append("</table>")
        edges = ", ".join(f"{place_label(e.get('u'))}-{place_label(e.get('v'))} ({e.get('direction', '')}, {e.get('distance', '')})"
                          for e in cmap.get("edges", []))
        if edges:
            parts.append(f"<p>edges: {html.escape(edges)}</p>")
    rest = {k: v for k, v in trace.items() if k not in ("steps", "cognitive_map", "episode_id")}
    if rest:
        parts.append(f"<details><summary>other trace fields</summary><pre>"
                     f"{html.escape(json.dumps(rest, indent=1, default=str))}</pre></details>")
    return "".join(parts)


def _agent_section(agent: str, run: Path, record: dict, index: int, img: Path, source, replay) -> str:
    from vlnce_gym.sensors.topdown import draw_topdown

    slug = agent.replace(":", "_").replace("/", "_")
    if "error" in record:
        return (f"<div class='agent'><h3>{html.escape(agent)}</h3><p class='bad'>failed: "
                f"{html.escape(record['error'])}</p><pre>{html.escape(record.get('traceback', ''))}</pre></div>")
    trace = None
    if record.get("trace") and (run / record["trace"]).exists():
        trace = json.loads((run / record["trace"]).read_text())
    episode = source[index]
    poses = np.asarray(record.get("poses") or [[*p, 0.0] for p in record["path"]], dtype=float)
    house = source.plan_of(episode)
    if house is None:  # a mesh scene has no room plan to draw
        map_html = (f"<p class='note'>no top-down map: {html.escape(str(episode.scene_id))} is a mesh "
                    "scene (no room plan)</p>")
    else:
        top = draw_topdown(house, episode, np.asarray(record["path"]), poses[-1], None,
                           step_poses=poses, offered=record.get("offered"), actions=record.get("actions"),
                           cognitive_map=(trace or {}).get("cognitive_map"), object_labels=True,
                           legend=True, scale=MAP_SCALE)
        map_name = f"{index:05d}_{slug}_map.png"
        _save(top, img / map_name)
        map_html = f"<img class='map' src='img/{map_name}' alt='map {html.escape(agent)}'>"
    metrics = " ".join(f"{h}={record[k]:.2f}" for k, h, _ in COLUMNS[:8] if k in record)
    ok = "ok" if record.get("sr") else "bad"
    out = [f"<div class='agent'><h3>{html.escape(agent)} <span class='{ok}'>"
           f"{'success' if record.get('sr') else 'failure'}</span></h3><p>{html.escape(metrics)}</p>",
           f"<div class='row'><div class='mapcol'>{map_html}</div><div class='steps'>"]
    if replay is not None:
        strips, matched = replay.strips(record)
        if not matched:
            out.append("<p class='bad'>note: the replay's path differs from the recorded one; "
                       "strips may not match the run.</p>")
        for t, strip in enumerate(strips):
            name = f"{index:05d}_{slug}_step{t:02d}.jpg"
            _save(strip, img / name)
            act = record["actions"][t]
            out.append(f"<div>step {t}: action {act} ({'STOP' if act == 0 else f'candidate {act}'})</div>"
                       f"<img class='strip' src='img/{name}' alt='step {t}'>")
    out.append("</div></div>")
    out.append(_trace_html(trace))
    out.append("</div>")
    return "".join(out)


def rooms_on_route(episode, house) -> int:
    """Rooms the episode's reference path passes through (1 = start and goal in one room)."""
    seq: list[int] = []
    for p in episode.reference_path:
        room = house.layout.room_at(float(p[0]), float(p[1]))
        if room is not None and (not seq or seq[-1] != room.room_id):
            seq.append(room.room_id)
    return max(1, len(seq))


def read_curve(path: str | Path) -> list[dict]:
    """Rows of a ``vlnce-train-cma`` log.csv (for :func:`agents.plots.learning_curve`)."""
    import csv

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"training log {path} does not exist; pass the log.csv that "
                                "vlnce-train-cma wrote in its --out folder.")
    with open(path) as f:
        return list(csv.DictReader(f))


def write_pictures(img: str | Path, summaries: list[dict], records: dict, source,
                   curves: dict[str, str | Path] | None = None, curve_episodes: int | None = None,
                   title: str = "") -> list[tuple[str, str]]:
    """The comparison PNGs in ``img``: SR/SPL bars, SR by route length and by rooms, learning curve.

    Args:
        img: Folder for the PNGs.
        summaries: Summaries with intervals (:func:`with_intervals`).
        records: Agent name -> its episode records.
        source: The :class:`~vlnce_gym.episodes.splits.EpisodeSource` the episodes came from.
        curves: Run label -> training log.csv of a learned agent (e.g. each CMA seed).
        curve_episodes: Validation episodes per learning-curve point (draws its 95% band).
        title: Suffix for the figure titles (split, episode count).

    Returns:
        (file name, caption) of every PNG written.
    """
    from agents import plots

    img = Path(img)
    ok = {a: list(ok_records(r).values()) for a, r in records.items()}
    indices = sorted({int(r["episode_index"]) for rows in ok.values() for r in rows})
    length, rooms = {}, {}
    for i in indices:
        ep = source[i]
        length[i] = plots.length_bin(ep.geodesic_distance)
        house = source.plan_of(ep)
        if house is not None:  # mesh scenes have no rooms to count
            rooms[i] = min(plots.MAX_ROOMS, rooms_on_route(ep, house)) - 1
    unplanned = len(indices) - len(rooms)
    out = [("sr_spl.png", "SR and SPL per agent, 95% bootstrap intervals"),
           ("sr_by_length.png", "SR by route length (geodesic start-goal distance)"),
           ("sr_by_rooms.png", "SR by rooms on the reference route"
            + (f" ({unplanned} mesh-scene episodes left out: no room plan)" if unplanned else ""))]
    plots.bar_sr_spl(summaries, img / out[0][0], f"SR and SPL, 95% intervals{title}")
    plots.sr_by_bin(ok, length, plots.length_labels(), img / out[1][0], "route length", f"SR by route length{title}")
    plots.sr_by_bin(ok, rooms, plots.rooms_labels(), img / out[2][0], "rooms on the route", f"SR by rooms on the route{title}")
    if curves:
        plots.learning_curve({k: read_curve(v) for k, v in curves.items()}, img / "learning_curve.png",
                             episodes=curve_episodes)
        out.append(("learning_curve.png", "learning curve: validation SR against training env steps"))
    return out


def build_report(folder: str | Path, out: str | Path | None = None, episodes: int | list[int] = 10,
                 resolution: int = 96, strips: bool = True, progress: bool = True,
                 pictures: bool = True, curves: dict[str, str | Path] | None = None,
                 curve_episodes: int | None = None) -> Path:
    """Write ``index.html`` and ``episode_NNNNN.html`` pages; returns the index path.

    Args:
        folder: A run folder (episodes.jsonl) or a folder of them (vlnce-compare --out).
        out: Report folder; default ``folder/report``.
        episodes: The first N episodes found in every run, or explicit indices.
        resolution: View size of the re-rendered panorama strips.
        strips: Re-render the panoramas (False: maps and tables only, no SAPIEN).
        progress: Show a progress bar.
        pictures: Draw the index's PNGs (needs matplotlib, the ``plots`` extra).
        curves: Run label -> a ``vlnce-train-cma`` log.csv, drawn as the learning curve.
        curve_episodes: Validation episodes per learning-curve point (draws a 95% band).
    """
    from tqdm import tqdm

    from vlnce_gym.episodes.splits import EpisodeSource

    runs = find_runs(Path(folder))
    records = {a: load_records(r / "episodes.jsonl") for a, r in runs.items()}
    meta = json.loads((next(iter(runs.values())) / "run.json").read_text()) \
        if (next(iter(runs.values())) / "run.json").exists() else {"split": "val_unseen", "env_kwargs": {}}
    env_kwargs = dict(meta.get("env_kwargs", {}))
    split = env_kwargs.pop("split", meta.get("split", "val_unseen"))
    common = sorted(set.intersection(*(set(r) for r in records.values())))
    chosen = common[:episodes] if isinstance(episodes, int) else [i for i in episodes if i in common]
    out = Path(out) if out else Path(folder) / "report"
    img = out / "img"
    img.mkdir(parents=True, exist_ok=True)
    source = EpisodeSource(split, env_kwargs.get("dataset_path"), env_kwargs.get("agent_radius", 0.18))
    replay = _Replayer(dict(env_kwargs, split=split), resolution) if strips and chosen else None
    summaries = [summarize_records(list(records[a].values()), a, split) for a in runs]
    for i in tqdm(chosen, desc="report", unit="ep", disable=not progress):
        instruction = next((r[i].get("instruction") for r in records.values() if r[i].get("instruction")),
                           None) or source[i].instruction_text
        body = [f"<p><a href='index.html'>&larr; summary</a></p><h1>Episode {i}</h1>",
                f"<p>{html.escape(str(source[i].scene_id))}, geodesic {source[i].geodesic_distance:.2f} m</p>",
                f"<p class='instr'>{html.escape(instruction)}</p>"]
        body += [_agent_section(a, runs[a], records[a][i], i, img, source, replay) for a in runs]
        (out / f"episode_{i:05d}.html").write_text(_page(f"Episode {i}", "".join(body)))
    rows = "".join(f"<tr><td><a href='episode_{i:05d}.html'>{i}</a></td>"
                   + "".join(f"<td>{_cell(records[a][i])}</td>" for a in runs) + "</tr>" for i in chosen)
    heads = "".join(f"<th>{html.escape(a)} SR / NE</th>" for a in runs)
    index = [f"<h1>Run report: {html.escape(', '.join(runs))}</h1><p>split {html.escape(split)}</p>",
             "<h2>Summary</h2>", comparison_table(summaries, records, "html")]
    if pictures:
        n = max((s.get("episodes", 0) for s in summaries), default=0)
        try:
            figs = write_pictures(img, with_intervals(summaries, records), records, source, curves,
                                  curve_episodes, f" ({split}, {n} episodes)")
        except ImportError as err:  # the plots extra is optional: the page says what is missing
            figs = []
            index.append(f"<p class='bad'>{html.escape(str(err))}</p>")
        index.append("<h2>Pictures</h2>" + "".join(
            f"<figure><img class='plot' src='img/{name}' alt='{html.escape(cap)}'>"
            f"<figcaption>{html.escape(cap)}</figcaption></figure>" for name, cap in figs))
    index += [f"<h2>Episodes</h2><table class='episodes'><tr><th>episode</th>{heads}</tr>{rows}</table>"]
    path = out / "index.html"
    path.write_text(_page("Run report", "".join(index)))
    return path


def write_markdown(folder: str | Path, path: str | Path, curves: dict[str, str | Path] | None = None,
                   curve_episodes: int | None = None, pictures: bool = True) -> Path:
    """The comparison of a run folder as Markdown (tables + PNGs in ``<path stem>_img/``), e.g. docs/results.md.

    Args:
        folder: A vlnce-compare or vlnce-eval folder.
        path: The Markdown file to write.
        curves: Run label -> training log.csv (the learning curve).
        curve_episodes: Validation episodes per learning-curve point.
        pictures: Draw the PNGs (needs matplotlib).
    """
    from vlnce_gym.episodes.splits import EpisodeSource

    runs = find_runs(Path(folder))
    records = {a: load_records(r / "episodes.jsonl") for a, r in runs.items()}
    meta_file = next(iter(runs.values())) / "run.json"
    meta = json.loads(meta_file.read_text()) if meta_file.exists() else {}
    env_kwargs = dict(meta.get("env_kwargs", {}))
    split = env_kwargs.pop("split", meta.get("split", "val_unseen"))
    summaries = [summarize_records(list(records[a].values()), a, split) for a in runs]
    n = max((s.get("episodes", 0) for s in summaries), default=0)
    path = Path(path)
    parts = [f"Split `{split}`, {n} episodes per agent.", comparison_table(summaries, records)]
    if pictures:
        img = path.parent / f"{path.stem}_img"
        source = EpisodeSource(split, env_kwargs.get("dataset_path"), env_kwargs.get("agent_radius", 0.18))
        for name, cap in write_pictures(img, with_intervals(summaries, records), records, source, curves,
                                        curve_episodes, f" ({split}, {n} episodes)"):
            parts.append(f"![{cap}]({img.name}/{name})")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n\n".join(parts) + "\n")
    return path


def _cell(record: dict) -> str:
    return "failed" if "error" in record else f"{record['sr']:.0f} / {record['ne']:.2f}"


def main(argv: list[str] | None = None) -> int:
    """CLI: build the report of a run folder."""
    p = argparse.ArgumentParser(prog="python -m agents.report", description=__doc__.splitlines()[0])
    p.add_argument("folder", help="a vlnce-eval or vlnce-compare --out folder")
    p.add_argument("--out", default=None, help="report folder (default FOLDER/report)")
    p.add_argument("--episodes", type=int, default=10, help="pages for the first N episodes")
    p.add_argument("--resolution", type=int, default=96, help="view size of the panorama strips")
    p.add_argument("--no-strips", action="store_true", help="maps and tables only (no rendering)")
    p.add_argument("--no-pictures", action="store_true", help="no PNG charts (no matplotlib needed)")
    p.add_argument("--curve", action="append", default=[], metavar="LABEL=LOG_CSV",
                   help="a vlnce-train-cma log.csv drawn as a learning curve (repeat for seeds)")
    p.add_argument("--curve-episodes", type=int, default=None,
                   help="validation episodes per learning-curve point (draws a 95%% band)")
    p.add_argument("--markdown", default=None, metavar="PATH",
                   help="also write the tables and charts as Markdown (e.g. docs/results.md)")
    args = p.parse_args(argv)
    curves = {}
    for item in args.curve:
        label, sep, csv_path = item.partition("=")
        if not sep or not label or not csv_path:
            print(f"report: --curve takes LABEL=path/to/log.csv, got {item!r}.", file=sys.stderr)
            return 2
        curves[label] = csv_path
    try:
        path = build_report(args.folder, args.out, args.episodes, args.resolution, not args.no_strips,
                            pictures=not args.no_pictures, curves=curves or None,
                            curve_episodes=args.curve_episodes)
        if args.markdown:
            print(f"wrote {write_markdown(args.folder, args.markdown, curves or None, args.curve_episodes, not args.no_pictures)}")
    except (ValueError, FileNotFoundError) as err:
        print(f"report: {err}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
