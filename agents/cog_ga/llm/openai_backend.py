"""Any OpenAI-compatible chat server (OpenAI, vLLM, Ollama, llama.cpp server) via the openai SDK.

``openai:<model>`` or ``openai:<model>@<base_url>``; the base URL may also come from
``OPENAI_BASE_URL`` and the key from the environment variable named by ``api_key_env``
(``OPENAI_API_KEY`` by default; local servers accept any key).

``choose`` asks for ``{"index": N}`` (with no example number: SmolLM2-135M copied an example
``{"index": 0}``, i.e. STOP). It sends a JSON schema (``response_format`` json_schema with the
index bounded to the options) and asks for ``logprobs``; a server that rejects either (HTTP
400/422) is asked again without it and not offered it again; a server that ignores them (e.g.
``transformers serve``) is read from its text: :func:`parse_choice` (JSON, then a number, then an
option's own text such as "STOP"), re-asked a bounded number of times, then index -1 with
``stats.parse_failures`` counted. When logprobs come back, the option numbers'
log-probabilities are the per-option scores.

Retries (timeouts, connection errors, 408/409/429/5xx) are ours, not the SDK's, so that they count
against the backend's per-episode budget (``budget_s``, ``budget_retries``): each request's timeout
is at most the seconds left, and a stalled server ends the episode with a clear error.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

from agents.cog_ga.llm.base import Choice, LLMBackend, LLMResponse, Message
from agents.cog_ga.llm.parsing import numbered, parse_choice


ANSWER_FORMAT = 'Answer with JSON only: {"index": N}, where N is the number of the option you choose.'


@dataclass
class OpenAIBackend(LLMBackend):
    """Chat completions against ``base_url``."""

    model: str = ""
    base_url: str | None = None
    api_key_env: str = "OPENAI_API_KEY"
    timeout_s: float = 60.0
    max_retries: int = 3
    parse_retries: int = 2
    budget_s: float | None = 600.0  # per episode: a stalled server cannot hold a run for long
    budget_retries: int | None = 30
    structured: bool = True  # offer response_format json_schema + logprobs until the server refuses
    _client: object = None
    _refused: set = None

    def client(self):
        """The SDK client, built on first use (never at import)."""
        if self._client is None:
            from openai import OpenAI

            base = self.base_url or os.environ.get("OPENAI_BASE_URL")
            key = os.environ.get(self.api_key_env)
            if not key:
                if base is None:
                    raise RuntimeError(f"openai:{self.model} needs an API key in ${self.api_key_env} "
                                       "(or a local server: openai:<model>@http://127.0.0.1:8000/v1).")
                key = "not-needed"
            self._client = OpenAI(api_key=key, base_url=base, timeout=self.timeout_s, max_retries=0)
        return self._client

    def _create(self, **kw):
        """One chat completion with our bounded, budgeted retries."""
        import openai

        transient = (openai.APITimeoutError, openai.APIConnectionError, openai.RateLimitError,
                     openai.InternalServerError, openai.ConflictError)
        for attempt in range(self.max_retries + 1):
            left = self.remaining_s()
            timeout = self.timeout_s if left is None else max(0.5, min(self.timeout_s, left))
            t0 = time.perf_counter()
            try:
                return self.client().with_options(timeout=timeout).chat.completions.create(**kw)
            except transient as err:
                self.charge(time.perf_counter() - t0)
                if attempt == self.max_retries:
                    raise RuntimeError(f"the server at {self.base_url or 'api.openai'} failed {attempt + 1} times "
                                       f"({type(err).__name__}: {err}); check that it is up.") from err
                self.check_budget(retry=True)
        raise AssertionError("unreachable")  # pragma: no cover

    def _create_structured(self, extra: dict, **kw):
        """Try with ``extra`` (response_format / logprobs); drop what the server rejects, once."""
        import openai

        self._refused = self._refused or set()
        offer = {k: v for k, v in extra.items() if k not in self._refused} if self.structured else {}
        while True:
            try:
                return self._create(**kw, **offer)
            except (openai.BadRequestError, openai.UnprocessableEntityError):
                if not offer:
                    raise
                key = "response_format" if "response_format" in offer else next(iter(offer))
                self._refused.add(key)
                if key == "logprobs":
                    self._refused.add("top_logprobs")
                offer = {k: v for k, v in offer.items() if k not in self._refused}

    def _complete(self, messages: list[Message], max_tokens: int, temperature: float) -> LLMResponse:
        t0 = time.perf_counter()
        r = self._create(model=self.model, messages=messages, max_tokens=max_tokens, temperature=temperature)
        usage = getattr(r, "usage", None)
        return LLMResponse((r.choices[0].message.content or "").strip(),
                           getattr(usage, "prompt_tokens", 0) or 0, getattr(usage, "completion_tokens", 0) or 0,
                           time.perf_counter() - t0)

    @staticmethod
    def schema(n_options: int) -> dict:
        """The response_format asking for {"index": 0..n-1}."""
        return {"type": "json_schema", "json_schema": {"name": "choice", "strict": True, "schema": {
            "type": "object", "additionalProperties": False, "required": ["index"],
            "properties": {"index": {"type": "integer", "minimum": 0, "maximum": n_options - 1}}}}}

    @staticmethod
    def _logprob_scores(r, n_options: int) -> list[float] | None:
        """Per-option log-probabilities of the option number, when the server sent logprobs."""
        lp = getattr(r.choices[0], "logprobs", None)
        content = getattr(lp, "content", None) if lp is not None else None
        if not content:
            return None
        for tok in content:
            if tok.token.strip().isdigit():
                top = {t.token.strip(): t.logprob for t in (tok.top_logprobs or [])}
                top.setdefault(tok.token.strip(), tok.logprob)
                return [float(top.get(str(i), -1e9)) for i in range(n_options)]
        return None

    def choose_framing(self) -> str:
        """The answer-format line (part of the prompt cache key)."""
        return ANSWER_FORMAT

    def _choose(self, prompt: str, options: list[str]) -> Choice:
        content = f"{prompt}\n\nOptions:\n{numbered(options)}\n\n{ANSWER_FORMAT}"
        messages = [{"role": "user", "content": content}]
        extra = {"response_format": self.schema(len(options)), "logprobs": True,
                 "top_logprobs": min(20, len(options))}
        tokens_in = tokens_out = 0
        t0 = time.perf_counter()
        text = ""
        for attempt in range(1 + self.parse_retries):
            if attempt:
                self.check_budget(retry=True)
            r = self._create_structured(extra, model=self.model, messages=messages, max_tokens=16, temperature=0.0)
            usage = getattr(r, "usage", None)
            tokens_in += getattr(usage, "prompt_tokens", 0) or 0
            tokens_out += getattr(usage, "completion_tokens", 0) or 0
            text = (r.choices[0].message.content or "").strip()
            i = parse_choice(text, options)
            if i is not None:
                scores = self._logprob_scores(r, len(options)) or [1.0 if j == i else 0.0 for j in range(len(options))]
                return Choice(i, scores, text, tokens_in, tokens_out, time.perf_counter() - t0)
            messages = messages + [{"role": "assistant", "content": text},
                                   {"role": "user", "content": f'Reply with JSON only: {{"index": <0-{len(options) - 1}>}}.'}]
        self.stats.parse_failures += 1
        return Choice(-1, [0.0] * len(options), text, tokens_in, tokens_out, time.perf_counter() - t0)
