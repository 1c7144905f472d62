"""README's "Using it with ..." snippets, read from README.md and run as written.

Each snippet runs in a fresh process in a temporary folder (its ``runs/`` lands there). Console
commands named in pyproject's ``[project.scripts]`` run their entry point with this interpreter.
The OpenAI-compatible server snippets run against a loopback stand-in (conftest's
``fake_openai``) whose URL replaces the README's ``http://127.0.0.1:8000/v1``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib

ROOT = Path(__file__).resolve().parents[1]
README_URL = "http://127.0.0.1:8000/v1"
EXPECTED = {"Gymnasium vector envs": ["python"], "Stable-Baselines3 and sb3-contrib": ["python"],
            "OpenAI-compatible servers": ["bash", "python"]}


def snippets() -> dict[str, list[tuple[str, str]]]:
    """{subsection title: [(language, code), ...]} of README's "## Using it with ..." section."""
    text = (ROOT / "README.md").read_text()
    match = re.search(r"^## Using it with \.\.\.\n(.*?)(?=^## )", text, re.S | re.M)
    assert match, "README.md has no '## Using it with ...' section"
    out = {}
    for part in re.split(r"^### ", match.group(1), flags=re.M)[1:]:
        title = part.splitlines()[0].split(" (")[0].strip()
        out[title] = re.findall(r"^```(\w+)\n(.*?)^```", part, re.S | re.M)
    return out


def test_the_section_has_the_expected_snippets() -> None:
    """A snippet removed from README (or a new one without a test) is noticed here."""
    assert {t: [lang for lang, _ in blocks] for t, blocks in snippets().items()} == EXPECTED


def _env(tmp_path: Path) -> dict:
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(exist_ok=True)
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    for name, target in scripts.items():
        module, func = target.split(":")
        shim = bin_dir / name
        shim.write_text(f"#!/bin/sh\nexec {sys.executable} -c 'import sys; from {module} import {func}; "
                        f"sys.exit({func}())' \"$@\"\n")
        shim.chmod(0o755)
    env = dict(os.environ)
    env.update(PATH=f"{bin_dir}{os.pathsep}{env['PATH']}", PYTHONPATH=f"{ROOT}{os.pathsep}{env.get('PYTHONPATH', '')}",
               OMP_NUM_THREADS="1", VLNCE_CACHE=str(tmp_path / "cache"), HF_HUB_OFFLINE="1")
    env.pop("OPENAI_API_KEY", None)
    return env


def run_snippet(lang: str, code: str, tmp_path: Path, timeout: int = 400) -> str:
    """Run one snippet (python or bash) in ``tmp_path``; returns its stdout, fails with its output."""
    path = tmp_path / ("snippet.py" if lang == "python" else "snippet.sh")
    path.write_text(code)
    cmd = [sys.executable, str(path)] if lang == "python" else ["bash", "-euo", "pipefail", str(path)]
    done = subprocess.run(cmd, cwd=tmp_path, env=_env(tmp_path), capture_output=True, text=True,
                          timeout=timeout)
    assert done.returncode == 0, f"snippet failed:\n{code}\n--- stdout\n{done.stdout}\n--- stderr\n{done.stderr[-4000:]}"
    return done.stdout


@pytest.mark.render
@pytest.mark.slow
@pytest.mark.timeout(600)
def test_vector_env_snippet(tmp_path) -> None:
    """make_vec async with defaults runs 20 steps and reports the finished episodes' SR."""
    (lang, code), = snippets()["Gymnasium vector envs"]
    out = run_snippet(lang, code, tmp_path)
    assert "SR of finished episodes" in out


@pytest.mark.render
@pytest.mark.slow
@pytest.mark.timeout(600)
def test_sb3_snippet(tmp_path) -> None:
    """MaskablePPO with MultiInputPolicy on SubprocVecEnv learns 64 steps and saves."""
    (lang, code), = snippets()["Stable-Baselines3 and sb3-contrib"]
    out = run_snippet(lang, code, tmp_path)
    assert out.count("NatureCNN") >= 3
    assert (tmp_path / "runs" / "maskable_ppo.zip").stat().st_size > 10_000


@pytest.mark.render
@pytest.mark.slow
@pytest.mark.timeout(600)
def test_openai_server_snippets(tmp_path, fake_openai) -> None:
    """vlnce-eval with cog-ga and the make_llm snippet reach the server through the real SDK."""
    fake_openai.default = '{"index": 1}'  # every answer: option 1 in JSON
    (bash_lang, bash_code), (py_lang, py_code) = snippets()["OpenAI-compatible servers"]
    assert README_URL in bash_code and README_URL in py_code
    run_snippet(bash_lang, bash_code.replace(README_URL, fake_openai.url), tmp_path)
    episodes = (tmp_path / "runs" / "served" / "cog-ga" / "episodes.jsonl").read_text().splitlines()
    assert len(episodes) == 2
    assert fake_openai.seen and all(r["model"] == "qwen2.5-7b" for r in fake_openai.seen)
    calls = len(fake_openai.seen)
    out = run_snippet(py_lang, py_code.replace(README_URL, fake_openai.url), tmp_path).split("\n")
    assert out[0] == '{"index": 1}' and out[1] == "1 2 14"
    assert len(fake_openai.seen) == calls + 2
