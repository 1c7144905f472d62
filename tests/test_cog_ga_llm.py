"""LLM backends: counting, prompt cache, parsing, the OpenAI-compatible path against a loopback server."""

from __future__ import annotations

from pathlib import Path

import pytest

from agents.cog_ga.llm import PromptCache, make_llm
from agents.cog_ga.llm.parsing import parse_choice, parse_index


def test_parse_index_json_then_regex_then_none():
    assert parse_index('sure: {"index": 2}', 4) == 2
    assert parse_index("I pick option 3 because", 4) == 3
    assert parse_index('{"index": 9} or 1', 4) == 1  # out of range JSON, regex finds 1
    assert parse_index("no idea", 4) is None
    assert parse_index("I will STOP here", 4, stop_index=0) == 0


def test_parse_choice_reads_an_options_own_text_after_json_and_numbers():
    options = ["STOP", "In Left, See sofa, Is living room", "In Left, See sofa, Is living room", "In Right, See bed"]
    assert parse_choice('{"index": 3}', options) == 3 and parse_choice("option 2: In Right", options) == 2
    assert parse_choice("STOP.", options) == 0 and parse_choice("i would stop", options) == 0
    assert parse_choice("Go: in right, see bed", options) == 3  # whole words, any case
    assert parse_choice("In Left, See sofa, Is living room", options) == 1  # identical texts: the first
    assert parse_choice("In Left, See sofa, Is living room. STOP", options) == 1  # the longest text wins
    two = ["STOP", "In Right, See bed", "In Left, See sofa"]
    assert parse_choice("In Right, See bed or In Left, See sofa", two) is None  # two texts: ambiguous
    assert parse_choice("unstoppable", options) is None and parse_choice("", options) is None
    assert parse_choice("blah", ["STOP", "a"]) is None  # 'a' inside a word is no answer


def test_scripted_counts_calls_and_tokens():
    llm = make_llm("scripted", responses=["one two three"])
    r = llm.complete([{"role": "user", "content": "a b c d"}])
    assert r.text == "one two three"
    c = llm.choose("go to the kitchen", ["bedroom bed", "kitchen fridge", "hall"])
    assert c.index == 1
    s = llm.reset_stats()
    assert (s.llm_calls, s.prompt_tokens, s.completion_tokens) == (2, 4 + 4, 3)
    assert llm.stats.llm_calls == 0


def test_prompt_cache_makes_a_rerun_free(tmp_path):
    llm = make_llm("scripted", cache=tmp_path / "c.sqlite", responses=["first", "second"])
    msgs = [{"role": "user", "content": "split this"}]
    assert llm.complete(msgs).text == "first"
    assert llm.complete(msgs).text == "first"  # identical prompt -> cached answer, not 'second'
    llm.choose("p", ["a", "b"])
    llm.choose("p", ["a", "b"])
    assert llm.stats.llm_calls == 2 and llm.stats.cache_hits == 2
    again = make_llm("scripted", cache=tmp_path / "c.sqlite", responses=["other"])
    assert again.complete(msgs).text == "first" and again.stats.llm_calls == 0
    assert len(PromptCache(tmp_path / "c.sqlite")) == 2


def test_a_changed_answer_format_misses_the_prompt_cache(tmp_path):
    """The text a backend adds around the options is part of the key: a new format asks again."""
    llm = make_llm("scripted", cache=tmp_path / "c.sqlite", choices=[1])
    llm.choose("p", ["a", "b"])
    llm.choose_framing = lambda: "Answer with the option number."
    llm.choose("p", ["a", "b"])
    llm.choose("p", ["a", "b"])
    assert (llm.stats.llm_calls, llm.stats.cache_hits) == (2, 1)
    assert len(PromptCache(tmp_path / "c.sqlite")) == 2


def test_bad_specs_and_messages_say_what_to_do():
    with pytest.raises(ValueError, match="embedded"):
        make_llm("gpt5")
    with pytest.raises(ValueError, match="role"):
        make_llm("scripted").complete([{"content": "x"}])
    with pytest.raises(FileNotFoundError, match="not downloaded"):
        make_llm("hf:/nonexistent/model")


def test_openai_backend_real_sdk_path(fake_openai):
    fake_openai.prompt_tokens = 11
    fake_openai.answers = ["1. Exit the bedroom.\n2. Stop by the bed.", "blah", '{"index": 2}', "x", "y", "z"]
    llm = make_llm(f"openai:tiny@{fake_openai.url}", max_retries=0)
    assert llm.complete([{"role": "user", "content": "split"}]).text.startswith("1. Exit")
    c = llm.choose("where?", ["STOP", "kitchen", "bedroom"])  # 'blah' unreadable, retried, then 2
    assert c.index == 2 and llm.stats.llm_calls == 2 and llm.stats.prompt_tokens == 11 * 3
    bad = llm.choose("again?", ["STOP", "kitchen"])  # three unreadable answers: counted failure
    assert bad.index == -1 and llm.stats.parse_failures == 1
    assert fake_openai.seen[1]["model"] == "tiny" and "JSON" in fake_openai.seen[1]["messages"][0]["content"]


def test_openai_without_key_or_server_explains(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    with pytest.raises(RuntimeError, match="OPENAI_API_KEY"):
        make_llm("openai:gpt-4o-mini").complete([{"role": "user", "content": "hi"}])



def test_two_conversions_at_once_both_end_with_one_converted_folder(tmp_path, monkeypatch):
    """Two processes converting the GGUF together on a fresh machine (two cache parts started side
    by side): the other one renames its copy into place while this one is still saving; this one
    must finish and drop its own copy, not crash or delete the finished folder."""
    import os
    import subprocess
    import sys
    from types import SimpleNamespace

    from agents.cog_ga.llm import embedded

    gguf = tmp_path / "wheel" / "m.gguf"
    gguf.parent.mkdir()
    gguf.write_bytes(b"")
    monkeypatch.setenv("VLNCE_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(embedded, "gguf_path", lambda: gguf)
    out = tmp_path / "cache" / "models" / "m"
    own_pid, saves = os.getpid(), []

    def save_model(folder):
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)  # as save_pretrained: the folder, then its files
        saves.append(folder.name)
        if len(saves) == 1:  # meanwhile the other process converts from start to end
            with monkeypatch.context() as other:
                other.setattr(os, "getpid", lambda: own_pid + 1)
                assert embedded.converted_model_dir.__wrapped__() == out
        (folder / "config.json").write_text("{}")
        (folder / "model.safetensors").write_text(folder.name)

    def fake_load(*args, **kwargs):
        model = SimpleNamespace(hf_quantizer=1, config=SimpleNamespace(), save_pretrained=save_model)
        return model, SimpleNamespace(save_pretrained=lambda folder: (Path(folder) / "tokenizer.json").write_text("{}"))

    fake_load.cache_clear = lambda: None
    monkeypatch.setattr(embedded, "load_causal_lm", fake_load)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    for left in (f"m.partial-{dead.pid}", "m.partial"):  # left by killed conversions: removed
        (out.parent / left).mkdir(parents=True)
    (out.parent / f"m.partial-{os.getppid()}").mkdir()  # a live process's: kept
    assert embedded.converted_model_dir.__wrapped__() == out
    assert len(saves) == 2 and sorted(p.name for p in out.iterdir()) == ["config.json", "model.safetensors", "tokenizer.json"]
    assert (out / "model.safetensors").read_text() == f"m.partial-{own_pid + 1}"  # the first finished copy, kept
    assert sorted(p.name for p in out.parent.iterdir()) == ["m", f"m.partial-{os.getppid()}"]  # nothing else left
