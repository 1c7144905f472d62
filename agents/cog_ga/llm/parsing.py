"""Reading an index out of a model's answer: JSON, a number, an option's own text, else None."""

from __future__ import annotations

import json
import re

_JSON = re.compile(r"\{[^{}]*\}", re.S)
_NUMBER = re.compile(r"(?:index|option|candidate|choice|answer)?\s*[:=#]?\s*(-?\d+)", re.I)
_STOP_WORDS = re.compile(r"\bstop\b", re.I)


def parse_index(text: str, n_options: int, stop_index: int | None = None) -> int | None:
    """The 0-based option index in ``text``, or None when it cannot be read.

    Accepts ``{"index": 2}`` (also ``answer``/``choice``/``candidate`` keys), then the first
    integer in range, then the word STOP when ``stop_index`` is given.
    """
    for blob in _JSON.findall(text or ""):
        try:
            data = json.loads(blob)
        except json.JSONDecodeError:
            continue
        for key in ("index", "answer", "choice", "candidate", "action"):
            value = data.get(key) if isinstance(data, dict) else None
            if isinstance(value, str) and value.strip().lower() == "stop" and stop_index is not None:
                return stop_index
            try:
                i = int(value)
            except (TypeError, ValueError):
                continue
            if 0 <= i < n_options:
                return i
    for m in _NUMBER.finditer(text or ""):
        i = int(m.group(1))
        if 0 <= i < n_options:
            return i
    if stop_index is not None and _STOP_WORDS.search(text or ""):
        return stop_index
    return None


def parse_choice(text: str, options: list[str]) -> int | None:
    """:func:`parse_index`, else the option whose text the answer quotes (e.g. "STOP").

    The longest option text found in ``text`` as whole words (case-insensitive) wins, the first
    of identical texts; two different texts of that length are ambiguous (None).
    """
    i = parse_index(text, len(options))
    if i is not None or not text:
        return i
    texts = [o.strip() for o in options]
    found = [(len(o), k, o.lower()) for k, o in enumerate(texts)
             if o and re.search(rf"(?<!\w){re.escape(o)}(?!\w)", text, re.I)]
    if not found:
        return None
    longest = max(n for n, _, _ in found)
    best = [(k, o) for n, k, o in found if n == longest]
    return best[0][0] if len({o for _, o in best}) == 1 else None


def numbered(options: list[str]) -> str:
    """'0: first option\\n1: second option...'."""
    return "\n".join(f"{i}: {o}" for i, o in enumerate(options))
