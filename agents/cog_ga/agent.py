"""Cog-GA: the LLM generative agent (cognitive map, what/where descriptions, rationalization, reflection).

    vlnce-eval --agent cog-ga --llm embedded --split val_unseen --episodes 50 --out runs/cog_ga
    vlnce-eval --agent cog-ga-rules --llm embedded ...   # the hand-weighted baseline

One step (paper, Algorithm 1): describe every candidate ("In (direction), See (objects), Is (room
type)") -> update the cognitive map -> check the current sub-instruction and advance -> rationalize
it -> plan (one LLM call) -> remember the move. ``cog-ga`` (``planner="model"``) takes the LLM's
answer as the action, STOP included (:mod:`~agents.cog_ga.planner_llm`; the embedded model with
the shipped LoRA planner adapter); ``cog-ga-rules`` (``planner="rules"``) is the baseline that
fuses a weighted LLM option score with hand-set grounded features and a STOP rule
(:mod:`~agents.cog_ga.planner`). With ``reflection="online"`` the agent is handed
the privileged reference path and writes experiences into its memory stream; by default it loads
the shipped memory read-only (``reflection="frozen"``). Ablations: ``reflection="off"``,
``rationalization=False``, ``cognitive_map=False``.
"""

from __future__ import annotations

import warnings
from importlib import resources
from pathlib import Path

import numpy as np

from agents.base import AgentBase
from agents.cog_ga import prompts
from agents.cog_ga.cognitive_map import CognitiveMap
from agents.cog_ga.describer import SemanticDescriber
from agents.cog_ga.embeddings import make_embedder
from agents.cog_ga.instruction import InstructionProcessor
from agents.cog_ga.llm import make_llm
from agents.cog_ga.llm.embedded import PROMPT_SETTINGS, SCORE_HEAD, adapter_folder, adapter_prompt, cache_root
from agents.cog_ga.memory import MemoryStream, optimal_distance
from agents.cog_ga.mentions import MentionFinder
from agents.cog_ga.planner import Planner, PlannerWeights
from agents.cog_ga.planner_llm import ModelPlanner, PlannerInputs, here_text, stop_text
from agents.cog_ga.reading import load_reader, reading_file

REFLECTION_MODES = ("frozen", "online", "off")
PLANNERS = ("model", "rules")
DEFAULT_ROOMS = "learned"  # the describer's room inference unless --agent-kwargs names one (shipped December 22nd)
DEFAULT_READING = "learned"  # the instruction reading fitted on train (agents/cog_ga/reading.py)
DEFAULT_VISITED_OFFSET = -1.0  # the LLM planner's score offset for waypoints marked visited (shipped December 24th)


def default_memory_path() -> Path:
    """The reflection memory shipped with the package (learned on the train split)."""
    return Path(str(resources.files("agents.cog_ga") / "data" / "memory.json"))


def memory_path(memory: str | None) -> Path | None:
    """Where a ``memory`` option points: 'default' = the shipped memory, a path, None = none."""
    return default_memory_path() if memory == "default" else (Path(memory) if memory else None)


class CogGAAgent(AgentBase):
    """The Cog-GA policy (see the module docstring)."""

    @staticmethod
    def weight_files(kwargs: dict) -> list[Path]:
        """The files behind these options' decisions: the planner adapter (embedded model) and the
        reflection memory unless reflection is "off" (for ``runner`` to tell a resumed run whether
        they changed)."""
        out = []
        folder = adapter_folder(kwargs.get("adapter", "default"))
        if kwargs.get("planner", "model") == "model" and kwargs.get("llm", "embedded") == "embedded" and folder:
            out += [folder / "adapter_model.safetensors", folder / SCORE_HEAD, folder / PROMPT_SETTINGS]
        memory = memory_path(kwargs.get("memory", "default")) if kwargs.get("reflection", "frozen") != "off" else None
        rooms = kwargs.get("rooms", DEFAULT_ROOMS)
        if rooms != "prior":
            from agents.cog_ga.room_model import ROOM_MODEL

            out.append(ROOM_MODEL if rooms == "learned" else Path(rooms))
        reading = reading_file(kwargs.get("reading", DEFAULT_READING))
        return out + ([reading] if reading else []) + ([memory] if memory else [])

    def __init__(self, llm: str = "embedded", reflection: str = "frozen", memory: str | None = "default",
                 memory_out: str | None = None, rationalization: bool = True, cognitive_map: bool = True,
                 planner: str = "model", adapter: str | None = "default", fusion: str = "auto",
                 rationalize_with_llm: str | bool = "auto", cache: str | None = "default",
                 embedder: str = "minilm", weights: dict | None = None, stop_distance: float = 1.8,
                 max_steps: int = 15, trace: bool = True, llm_prompt: str = "short", llm_options: dict | None = None,
                 colors: str = "rendered", history_len: int = 2, stop_line: str = "auto",
                 candidate_line: str = "auto", rooms: str = DEFAULT_ROOMS, reading: str = DEFAULT_READING,
                 visited_offset: float = DEFAULT_VISITED_OFFSET, stop_offset: float = 0.0, seed: int = 0) -> None:
        """Build the agent; every option is a plain JSON value so ``--agent-kwargs`` can set it.

        ``planner``: "model" (the LLM's answer is the action) or "rules" (the fused baseline).
        ``adapter``: the LoRA planner adapter for the embedded model ("default" = shipped, a
        folder, or None = the base model); only with ``planner="model"`` and ``llm="embedded"``.
        ``stop_line``: how the STOP option reads: "place" ("STOP: Is kitchen, the fridge 1.2 m
        away"), "step" (also which step: "STOP: step 2 of 3, Is ..."), "room" (also whether it is the step's
        room: "STOP: Is hallway, not the step's kitchen, ..."), "room_named" (that mark only when the step's
        own words name the room) or "auto" (the one the
        embedded adapter was trained with, its prompt.json; else "place").
        ``candidate_line``: "plain" ("In Left Front, See ..."), "distance" (also the waypoint's
        metres and the step's target object's depth: "In Left Front 2.1 m, See fridge 2.4 m, ...")
        or "auto" (the adapter's prompt.json; else "plain").
        ``rooms``: the describer's room inference, "prior" (P(object | room) counted on train),
        "learned" (the default: the room classifier fitted on train, ``scripts/fit_room_model.py``) or a model file.
        ``reading``: how the instruction is read: "learned" (the default: the goal object, the rooms to
        leave and extra synonyms fitted on train, ``scripts/fit_reading.py``), "prototypes" (the
        last object named is the goal; leaving read against English prototypes) or a reader file.
        ``visited_offset``: added to the LLM's score of each waypoint the cognitive map marks visited
        (``planner="model"``, backends that score every option; 0 = the model's scores as they are);
        ``stop_offset``: added to STOP's, beside the offset the score head carries (0 = the head's own).
        """
        if reflection not in REFLECTION_MODES:
            raise ValueError(f"reflection must be one of {REFLECTION_MODES}, got {reflection!r}.")
        if planner not in PLANNERS:
            raise ValueError(f"planner must be one of {PLANNERS}, got {planner!r}.")
        if stop_line not in ("auto", *prompts.STOP_LINES):
            raise ValueError(f"stop_line must be 'auto' or one of {prompts.STOP_LINES}, got {stop_line!r}.")
        if candidate_line not in ("auto", *prompts.CANDIDATE_LINES):
            raise ValueError(f"candidate_line must be 'auto' or one of {prompts.CANDIDATE_LINES}, got {candidate_line!r}.")
        trained = adapter_prompt(adapter_folder(adapter)) if planner == "model" and llm == "embedded" else {}
        off = {"cognitive_map": not cognitive_map, "reflection": reflection == "off", "rationalization": not rationalization}
        if trained.get("ablate") in off and not off[trained["ablate"]]:
            raise ValueError(f"the adapter {adapter!r} was trained without {trained['ablate']} (its prompt.json says "
                             f"ablate={trained['ablate']!r}); run it with that component off, as scripts.cog_ga_ablation "
                             f"--variant-adapters does, or use an adapter trained on the full prompt.")
        self.stop_line = trained.get("stop_line", "place") if stop_line == "auto" else stop_line
        self.candidate_line = trained.get("candidate_line", "plain") if candidate_line == "auto" else candidate_line
        cache_path = cache_root() / "prompt_cache.sqlite" if cache == "default" else cache
        opts = dict(llm_options or {})
        if planner == "model" and llm == "embedded":
            opts.setdefault("adapter", adapter)
            opts.setdefault("choice_mode", "planner")  # the adapter's own: its score head, else index
        self.llm = make_llm(llm, cache=cache_path, **opts)
        small = llm in ("embedded", "scripted")
        self.planner_kind = planner
        self.fusion = ("fused" if small else "llm") if fusion == "auto" else fusion
        rw = (not small) if rationalize_with_llm == "auto" else bool(rationalize_with_llm)
        self.embedder = make_embedder(embedder)
        self.describer = SemanticDescriber(colors=colors, rooms=rooms)
        self.processor = InstructionProcessor(self.llm, rationalize_with_llm=rw, split_with_llm=not small,
                                              rationalization=rationalization,
                                              finder=MentionFinder(self.embedder, reader=load_reader(reading)))
        unknown = set(weights or {}) - set(PlannerWeights.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown planner weight(s) {sorted(unknown)}; valid: {sorted(PlannerWeights.__dataclass_fields__)}")
        rules_llm = None if planner == "model" else self.llm  # the model planner's fallback needs no LLM
        self.planner = Planner(rules_llm, self.embedder, "fused" if planner == "model" else self.fusion,
                               PlannerWeights(**(weights or {})), stop_distance, llm_prompt)
        self.model_planner = (ModelPlanner(self.llm, fallback=self.planner, visited_offset=visited_offset,
                                           stop_offset=stop_offset)
                              if planner == "model" else None)
        self.reflection, self.rationalization, self.use_map = reflection, rationalization, cognitive_map
        self.reflect_online = reflection == "online"  # online reflection reads the reference path
        self.privileged = self.reflect_online  # the runner hands privileged info only to agents that declare it
        self.max_steps, self.trace_on, self.history_len = max_steps, trace, history_len
        self.memory_out = Path(memory_out) if memory_out else None
        self.memory = self._load_memory(memory)
        self._trace: list[dict] = []
        self.map = CognitiveMap()
        self._warned_semantics = False  # one warning per agent for views without semantics

    def _load_memory(self, memory: str | None) -> MemoryStream | None:
        if self.reflection == "off":
            return None
        path = memory_path(memory)
        if path is not None and path.exists():
            return MemoryStream.load(path, self.embedder, read_only=self.reflection == "frozen")
        if self.reflection == "frozen" and memory not in (None, "default"):
            raise FileNotFoundError(f"no reflection memory at {path}; train one with scripts/train_cog_ga_memory.py.")
        return MemoryStream(self.embedder, read_only=self.reflection == "frozen")

    # ------------------------------------------------------------------ episode
    def reset(self, obs: dict, info: dict) -> None:
        """New episode: split the instruction, start the map, reset the per-episode counts."""
        self.llm.reset_stats()
        self.planner.fallbacks = 0
        if self.model_planner is not None:
            self.model_planner.unreadable = 0
        self.processor.split_fallbacks = 0
        self._instruction = obs["instruction"]
        self.processor.split(self._instruction)
        self.map = CognitiveMap()
        semantic = obs.get("semantic")
        if semantic is not None and not np.any(semantic) and not self._warned_semantics:
            warnings.warn("cog-ga: the semantic views are all void (id 0), so the describer sees no "
                          "objects or rooms: the scene carries no semantics (a mesh scene without "
                          "<scan>_semantic.ply and <scan>.house) or the env does not render.",
                          stacklevel=2)
            self._warned_semantics = True
        here = self.describer.describe_here(obs)
        self.map.add_place(here.room, here.categories[:6])
        self._t = 0
        self._trace = []
        self._reference = np.asarray(info.get("reference_path", []), float) if self.reflect_online else None
        self._positions = [np.asarray(info["agent_pose"][:2])] if self.reflect_online else []
        self._pending_reflection = None

    def act(self, obs: dict, info: dict | None = None) -> int:
        """One Cog-GA step: :meth:`prepare`, :meth:`decide`, :meth:`commit` the decided action."""
        step = self.prepare(obs, info)
        return self.commit(step, self.decide(step))

    def prepare(self, obs: dict, info: dict | None = None) -> dict:
        """Describe, update the map, advance and rationalize the sub-instruction, recall memories."""
        here = self.describer.describe_here(obs)
        descs = self.describer.describe(obs, here)
        if self._t > 0:
            self.map.add_place(here.room, here.categories[:6])
            self.map.link_last_move()
        if self.reflect_online and info is not None:
            self._positions.append(np.asarray(info["agent_pose"][:2]))
            self._reflect_on_last_move()
        proc = self.processor
        advanced = 0
        while proc.is_complete(here.room, descs, here.object_depth) and proc.advance():
            advanced += 1
        sub = proc.current
        if self.rationalization:
            proc.rationalize(descs)
        else:
            sub.current = sub.text
        self.map.add_candidates(descs)
        memories = self._recall(sub)
        revisit = np.array([self.map.visit_proximity(d.heading, d.distance) for d in descs]) if self.use_map else None
        return {"descs": descs, "here": here, "sub": sub, "advanced": advanced, "memories": memories,
                "revisit": revisit, "info": info}

    def planner_inputs(self, step: dict) -> PlannerInputs:
        """The LLM planner's prompt sections for this step (ablated ones set to None)."""
        sub, proc = step["sub"], self.processor
        return PlannerInputs(
            self._instruction, sub, sub.current, proc.i + 1, len(proc.subs), step["descs"],
            here_text(step["here"].room, step["here"].object_depth),
            history=self.map.history_chain(last=self.history_len, max_objects=3) if self.use_map else None,
            observations=self.map.observation_chain_short(limit=self.history_len) if self.use_map else None,
            memories=step["memories"][:1] if self.memory is not None else None,
            visited=[bool(v > 0.5) for v in step["revisit"]] if self.use_map else None,
            stop=self._stop_text(step, proc.i + 1, len(proc.subs)), candidate_line=self.candidate_line)

    def _stop_text(self, step: dict, k: int, n: int) -> str:
        text = stop_text(step["here"].room, step["here"].object_depth, step["sub"].what or "")
        if self.stop_line in ("room", "room_named"):
            sub = step["sub"]
            return prompts.stop_with_room(text, sub.where if self.stop_line == "room" or sub.where_named else "")
        return prompts.stop_with_step(text, k, n) if self.stop_line == "step" else text

    def rules_args(self, step: dict) -> dict:
        """The rules planner's arguments for a prepared step (the baseline, the fallback, DAgger)."""
        return dict(instruction=self._instruction, sub=step["sub"], descriptions=step["descs"],
                    here_room=step["here"].room, object_depth=step["here"].object_depth,
                    history=self.map.history_chain() if self.use_map else "(not kept)",
                    observations=self.map.observation_chain() if self.use_map else "(not kept)",
                    memories=step["memories"], revisit=step["revisit"],
                    memory_values=self._memory_values(step["sub"], step["descs"]),
                    force_stop=self._t >= self.max_steps - 1)

    def decide(self, step: dict):
        """The planner's :class:`~agents.cog_ga.planner.Decision` for a prepared step."""
        if self.model_planner is None:
            return self.planner.decide(**self.rules_args(step))
        if not step["descs"]:
            from agents.cog_ga.planner import Decision

            return Decision(0, "no candidate", "", ["STOP"])
        step["inputs"] = self.planner_inputs(step)
        return self.model_planner.decide(step["inputs"], lambda: self.rules_args(step))

    def commit(self, step: dict, decision, action: int | None = None) -> int:
        """Record the move (``action`` overrides the decision, e.g. a DAgger teacher's) and return it."""
        action = decision.action if action is None else int(action)
        descs, sub, info = step["descs"], step["sub"], step["info"]
        chosen = next((d for d in descs if d.index + 1 == action), None)
        if self.reflect_online and info is not None:
            self._reflect_now(sub, chosen, info)
        if chosen is not None:
            self.map.move(chosen.heading, chosen.distance, chosen.index)
        sub.steps += 1
        if self.memory is not None:
            self.memory.tick()
        if self.trace_on:
            self._trace.append({"step": self._t, "sub_index": self.processor.i, "sub_instruction": sub.text,
                                "rationalized": sub.current, "guidance": sub.guidance(), "here": step["here"].room,
                                "advanced": step["advanced"], "descriptions": [d.text(True) for d in descs],
                                "memories": step["memories"], **decision.as_dict(), "choice": action})
        self._t += 1
        return int(action)

    # ------------------------------------------------------------------ reflection
    @staticmethod
    def _goal_text(sub) -> str:
        parts = [f"leave the {sub.leave}" if sub.leave else "", f"go to the {sub.where}" if sub.where else "",
                 f"find the {sub.what}" if sub.what else ""]
        return ", ".join(p for p in parts if p) or sub.text

    @staticmethod
    def _choice_text(d) -> str:
        if d is None:
            return "STOP"
        see = ", ".join(d.categories[:3]) or "nothing"
        return f"a waypoint that Is {d.room}, See {see}"

    def _recall(self, sub) -> list[str]:
        """The texts of the memories nearest the current step's goal (the prompt's memory section)."""
        if self.memory is None or not len(self.memory):
            return []
        query = prompts.REFLECTION_KEY.format(goal=self._goal_text(sub), choice="")
        return [m.text for m, _ in self.memory.retrieve(query, k=3, min_similarity=0.5)]

    def _memory_values(self, sub, descs) -> np.ndarray | None:
        """Each candidate's value from the memories (the rules planner's feature; it encodes one key
        per candidate, so it is computed only where the rules decide)."""
        if self.memory is None or not len(self.memory):
            return None
        goal = self._goal_text(sub)
        return self.memory.option_values([prompts.REFLECTION_KEY.format(goal=goal, choice=self._choice_text(d))
                                          for d in descs])

    def _reflect_now(self, sub, chosen, info: dict) -> None:
        """STOP is judged at once; a move is judged at the next step from where it led."""
        if chosen is None:
            ok = info.get("distance_to_goal", np.inf) < 3.0
            self._write(sub, None, 1.0 if ok else -1.0, 0.0 if ok else 2 * self.memory.delta)
            self._pending_reflection = None
        else:
            j = self._ref_index(self._positions[-1])
            self._pending_reflection = (sub, chosen, j)

    def _reflect_on_last_move(self) -> None:
        if self._pending_reflection is None or self._reference is None or self.memory is None:
            return
        sub, chosen, j_before = self._pending_reflection
        path = np.asarray(self._positions)
        d_m = optimal_distance(path[-2:], self._reference)
        progressed = self._ref_index(path[-1]) > j_before
        self._write(sub, chosen, 1.0 if (d_m < self.memory.delta and progressed) else -1.0, d_m)
        self._pending_reflection = None

    def _ref_index(self, xy: np.ndarray) -> int:
        return int(np.argmin(np.linalg.norm(self._reference - xy, axis=1)))

    def _write(self, sub, chosen, value: float, d_m: float) -> None:
        if self.memory is None:
            return
        goal, choice = self._goal_text(sub), self._choice_text(chosen)
        outcome = "kept me on the right path" if value > 0 else "led me off the right path"
        self.memory.add(prompts.REFLECTION.format(goal=goal, choice=choice, outcome=outcome, d_m=d_m),
                        prompts.REFLECTION_KEY.format(goal=goal, choice=choice), value, d_m)

    # ------------------------------------------------------------------ reporting
    def episode_stats(self) -> dict:
        """Per-episode LLM counts (merged into the evaluation record); saves an online memory."""
        s = self.llm.stats.as_dict()
        s.update(planner_fallbacks=self.planner.fallbacks, split_fallbacks=self.processor.split_fallbacks,
                 reflection=self.reflection, memories=len(self.memory) if self.memory is not None else 0,
                 planner=self.planner_kind,
                 unreadable_answers=self.model_planner.unreadable if self.model_planner is not None else 0)
        if self.reflection == "online" and self.memory_out is not None and self.memory is not None:
            self.memory.save(self.memory_out)
        return s

    def episode_trace(self) -> dict:
        """Prompts, answers and choices of the episode, plus the cognitive map."""
        return {"instruction": self._instruction, "llm": self.llm.name, "planner": self.planner_kind,
                "fusion": self.fusion if self.model_planner is None else None,
                "sub_instructions": [s.text for s in self.processor.subs],
                "steps": self._trace, "cognitive_map": self.map.to_dict()}


class CogGARulesAgent(CogGAAgent):
    """The rules baseline ``cog-ga-rules``: hand-weighted fusion of grounded features, a weighted
    LLM option score and a STOP rule (the agent ``cog-ga`` was before the planner adapter)."""

    @staticmethod
    def weight_files(kwargs: dict) -> list[Path]:
        """As :meth:`CogGAAgent.weight_files` with ``planner`` defaulting to "rules"."""
        return CogGAAgent.weight_files({"planner": "rules", **kwargs})

    def __init__(self, planner: str = "rules", **kw) -> None:
        """Same options as :class:`CogGAAgent`; ``planner`` defaults to "rules"."""
        super().__init__(planner=planner, **kw)
