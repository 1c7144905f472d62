"""High-level planner: one prompt -> the target candidate or STOP.

The prompt (:data:`~agents.cog_ga.prompts.PLAN`) holds the rationalized sub-instruction, the
guidance lines, the cognitive map's history and observation chains, the retrieved reflection
memories and the candidate descriptions. How the answer is read depends on ``fusion``:

* ``"llm"`` (servers, capable local models): the model names the option; its answer is parsed
  (JSON, regex, bounded retry inside the backend); a parse failure is counted and only then do
  the grounded scores below decide (``planner_fallbacks``).
* ``"fused"`` (the embedded 135M model): the model scores every option by log-likelihood in one
  call and that score is fused with grounded evidence a small model cannot weigh reliably by
  itself: the sentence-embedding similarity of guidance and description (MiniLM), exact
  where/what matches, the cognitive map's revisit penalty and the reflection memories' value.
  The weights are in :class:`PlannerWeights` and reported with every run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from agents.cog_ga import prompts
from agents.cog_ga.describer import WaypointDescription
from agents.cog_ga.instruction import SubInstruction

_TURN_WORDS = {"left": 1.0, "right": -1.0}


@dataclass
class PlannerWeights:
    """Weights of the fused score (see the module docstring)."""

    llm: float = 0.1
    similarity: float = 1.0
    where: float = 1.5
    floor: float = 0.5
    leave: float = 1.0
    what: float = 1.5
    approach: float = 1.0
    door: float = 0.6
    turn: float = 0.4
    revisit: float = 1.5
    memory: float = 0.8


@dataclass
class Decision:
    """What the planner chose and why."""

    action: int  # 0 = STOP, k + 1 = candidate k
    reason: str
    prompt: str
    options: list[str]
    scores: dict = field(default_factory=dict)  # name -> per-option list (option 0 = STOP), or one number
    llm_choice: int | None = None

    def as_dict(self) -> dict:
        """JSON-safe."""
        d = asdict(self)
        d["scores"] = {k: round(float(v), 3) if isinstance(v, (int, float)) else [round(float(x), 3) for x in v]
                       for k, v in self.scores.items()}
        return d


def _z(x: np.ndarray) -> np.ndarray:
    s = x.std()
    return (x - x.mean()) / s if s > 1e-9 else np.zeros_like(x)


class Planner:
    """Turns the situation into an action (one LLM call)."""

    def __init__(self, llm, embedder, fusion: str = "fused", weights: PlannerWeights | None = None,
                 stop_distance: float = 1.8, llm_prompt: str = "short") -> None:
        """``fusion``: 'fused' or 'llm'; ``llm_prompt``: 'short' or 'full' for the fused LLM score."""
        if fusion not in ("fused", "llm"):
            raise ValueError(f"fusion must be 'fused' or 'llm', got {fusion!r}.")
        self.llm, self.embedder, self.fusion = llm, embedder, fusion
        self.w = weights or PlannerWeights()
        self.stop_distance = stop_distance
        if llm_prompt not in ("short", "full"):
            raise ValueError(f"llm_prompt must be 'short' or 'full', got {llm_prompt!r}.")
        self.llm_prompt = llm_prompt
        self.fallbacks = 0

    def build_prompt(self, instruction: str, sub: SubInstruction, history: str, observations: str,
                     memories: list[str], descriptions: list[WaypointDescription]) -> str:
        """The planner prompt (paper formats)."""
        return prompts.PLAN.format(
            instruction=instruction, sub_instruction=sub.current, guidance=sub.guidance(),
            history=history, observations=observations, memories="\n".join(memories) or "(none)",
            candidates="\n".join(f"{d.index + 1}: {d.text()}" for d in descriptions))

    @staticmethod
    def short_prompt(sub: SubInstruction) -> str:
        """The short planner prompt: the rationalized step and its guidance lines."""
        return prompts.PLAN_SHORT.format(sub_instruction=sub.current, guidance=sub.guidance())

    def stop_evidence(self, sub: SubInstruction, here_room: str, object_depth: dict) -> tuple[float, str]:
        """(0-1, why) that the agent has arrived: last step, its object close, or its room reached."""
        if not sub.is_last:
            return 0.0, ""
        if sub.what:
            d = object_depth.get(sub.what, np.inf)
            if d <= self.stop_distance:
                return 1.0, f"the {sub.what} is {d:.1f} m away"
            return 0.0, ""
        if sub.where and here_room == sub.where and sub.steps >= 1:
            return 0.8, f"in the {sub.where}"
        return 0.0, ""

    def decide(self, instruction: str, sub: SubInstruction, descriptions: list[WaypointDescription],
               here_room: str, object_depth: dict, history: str = "", observations: str = "",
               memories: list[str] | None = None, revisit: np.ndarray | None = None,
               memory_values: np.ndarray | None = None, force_stop: bool = False) -> Decision:
        """Choose STOP or a candidate."""
        prompt = self.build_prompt(instruction, sub, history, observations, memories or [], descriptions)
        stop_p, why = self.stop_evidence(sub, here_room, object_depth)
        stop_text = prompts.STOP_OPTION.format(stop_hint=f"({why})" if why else "").strip()
        options = [stop_text] + [prompts.CANDIDATE_OPTION.format(index=d.index + 1, description=d.text())
                                 for d in descriptions]
        if force_stop or not descriptions:
            return Decision(0, "step budget reached" if force_stop else "no candidate", prompt, options)
        # the embedded 135M model scores options against the short form (step + guidance): the
        # long prompt costs ~6x the time and a model that small does not use the extra context
        llm_prompt = prompt if self.fusion == "llm" or self.llm_prompt == "full" else self.short_prompt(sub)
        scores = self.fused_scores(sub, descriptions, revisit, memory_values) if self.fusion == "fused" else {}
        if self.fusion == "fused" and self._llm_cannot_change(scores, stop_p, len(options)):
            return self._fused_decision(scores, None, stop_p, why, prompt, options, descriptions, "fused (LLM not needed)")
        choice = self.llm.choose(llm_prompt, options) if self.llm is not None else None
        if self.fusion == "llm" and choice is not None and choice.index >= 0:
            k = choice.index
            return Decision(0 if k == 0 else descriptions[k - 1].index + 1, "llm", prompt, options,
                            {"llm": choice.scores}, choice.index)
        if self.fusion == "llm" and self.llm is not None:
            self.fallbacks += 1
        if not scores:
            scores = self.fused_scores(sub, descriptions, revisit, memory_values)
        if choice is not None and choice.index >= 0 and self.fusion == "fused":
            scores["llm"] = np.asarray(choice.scores, float)
        reason = "fused" if self.fusion == "fused" else "fallback: LLM answer unreadable"
        return self._fused_decision(scores, choice, stop_p, why, prompt, options, descriptions, reason)

    def _total(self, scores: dict, stop_p: float) -> np.ndarray:
        total = sum(getattr(self.w, name, 1.0) * (_z(v) if name == "llm" else v) for name, v in scores.items())
        total = np.array(total, dtype=float)
        total[0] = 10.0 * stop_p if stop_p > 0 else -1e3  # STOP only on evidence (or the step budget)
        return total

    def _llm_cannot_change(self, scores: dict, stop_p: float, n_options: int) -> bool:
        """True when the weighted LLM term cannot flip the choice, so its call can be skipped.

        z-scores of n values span at most sqrt(2n), so the LLM term moves two options apart by at
        most ``w.llm * sqrt(2n)``; a larger lead (or STOP evidence, which outranks every move)
        decides alone and the decision is exactly the one the call would have given.
        """
        if self.llm is None or self.w.llm <= 0 or stop_p > 0:
            return True
        total = np.sort(self._total(scores, stop_p)[1:])
        return len(total) < 2 or total[-1] - total[-2] > self.w.llm * np.sqrt(2 * n_options)

    def _fused_decision(self, scores, choice, stop_p, why, prompt, options, descriptions, reason) -> Decision:
        total = self._total(scores, stop_p)
        k = int(np.argmax(total))
        scores["total"] = total
        return Decision(0 if k == 0 else descriptions[k - 1].index + 1, why if k == 0 else reason, prompt, options,
                        scores, None if choice is None else choice.index)

    def fused_scores(self, sub: SubInstruction, descriptions: list[WaypointDescription],
                     revisit: np.ndarray | None, memory_values: np.ndarray | None) -> dict[str, np.ndarray]:
        """Grounded evidence per option (index 0 = STOP, which these terms leave at 0)."""
        n = len(descriptions) + 1
        f = {k: np.zeros(n) for k in ("similarity", "where", "floor", "leave", "what", "approach", "door", "turn")}
        query = f"{sub.current} {sub.guidance()}"
        emb = self.embedder.encode([query] + [d.text() for d in descriptions])
        f["similarity"][1:] = emb[1:] @ emb[0]
        target_seen = any(d.room == sub.where for d in descriptions) if sub.where else True
        turn = next((v for w, v in _TURN_WORDS.items() if w in sub.text.lower()), 0.0)
        for k, d in enumerate(descriptions, start=1):
            if sub.where and (d.room == sub.where or d.room_probs.get(sub.where, 0.0) > 0.5):
                f["where"][k] = max(d.room_probs.get(sub.where, 0.0), float(d.room == sub.where))
                if sub.where_floor and d.floor_color == sub.where_floor:
                    f["floor"][k] = 1.0
            if sub.leave and d.room == sub.leave:
                f["leave"][k] = -max(d.room_probs.get(sub.leave, 0.0), 0.5)
            if sub.what and sub.what in d.categories:
                f["what"][k] = 1.0
                gap = abs(d.object_depth[sub.what] - d.distance)
                f["approach"][k] = float(np.exp(-gap)) if sub.is_last else 0.0
            if "door" in d.categories and not target_seen:
                f["door"][k] = 1.0
            if turn and sub.steps == 0:
                f["turn"][k] = float(np.sin(d.heading) * turn > 0.3)
        if revisit is not None:
            f["revisit"] = -np.concatenate([[0.0], revisit])
        if memory_values is not None:
            f["memory"] = np.concatenate([[0.0], memory_values])
        return f
