"""Local transformers causal LMs: generation for ``complete``, option scoring for ``choose``.

``choose`` has two modes (``choice_mode``):

* ``"loglik"``: each option scored as the assistant's answer to the prompt, by the mean
  log-probability of its tokens (the prompt run once, its KV cache shared by the options).
  DESIGN.md measured this at 0.72 on a 4-way toy choice with the base SmolLM2-135M.
* ``"index"`` (constrained generation): the options are listed, numbered, after the prompt
  (:data:`~agents.cog_ga.prompts.INDEX_OPTIONS`) and the answer is the model's next token
  restricted to the option numbers: one forward pass of the prompt, the softmax over those K+1
  tokens. The base model is at chance this way; the planner adapter is trained on exactly this
  answer (``scripts/train_planner.py`` builds its inputs with :meth:`HFBackend.index_inputs`).
* ``"score"`` (option scoring): the same listed options, one forward pass; each option is scored
  by a linear head (``score_head``: weight (D,), bias) on the model's last hidden state at the
  end of that option's line, and the answer is the best-scored option. The planner adapter ships
  the head beside its LoRA weights (``score_head.safetensors``, with STOP's score offset
  ``stop_bias`` calibrated on held-out train rows); it avoids asking a 135M model
  to bind an answer number to a line, which it learned poorly (docs/cog_ga.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from agents.cog_ga import prompts
from agents.cog_ga.llm.base import Choice, LLMBackend, LLMResponse, Message
from agents.cog_ga.llm.parsing import numbered

MAX_INDEX_OPTIONS = 10  # option numbers 0-9 are single tokens
CHOICE_MODES = ("loglik", "index", "score")


@lru_cache(maxsize=4)
def load_causal_lm(path: str, gguf_file: str | None = None):
    """(model, tokenizer) from a local folder (optionally a GGUF file inside it), eval mode, CPU."""
    import torch
    from transformers import AutoModelForCausalLM, AutoTokenizer

    folder = Path(path).expanduser()
    if not folder.exists():
        raise FileNotFoundError(f"no model folder at {folder}; pass hf:<folder> with a local "
                                "transformers model (config.json + weights), models are not downloaded.")
    kw = {"gguf_file": gguf_file} if gguf_file else {}
    try:
        tok = AutoTokenizer.from_pretrained(str(folder), local_files_only=True, **kw)
        model = AutoModelForCausalLM.from_pretrained(str(folder), local_files_only=True,
                                                     dtype=torch.float32, **kw)
    except (OSError, ValueError) as err:
        raise ValueError(f"cannot load a causal LM from {folder}: {err}") from err
    model.eval()
    if tok.pad_token is None:
        tok.pad_token = tok.eos_token
    return model, tok


@lru_cache(maxsize=None)
def _cache_keyword(module_type: type) -> str:
    """``cache`` in newer transformers, ``past_key_values`` before (deprecated there, gone in 5.40);
    read once per model class, not on every call."""
    import inspect

    return "cache" if "cache" in inspect.signature(module_type.forward).parameters else "past_key_values"


def cache_kwargs(model, cache) -> dict:
    """The forward keyword argument carrying a KV cache, as the installed transformers names it."""
    return {_cache_keyword(type(getattr(model, "model", model))): cache}


def output_cache(out):
    """The KV cache of a forward's output, under either name."""
    cache = getattr(out, "cache", None)
    return cache if cache is not None else getattr(out, "past_key_values", None)


def shared_prefix(last: list[int], ids: list[int], limit: int) -> int:
    """How many leading tokens ``ids`` shares with ``last``, at most ``limit`` (the first scored
    position, so every scored position is computed afresh)."""
    keep, limit = 0, min(len(last), len(ids), limit)
    while keep < limit and last[keep] == ids[keep]:
        keep += 1
    return keep


@dataclass
class HFBackend(LLMBackend):
    """A transformers model held in memory."""

    model: object = None
    tokenizer: object = None
    choice_mode: str = "loglik"
    score_head: dict | None = None  # {"weight": (D,), "bias": ()} tensors, for choice_mode "score"
    kv_reuse: bool = True  # option scoring reuses the keys/values of the last call's shared token prefix
    _kv: tuple = field(default=(None, ()), repr=False)  # (cache, its token ids)

    def __post_init__(self) -> None:
        """Check the choice mode."""
        if self.choice_mode not in CHOICE_MODES:
            raise ValueError(f"choice_mode must be one of {CHOICE_MODES}, got {self.choice_mode!r}.")
        if self.choice_mode == "score" and self.score_head is None:
            raise ValueError("choice_mode 'score' needs a score head: use an adapter folder with "
                             "score_head.safetensors (scripts/train_planner.py --objective score).")

    @classmethod
    def from_path(cls, path: str, **kw) -> "HFBackend":
        """Load ``hf:<path>``."""
        model, tok = load_causal_lm(str(path))
        return cls(name=f"hf:{path}", model=model, tokenizer=tok, **kw)

    def _chat(self, messages: list[Message], add_generation_prompt: bool = True) -> str:
        tok = self.tokenizer
        if getattr(tok, "chat_template", None):
            return tok.apply_chat_template(messages, tokenize=False, add_generation_prompt=add_generation_prompt)
        text = "\n".join(f"{m['role']}: {m['content']}" for m in messages)
        return text + ("\nassistant:" if add_generation_prompt else "")

    def _complete(self, messages: list[Message], max_tokens: int, temperature: float) -> LLMResponse:
        import torch

        t0 = time.perf_counter()
        enc = self.tokenizer(self._chat(messages), return_tensors="pt")
        with torch.inference_mode():
            out = self.model.generate(**enc, max_new_tokens=max_tokens, do_sample=temperature > 0,
                                      temperature=temperature if temperature > 0 else None,
                                      top_p=None, top_k=None,
                                      pad_token_id=self.tokenizer.pad_token_id)
        new = out[0, enc["input_ids"].shape[1]:]
        text = self.tokenizer.decode(new, skip_special_tokens=True).strip()
        return LLMResponse(text, int(enc["input_ids"].shape[1]), int(new.shape[0]), time.perf_counter() - t0)

    def option_logprobs(self, prompt: str, options: list[str]) -> tuple[list[float], int]:
        """Mean log-probability of each option's tokens as the answer to ``prompt``; prompt tokens."""
        import torch

        tok = self.tokenizer
        prefix = self._chat([{"role": "user", "content": prompt}])
        p_ids = tok(prefix, add_special_tokens=False)["input_ids"]
        seqs, spans = [], []
        for opt in options:
            o_ids = tok(" " + opt.strip(), add_special_tokens=False)["input_ids"] or [tok.eos_token_id]
            seqs.append(p_ids + o_ids)
            spans.append((len(p_ids), len(p_ids) + len(o_ids)))
        width = max(len(s) for s in seqs)
        pad = tok.pad_token_id
        ids = torch.full((len(seqs), width), pad, dtype=torch.long)
        mask = torch.zeros((len(seqs), width), dtype=torch.long)
        for i, s in enumerate(seqs):  # right padding keeps positions aligned with the prefix
            ids[i, :len(s)] = torch.tensor(s)
            mask[i, :len(s)] = 1
        with torch.inference_mode():
            logits = self.model(input_ids=ids, attention_mask=mask).logits.float()
        logp = torch.log_softmax(logits[:, :-1], dim=-1)
        scores = []
        for i, (a, b) in enumerate(spans):
            target = ids[i, a:b]
            lp = logp[i, a - 1:b - 1].gather(1, target[:, None]).squeeze(1)
            scores.append(float(lp.mean()))
        return scores, len(p_ids)

    def option_logprobs_shared_prefix(self, prompt: str, options: list[str]) -> tuple[list[float], int]:
        """Same scores as :meth:`option_logprobs`, running the prompt once and reusing its KV cache.

        The prompt is encoded once (batch 1), its cache repeated for the options, and only the
        option tokens are run as a batch: ~3x fewer tokens for a 60-token prompt and 6 options.
        """
        import torch

        tok = self.tokenizer
        prefix = self._chat([{"role": "user", "content": prompt}])
        p_ids = torch.tensor([tok(prefix, add_special_tokens=False)["input_ids"]])
        opts = [tok(" " + o.strip(), add_special_tokens=False)["input_ids"] or [tok.eos_token_id] for o in options]
        width = max(len(o) for o in opts)
        ids = torch.full((len(opts), width), tok.pad_token_id, dtype=torch.long)
        mask = torch.zeros((len(opts), p_ids.shape[1] + width), dtype=torch.long)
        mask[:, :p_ids.shape[1]] = 1
        for i, o in enumerate(opts):
            ids[i, :len(o)] = torch.tensor(o)
            mask[i, p_ids.shape[1]:p_ids.shape[1] + len(o)] = 1
        with torch.inference_mode():
            first = self.model(input_ids=p_ids, use_cache=True)
            cache = output_cache(first)
            cache.batch_repeat_interleave(len(opts))
            out = self.model(input_ids=ids, attention_mask=mask, use_cache=False, **cache_kwargs(self.model, cache))
        head = torch.log_softmax(first.logits[0, -1].float(), dim=-1)  # predicts each option's 1st token
        rest = torch.log_softmax(out.logits[:, :-1].float(), dim=-1)
        scores = []
        for i, o in enumerate(opts):
            lp = [float(head[o[0]])]
            if len(o) > 1:
                target = ids[i, 1:len(o)]
                lp += rest[i, :len(o) - 1].gather(1, target[:, None]).squeeze(1).tolist()
            scores.append(sum(lp) / len(lp))
        return scores, int(p_ids.shape[1])

    # ------------------------------------------------------------------ index mode
    def _listed(self, prompt: str, options: list[str]) -> str:
        """The chat text of the prompt followed by the numbered options (index and score modes)."""
        if not 1 <= len(options) <= MAX_INDEX_OPTIONS:
            raise ValueError(f"index and score modes take 1-{MAX_INDEX_OPTIONS} options, got {len(options)}.")
        content = prompts.INDEX_OPTIONS.format(prompt=prompt, options=numbered(options))
        return self._chat([{"role": "user", "content": content}])

    def option_number_tokens(self, n: int) -> list[int]:
        """The token id of each option number 0..n-1."""
        answers = []
        for i in range(n):
            t = self.tokenizer(str(i), add_special_tokens=False)["input_ids"]
            if len(t) != 1:
                raise ValueError(f"the tokenizer splits the number {i} into {len(t)} tokens; use choice_mode='loglik'.")
            answers.append(t[0])
        return answers

    def index_inputs(self, prompt: str, options: list[str]) -> tuple[list[int], list[int]]:
        """(token ids up to the answer, the token id of each option's number): one function for
        the planner at run time and its training script."""
        ids = self.tokenizer(self._listed(prompt, options), add_special_tokens=False)["input_ids"]
        return ids, self.option_number_tokens(len(options))

    def option_positions(self, prompt: str, options: list[str]) -> tuple[list[int], list[int]]:
        """(token ids of the listed-options input, the position of each option line's last token)."""
        text = self._listed(prompt, options)
        enc = self.tokenizer(text, add_special_tokens=False, return_offsets_mapping=True)
        lines = numbered(options)
        cursor = text.index("\n" + lines + "\n") + 1
        ends = []
        for line in lines.split("\n"):
            cursor += len(line)
            ends.append(cursor - 1)  # the line's last character
            cursor += 1
        spans, positions, k = enc["offset_mapping"], [], 0
        for ch in ends:
            while not spans[k][0] <= ch < spans[k][1]:
                k += 1
            positions.append(k)
        return enc["input_ids"], positions

    def option_head_scores(self, prompt: str, options: list[str]) -> tuple[list[float], int]:
        """The score head on the last hidden state at each option line's end, as log-softmax."""
        import torch

        ids, positions = self.option_positions(prompt, options)
        with torch.inference_mode():
            hidden = self._hidden_at(ids, positions)
            scores = hidden @ self.score_head["weight"].float() + self.score_head["bias"].float()
            if "stop_bias" in self.score_head:  # STOP's offset, calibrated on held-out train rows
                scores[0] += self.score_head["stop_bias"].float()
        return torch.log_softmax(scores, dim=-1).tolist(), len(ids)

    def _hidden_at(self, ids: list[int], positions: list[int]):
        """The last hidden states at ``positions``. With ``kv_reuse`` the keys and values of the
        longest token prefix shared with the previous call are kept (an episode's steps share the
        chat header, the instruction and often the current step), so only the rest is computed;
        the states are those of a full pass up to float rounding."""
        import torch

        cache, last = self._kv
        keep = shared_prefix(last, ids, min(positions)) if self.kv_reuse and cache is not None else 0
        if keep:
            cache.crop(keep - cache.get_seq_length())  # a negative count removes that many tokens
        out = self.model.model(input_ids=torch.tensor([ids[keep:]]), use_cache=self.kv_reuse,
                               **cache_kwargs(self.model, cache if keep else None))
        self._kv = (output_cache(out), list(ids)) if self.kv_reuse else (None, ())
        return out.last_hidden_state[0, [p - keep for p in positions]].float()

    def option_index_scores(self, prompt: str, options: list[str]) -> tuple[list[float], int]:
        """log P(option number | prompt + numbered options), renormalised over the options."""
        import torch

        ids, answers = self.index_inputs(prompt, options)
        with torch.inference_mode():
            logits = self.model(input_ids=torch.tensor([ids])).logits[0, -1].float()
        logp = torch.log_softmax(logits[answers], dim=-1)
        return logp.tolist(), len(ids)

    def _choose(self, prompt: str, options: list[str]) -> Choice:
        t0 = time.perf_counter()
        if self.choice_mode in ("index", "score"):
            score = self.option_index_scores if self.choice_mode == "index" else self.option_head_scores
            scores, n_prompt = score(prompt, options)
            best = max(range(len(options)), key=scores.__getitem__)
            return Choice(best, scores, str(best), n_prompt, 1, time.perf_counter() - t0)
        try:
            scores, n_prompt = self.option_logprobs_shared_prefix(prompt, options)
        except (AttributeError, TypeError, RuntimeError):  # a model/cache type without KV reuse
            scores, n_prompt = self.option_logprobs(prompt, options)
        best = max(range(len(options)), key=scores.__getitem__)
        return Choice(best, scores, options[best], n_prompt, 0, time.perf_counter() - t0)
