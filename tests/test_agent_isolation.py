"""No agent or baseline reads the instruction generator's word lists or templates."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = ("vlnce_gym.episodes.instructions", "vlnce_gym.episodes.language")
# Files allowed to import the generator for now (strict xfail: an entry fails once its import is
# gone, so it is removed with it). Empty: the CMA tokenizes with vlnce_gym.tokenizer.
PENDING: dict[str, str] = {}


def imported_modules(path: Path) -> set[str]:
    """Every module a file imports (``from a.b import c`` gives 'a.b' and 'a.b.c')."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return names


def _violations(path: Path) -> list[str]:
    return sorted(m for m in imported_modules(path)
                  if any(m == f or m.startswith(f + ".") for f in FORBIDDEN))


FILES = sorted(p for d in ("agents", "baselines") for p in (ROOT / d).rglob("*.py"))


def test_the_scan_sees_files_and_catches_an_import(tmp_path) -> None:
    """The scan covers many files and flags both import forms."""
    assert len(FILES) >= 10
    bad = tmp_path / "bad.py"
    bad.write_text("from vlnce_gym.episodes import language\nimport vlnce_gym.episodes.instructions as i\n")
    assert _violations(bad) == ["vlnce_gym.episodes.instructions", "vlnce_gym.episodes.language"]


@pytest.mark.parametrize("path", [
    pytest.param(p, id=str(p.relative_to(ROOT)), marks=[pytest.mark.xfail(
        strict=True, reason=PENDING[str(p.relative_to(ROOT))])]
        if str(p.relative_to(ROOT)) in PENDING else []) for p in FILES])
def test_no_generator_imports(path: Path) -> None:
    """The file imports neither the v1 templates nor the v2 language package."""
    assert _violations(path) == []
