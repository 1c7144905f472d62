"""The HTML report (opened in headless Chromium) and the top-down map's overlays."""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from agents.base import AgentBase
from agents.report import build_report, comparison_table, table_markdown
from agents.runner import evaluate
from vlnce_gym.episodes.splits import EpisodeSource
from vlnce_gym.sensors.topdown import COGMAP, draw_topdown

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--virtual-time-budget=5000"]
CHECK = """<script>window.addEventListener('load', function () {
  var im = document.images, ok = 0;
  for (var i = 0; i < im.length; i++) if (im[i].complete && im[i].naturalWidth > 0) ok++;
  var t = document.querySelector('table.summary');
  var d = document.createElement('div'); d.id = 'check';
  d.textContent = ok + '/' + im.length + '/' + (t ? t.rows.length : 0) + '/' + (t ? t.offsetHeight : 0);
  document.body.appendChild(d);
});</script>"""


class TraceAgent(AgentBase):
    """Walks the first valid candidate twice, then stops; writes a Cog-GA-shaped trace."""

    def reset(self, obs, info) -> None:
        self.t = 0

    def act(self, obs) -> int:
        self.t += 1
        valid = np.flatnonzero(obs["action_mask"][1:])
        return 0 if self.t > 2 or len(valid) == 0 else int(valid[0]) + 1

    def episode_stats(self) -> dict:
        return {"llm_calls": self.t}

    def episode_trace(self) -> dict:
        places = [{"id": t, "step": t, "room": "hallway <&>", "objects": ["lamp"]} for t in range(self.t)]
        edges = [{"u": t, "v": t + 1, "distance": 1.5, "direction": "front"} for t in range(self.t - 1)]
        steps = [{"step": t, "sub_instruction": "walk <b>out</b>", "prompt": "Go (left)...",
                  "answer": '{"choice": 1}', "choice": 1, "score": 0.5} for t in range(self.t)]
        return {"steps": steps, "cognitive_map": {"places": places, "edges": edges}}


def _chromium_check(page: Path, tmp_path: Path) -> tuple[int, int, int, int, str]:
    probe = page.with_name("_probe_" + page.name)
    probe.write_text(page.read_text().replace("</body>", CHECK + "</body>"))
    dom = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom",
                          probe.as_uri()], capture_output=True, text=True, timeout=60).stdout
    m = re.search(r'id="check">(\d+)/(\d+)/(\d+)/(\d+)<', dom)
    assert m, f"the check script did not run; DOM starts: {dom[:300]!r}"
    return (*map(int, m.groups()), dom)


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    """Two agents (one with a trace) on two episodes, report with strips at 32 px."""
    root = tmp_path_factory.mktemp("cmp")
    for name in ("test_report:TraceAgent", "forward"):
        evaluate(name, root / name.replace(":", "_"), episodes=2, env_kwargs={"render": False},
                 progress=False)
    log = root / "log.csv"
    log.write_text("round,train_steps,env_steps,val_sr\n0,1000,1100,0.2\n1,2000,2300,0.3\n2,4000,4500,0.34\n")
    return build_report(root, root / "report", episodes=2, resolution=32, progress=False,
                        curves={"cma seed 0": log}, curve_episodes=50)


@pytest.mark.render
def test_report_renders_in_chromium(report, tmp_path) -> None:
    """Index and episode pages load in headless Chromium: the table lays out, every image decodes."""
    ok, total, rows, height, _ = _chromium_check(report, tmp_path)
    assert rows == 3 and height > 0  # header + 2 agents
    assert total == 4 and ok == total  # SR/SPL bars, SR by length, SR by rooms, learning curve
    page = report.parent / "episode_00001.html"
    ok, total, _, _, dom = _chromium_check(page, tmp_path)
    n_actions = sum(len(json.loads(line)["actions"]) for run in ("test_report_TraceAgent", "forward")
                    for line in (report.parents[1] / run / "episodes.jsonl").read_text().splitlines()[1:2])
    assert total == 2 + n_actions and ok == total  # a map per agent + a strip per step
    assert "Agent trace" in dom and "hallway &lt;&amp;&gt;" in dom and "walk &lt;b&gt;out&lt;/b&gt;" in dom
    assert "Cognitive map" in dom and dom.count("Agent trace") == 1  # forward has none
    # the probe itself can fail: a missing image is not counted as rendered
    broken = page.with_name("broken.html")
    broken.write_text(page.read_text().replace("</body>", "<img src='img/nope.png'></body>"))
    ok2, total2, *_ = _chromium_check(broken, tmp_path)
    assert total2 == total + 1 and ok2 == total


def test_report_table_and_links(report) -> None:
    """The summary lists both agents; LLM calls/step only where the agent counted them."""
    html = report.read_text()
    assert "episode_00000.html" in html and "episode_00001.html" in html
    md = table_markdown([{"agent": "a", "episodes": 2, "failed": 0, "sr": 0.5, "llm_calls_per_step": 1.0},
                         {"agent": "b", "episodes": 2, "failed": 1, "sr": 0.0}])
    assert "LLM calls/step" in md and "| a | 2 | 0 |" in md and [c.strip() for c in md.splitlines()[-1].split("|")].count("-") == 10  # every column but SR (and episodes, failed)


def test_topdown_overlays() -> None:
    """The cognitive map is drawn at the recorded per-step positions; the old call still works."""
    src = EpisodeSource("val_unseen")
    ep = src[0]
    house = src.house_of(ep)
    start = np.array([*ep.start_position[:2], ep.start_yaw])
    poses = [start, start + [1.0, 0, 0]]
    plain = draw_topdown(house, ep, np.array([start[:2]]), start)
    cmap = {"places": [{"id": 0, "step": 0, "room": "x"}, {"id": 1, "step": 1}],
            "edges": [{"u": 0, "v": 1}]}
    full = draw_topdown(house, ep, np.array([start[:2]]), start, step_poses=poses,
                        offered=[[[start[0] + 1, start[1]], None]], actions=[1], cognitive_map=cmap,
                        legend=True, object_labels=True)
    purple = lambda im: np.all(im == COGMAP, axis=-1)  # noqa: E731
    assert not purple(plain).any() and purple(full).sum() > 30
    assert full.shape[0] > plain.shape[0] and full.shape[1] == plain.shape[1]  # legend row


def _fake_records(p: float, n: int, seed: int) -> list[dict]:
    rng = np.random.default_rng(seed)
    return [{"episode_index": i, "sr": float(rng.random() < p), "spl": float(rng.random())} for i in range(n)]


def _summaries(records: dict) -> list[dict]:
    out = []
    for a, rows in records.items():
        ok = [x for x in rows if "error" not in x]
        out.append({"agent": a, "episodes": len(ok), "failed": len(rows) - len(ok),
                    "sr": float(np.mean([x["sr"] for x in ok])), "spl": float(np.mean([x["spl"] for x in ok]))})
    return out


def test_comparison_table_intervals_paired_tests_and_seeds() -> None:
    """SR/SPL carry the bootstrap interval of their episodes; pairs use common episodes; seeds pooled."""
    from agents.stats import mcnemar_exact, mean_interval

    recs = {"weak": _fake_records(0.1, 100, 0), "x-seed0": _fake_records(0.5, 100, 1),
            "x-seed1": _fake_records(0.6, 100, 2)}
    recs["weak"].append({"episode_index": 100, "error": "boom"})  # a failed episode is left out
    md = comparison_table(_summaries(recs), recs, reference="weak")
    iv = mean_interval([r["sr"] for r in recs["x-seed0"]])
    assert "| x-seed0 | 100 | 0 |" in md and "| weak | 100 | 1 |" in md and f"[{iv.lo:.2f}, {iv.hi:.2f}]" in md
    only_a, only_b, _ = mcnemar_exact([r["sr"] for r in recs["x-seed0"]], [r["sr"] for r in recs["weak"][:100]])
    row = next(line for line in md.splitlines() if line.startswith("| x-seed0 - weak |"))
    assert "| 100 |" in row and f"{only_a} / {only_b}, p<0.001" in row
    sr = [np.mean([r["sr"] for r in recs[k]]) for k in ("x-seed0", "x-seed1")]
    seeds = next(line for line in md.splitlines() if line.startswith("| x | 2 |"))
    assert f"{np.mean(sr):.2f} +- {np.std(sr, ddof=1):.2f}" in seeds
    assert md == comparison_table(_summaries(recs), recs, reference="weak")  # deterministic
    html = comparison_table(_summaries(recs), recs, fmt="html")
    assert html.count("<tr>") == 1 + 3 + 1 + 3 + 1 + 1  # summary, all 3 pairs, one seed group
    assert 'class="paired"' in html and 'class="seeds"' in html
    with pytest.raises(ValueError, match="no episode records"):
        comparison_table(_summaries(recs), {"weak": recs["weak"]})
    with pytest.raises(ValueError, match="reference"):
        comparison_table(_summaries(recs), recs, reference="nobody")



def _color_pixels(path: Path, color: str) -> np.ndarray:
    from PIL import Image

    px = np.asarray(Image.open(path).convert("RGB")).astype(int)
    rgb = np.array([int(color[i: i + 2], 16) for i in (1, 3, 5)])
    return np.all(np.abs(px - rgb) <= 2, axis=-1)


def test_report_embeds_its_pictures(report) -> None:
    """The index embeds the four PNGs, each a figure-sized image; the curve's colour is drawn."""
    from PIL import Image

    from agents.plots import COLORS

    html = report.read_text()
    for name in ("sr_spl.png", "sr_by_length.png", "sr_by_rooms.png", "learning_curve.png"):
        assert f"img/{name}" in html and Image.open(report.parent / "img" / name).size[0] >= 500
    assert _color_pixels(report.parent / "img" / "learning_curve.png", COLORS[0]).sum() > 50


def test_bar_chart_heights_follow_the_means(tmp_path) -> None:
    """SR bars of 0.8 and 0.2 are drawn 4x apart in height (pixel columns of the SR colour)."""
    from agents.plots import COLORS, bar_sr_spl

    path = bar_sr_spl([{"agent": "a", "sr": 0.8, "spl": 0.5, "sr_ci": [0.7, 0.9]},
                       {"agent": "b", "sr": 0.2, "spl": 0.1}], tmp_path / "bars.png")
    mask = _color_pixels(path, COLORS[0])
    cols = np.flatnonzero(mask.sum(axis=0) > 20)  # bar columns (the legend patch is shorter)
    runs = np.split(cols, np.flatnonzero(np.diff(cols) > 1) + 1)
    def longest_run(col: np.ndarray) -> int:  # the bar, not the legend patch above it
        rows = np.flatnonzero(col)
        return max(len(g) for g in np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1))

    heights = [max(longest_run(mask[:, c]) for c in r) for r in runs if len(r) > 5]
    assert len(heights) == 2 and heights[0] / heights[1] == pytest.approx(4.0, rel=0.05)


def test_markdown_results_page(report, tmp_path) -> None:
    """--markdown writes the interval table and links PNGs that exist next to it."""
    from agents.report import main

    md = tmp_path / "docs" / "results.md"
    log = report.parents[1] / "log.csv"
    assert main([str(report.parents[1]), "--out", str(tmp_path / "r"), "--episodes", "0", "--no-strips",
                 "--markdown", str(md), "--curve", f"cma={log}"]) == 0
    text = md.read_text()
    assert "SR [95% CI]" in text and "Paired differences" in text and "forward - " in text
    links = re.findall(r"\]\((results_img/[^)]+\.png)\)", text)
    assert len(links) == 4 and all((md.parent / link).stat().st_size > 5000 for link in links)
    assert main([str(report.parents[1]), "--curve", "no-equals-sign"]) == 2


def test_report_without_matplotlib_says_how_to_get_the_pictures(report, tmp_path, monkeypatch) -> None:
    """With matplotlib missing the report is still written, naming the extra that draws the charts."""
    import builtins

    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name.startswith("matplotlib"):
            raise ImportError("No module named 'matplotlib'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    index = build_report(report.parents[1], tmp_path / "plain", episodes=0, strips=False, progress=False)
    text = index.read_text()
    assert "vlnce_gym[plots]" in text and "SR [95% CI]" in text and "<img" not in text


def test_report_of_a_mesh_scene_run(tmp_path) -> None:
    """A run on exported mesh scenes gets its pages: a note stands for the map (no room plan).

    The rooms chart leaves the mesh episodes out and says so in its caption.
    """
    from vlnce_gym.export_scenes import export

    res = export("val_unseen", 1, tmp_path / "export")
    kw = {"render": False, "dataset_path": res["episodes"], "scenes_dir": res["scenes_dir"],
          "nav_cache_dir": str(tmp_path / "cache")}
    evaluate("forward", tmp_path / "run" / "forward", episodes=1, env_kwargs=kw, progress=False)
    index = build_report(tmp_path / "run", tmp_path / "report", episodes=1, strips=False,
                         progress=False)
    page = (index.parent / "episode_00000.html").read_text()
    assert "no top-down map: mp3d/house10000/house10000.glb is a mesh scene" in page
    assert "_map.png" not in page
    assert "1 mesh-scene episodes left out: no room plan" in index.read_text()
    assert (index.parent / "img" / "sr_by_rooms.png").is_file()
