"""The wheel: built from the checkout, installed in a fresh venv, its commands work outside the repo.

The fresh venv reuses the project venv's installed dependencies through a path file (so no
download is needed), but the package itself, its data and its commands come only from the wheel.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory):
    """(wheel path, venv bin folder) of a fresh venv with only the wheel of this checkout."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"  # a copy, so setuptools' build/ and egg-info never land in the checkout
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".git", ".venv", "runs", "build", "*.egg-info",
                                                             "__pycache__", ".pytest_cache"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
                    "-w", str(tmp / "dist"), str(src)], check=True, capture_output=True, timeout=300)
    wheel = next((tmp / "dist").glob("vlnce_gym-*.whl"))
    subprocess.run([sys.executable, "-m", "venv", str(tmp / "venv")], check=True, timeout=300)
    purelib = Path(sysconfig.get_path("purelib", vars={"base": str(tmp / "venv"), "platbase": str(tmp / "venv")}))
    (purelib / "project_deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    subprocess.run([str(tmp / "venv" / "bin" / "python"), "-m", "pip", "install", "-q", "--no-deps", "--no-index",
                    str(wheel)], check=True, capture_output=True, timeout=300)
    return wheel, tmp / "venv" / "bin", tmp


def test_wheel_holds_the_packages_and_data_not_scripts(wheel_env) -> None:
    """No top-level 'scripts' package; the shipped weights and agent data are inside."""
    wheel, _, _ = wheel_env
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if "/" in n and ".dist-info" not in n}
    assert tops == {"vlnce_gym", "agents", "baselines"}
    for data in ("vlnce_gym/waypoints/checkpoints/learned.pt", "baselines/cma/checkpoints/cma.pt",
                 "baselines/cma/checkpoints/seq2seq_seed0.pt", "agents/cog_ga/data/rendered_colors.json"):
        assert data in names


def test_installed_commands_run_outside_the_repo(wheel_env) -> None:
    """vlnce-eval with Cog-GA and CMA from the installed wheel, run from an empty folder."""
    _, bin_dir, tmp = wheel_env
    work = tmp / "elsewhere"
    work.mkdir()
    where = subprocess.run([str(bin_dir / "python"), "-c", "import vlnce_gym, agents; print(vlnce_gym.__file__)"],
                           cwd=work, capture_output=True, text=True, check=True).stdout
    assert str(tmp / "venv") in where and str(ROOT) not in where
    r = subprocess.run([str(bin_dir / "vlnce-eval"), "--agent", "cog-ga,cma", "--llm", "scripted", "--episodes", "1",
                        "--resolution", "32", "--quiet", "--out", "run"], cwd=work, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "| cog-ga | 1 | 0 |" in r.stdout and "| cma | 1 | 0 |" in r.stdout
    for cmd in ("vlnce-compare", "vlnce-make-dataset", "vlnce-export-scenes", "vlnce-train-cma"):
        h = subprocess.run([str(bin_dir / cmd), "--help"], cwd=work, capture_output=True, text=True, timeout=120)
        assert h.returncode == 0 and "usage:" in h.stdout
