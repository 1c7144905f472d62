"""The LLM backend protocol, the per-episode call counter and the on-disk prompt cache.

Every backend offers two calls (DESIGN.md, "LLM backend protocol"):

* ``complete(messages, **opts) -> LLMResponse`` — chat completion (short rewrites, splits);
* ``choose(prompt, options) -> Choice`` — pick one option; a backend may score each option's
  text by log-likelihood (the embedded model) or ask the model for an index (servers).

:class:`LLMBackend` wraps both with counting (calls, prompt/completion tokens, seconds, failures)
and with :class:`PromptCache`, so an identical rerun costs nothing; an unreadable or failed answer
is never cached. A per-episode budget (``budget_s`` seconds of LLM time and ``budget_retries``
retries, both reset with the stats) ends an episode whose server stalls with
:class:`LLMBudgetExceeded`, which the runner records as the episode's error.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

Message = dict  # {"role": "system" | "user" | "assistant", "content": str}


@dataclass
class LLMResponse:
    """One completion: its text, token counts and wall time."""

    text: str
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0


@dataclass
class Choice:
    """One choice among options: the index, per-option scores (higher = better) and the raw answer."""

    index: int
    scores: list[float]
    text: str = ""
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0


@dataclass
class CallStats:
    """Counts for one episode (or any stretch between two ``reset`` calls)."""

    llm_calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    llm_seconds: float = 0.0
    cache_hits: int = 0
    parse_failures: int = 0  # answers that could not be read after the bounded retries
    retries: int = 0  # re-asked calls (unreadable answers, timeouts, server errors)

    def as_dict(self) -> dict:
        """JSON-safe copy."""
        return asdict(self)


class LLMBudgetExceeded(RuntimeError):
    """The episode's LLM time or retry budget is spent (a stalled or failing server)."""


class PromptCache:
    """A small SQLite key-value store: (backend, kind, payload) -> JSON result.

    SQLite serialises writers, so several evaluation workers can share one file.
    """

    def __init__(self, path: str | Path) -> None:
        """Open (or create) the cache file."""
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._db = sqlite3.connect(str(self.path), timeout=30)
        self._db.execute("CREATE TABLE IF NOT EXISTS cache (key TEXT PRIMARY KEY, value TEXT)")
        self._db.commit()

    @staticmethod
    def key(*parts) -> str:
        """A stable hash of JSON-serialisable parts."""
        blob = json.dumps(parts, sort_keys=True, default=str).encode()
        return hashlib.sha256(blob).hexdigest()

    def get(self, key: str):
        """The cached value or None."""
        row = self._db.execute("SELECT value FROM cache WHERE key = ?", (key,)).fetchone()
        return None if row is None else json.loads(row[0])

    def put(self, key: str, value) -> None:
        """Store a value (overwrites)."""
        self._db.execute("INSERT OR REPLACE INTO cache VALUES (?, ?)", (key, json.dumps(value)))
        self._db.commit()

    def __len__(self) -> int:
        return int(self._db.execute("SELECT COUNT(*) FROM cache").fetchone()[0])


@dataclass
class LLMBackend:
    """Base class: subclasses implement ``_complete`` and ``_choose``; this adds counting + cache.

    Attributes:
        name: The spec string that built the backend (part of every cache key).
        cache: Optional prompt cache; a hit is counted in ``stats.cache_hits``, not as a call.
        stats: Counts since the last :meth:`reset_stats`.
    """

    name: str = "backend"
    cache: PromptCache | None = None
    stats: CallStats = field(default_factory=CallStats)
    budget_s: float | None = None  # LLM seconds per episode (None = no limit; servers: 600)
    budget_retries: int | None = None  # retries per episode (None = no limit; servers: 30)

    # -- the per-episode budget
    def remaining_s(self) -> float | None:
        """Seconds of LLM time left this episode (None = unlimited)."""
        return None if self.budget_s is None else self.budget_s - self.stats.llm_seconds

    def check_budget(self, retry: bool = False) -> None:
        """Count a retry (when ``retry``) and raise :class:`LLMBudgetExceeded` once a budget is spent."""
        if retry:
            self.stats.retries += 1
        over_s = self.budget_s is not None and self.stats.llm_seconds >= self.budget_s
        over_r = self.budget_retries is not None and self.stats.retries > self.budget_retries
        if over_s or over_r:
            raise LLMBudgetExceeded(
                f"the LLM backend {self.name} spent {self.stats.llm_seconds:.0f} s and {self.stats.retries} retries "
                f"this episode (budget {self.budget_s} s / {self.budget_retries} retries): the server is stalled, "
                "failing or too slow; check it, or raise llm_options budget_s / budget_retries.")

    def charge(self, seconds: float) -> None:
        """Add LLM wall time spent outside a counted call (e.g. a failed attempt)."""
        self.stats.llm_seconds += float(seconds)

    # -- what subclasses provide
    def _complete(self, messages: list[Message], max_tokens: int, temperature: float) -> LLMResponse:
        raise NotImplementedError

    def _choose(self, prompt: str, options: list[str]) -> Choice:
        raise NotImplementedError

    def choose_framing(self) -> str:
        """Text the backend adds around the options (e.g. an answer-format line); a change to it
        must miss the prompt cache, so it is part of the key. Empty: nothing added."""
        return ""

    # -- the public, counted calls
    def complete(self, messages: list[Message], max_tokens: int = 64, temperature: float = 0.0) -> LLMResponse:
        """Chat completion (greedy by default), cached and counted."""
        _check_messages(messages)
        key = PromptCache.key(self.name, "complete", messages, max_tokens, temperature)
        hit = self.cache.get(key) if self.cache is not None and temperature == 0.0 else None
        if hit is not None:
            self.stats.cache_hits += 1
            return LLMResponse(**hit)
        self.check_budget()
        t0 = time.perf_counter()
        resp = self._complete(messages, max_tokens, temperature)
        resp.latency_s = resp.latency_s or time.perf_counter() - t0
        self._count(resp.prompt_tokens, resp.completion_tokens, resp.latency_s)
        if self.cache is not None and temperature == 0.0 and resp.text.strip():  # never cache an empty answer
            self.cache.put(key, asdict(resp))
        return resp

    def choose(self, prompt: str, options: list[str]) -> Choice:
        """Pick one of ``options`` for ``prompt`` (one counted call, whatever the option count)."""
        if not options:
            raise ValueError("choose() needs at least one option.")
        key = PromptCache.key(self.name, "choose", prompt, options, *filter(None, [self.choose_framing()]))
        hit = self.cache.get(key) if self.cache is not None else None
        if hit is not None and 0 <= hit.get("index", -1) < len(options):
            self.stats.cache_hits += 1
            return Choice(**hit)
        self.check_budget()
        t0 = time.perf_counter()
        choice = self._choose(prompt, list(options))
        choice.latency_s = choice.latency_s or time.perf_counter() - t0
        self._count(choice.prompt_tokens, choice.completion_tokens, choice.latency_s)
        if self.cache is not None and 0 <= choice.index < len(options):  # an unreadable answer is not cached
            self.cache.put(key, asdict(choice))
        return choice

    def reset_stats(self) -> CallStats:
        """Return the counts so far and start new ones."""
        old, self.stats = self.stats, CallStats()
        return old

    def _count(self, prompt_tokens: int, completion_tokens: int, seconds: float) -> None:
        self.stats.llm_calls += 1
        self.stats.prompt_tokens += int(prompt_tokens)
        self.stats.completion_tokens += int(completion_tokens)
        self.stats.llm_seconds += float(seconds)


def _check_messages(messages: list[Message]) -> None:
    if not isinstance(messages, list) or not messages:
        raise ValueError("messages must be a non-empty list of {'role': ..., 'content': ...} dicts.")
    for m in messages:
        if not isinstance(m, dict) or m.get("role") not in ("system", "user", "assistant") or "content" not in m:
            raise ValueError(f"bad chat message {m!r}: each needs a role (system/user/assistant) and content.")
