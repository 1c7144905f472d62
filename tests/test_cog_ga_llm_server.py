"""The OpenAI-compatible path: JSON schema + logprobs offered and dropped cleanly, budgets, no cached failures."""

from __future__ import annotations

import time

import pytest

from agents.cog_ga.llm import make_llm
from agents.cog_ga.llm.base import LLMBudgetExceeded


def test_schema_and_logprobs_sent_and_used_when_honoured(fake_openai):
    fake_openai.mode, fake_openai.answers = "honour", ['{"index": 1}']
    llm = make_llm(f"openai:m@{fake_openai.url}")
    c = llm.choose("where?", ["STOP", "kitchen", "bedroom"])
    sent = fake_openai.seen[0]
    assert sent["response_format"]["json_schema"]["schema"]["properties"]["index"]["maximum"] == 2
    assert sent["logprobs"] is True and c.index == 1
    assert c.scores[1] == pytest.approx(-0.1) and c.scores[0] == pytest.approx(-2.5) and c.scores[2] < -1e8


def test_rejected_extras_are_dropped_once_and_not_offered_again(fake_openai):
    fake_openai.mode, fake_openai.answers = "reject", ['{"index": 2}', '{"index": 0}']
    llm = make_llm(f"openai:m@{fake_openai.url}")
    assert llm.choose("where?", ["STOP", "a", "b"]).index == 2
    assert llm.choose("again?", ["STOP", "a"]).index == 0
    plain = [b for b in fake_openai.seen if "response_format" not in b and "logprobs" not in b]
    assert len(plain) == 2 and len(fake_openai.seen) <= 4  # at most two refusals, then plain requests only


def test_ignored_extras_read_from_text_and_unreadable_never_cached(fake_openai, tmp_path):
    fake_openai.answers = ["no idea", "still no", "nope", '{"index": 1}']
    llm = make_llm(f"openai:m@{fake_openai.url}", cache=tmp_path / "c.sqlite")
    bad = llm.choose("where?", ["STOP", "kitchen"])
    assert bad.index == -1 and llm.stats.parse_failures == 1 and llm.stats.retries == 2
    good = llm.choose("where?", ["STOP", "kitchen"])  # not served from the cache: asked again
    assert good.index == 1 and llm.stats.cache_hits == 0
    assert llm.choose("where?", ["STOP", "kitchen"]).index == 1 and llm.stats.cache_hits == 1


def test_stalled_server_ends_the_episode_within_the_budget(fake_openai):
    fake_openai.delay = 1.5
    llm = make_llm(f"openai:m@{fake_openai.url}", budget_s=2.0, timeout_s=1.0, max_retries=5)
    t0 = time.perf_counter()
    with pytest.raises((LLMBudgetExceeded, RuntimeError), match="budget|failed"):
        for _ in range(5):
            llm.choose("where?", ["STOP", "a"])
    assert time.perf_counter() - t0 < 10.0
    llm.reset_stats()  # a new episode starts with a fresh budget
    assert llm.stats.retries == 0 and llm.remaining_s() == 2.0


def test_retry_budget_counts_unreadable_answers(fake_openai):
    fake_openai.answers = ["x"] * 20
    llm = make_llm(f"openai:m@{fake_openai.url}", budget_retries=3)
    llm.choose("a?", ["STOP", "a"])  # two retries, then a counted failure
    with pytest.raises(LLMBudgetExceeded, match="retries"):
        llm.choose("b?", ["STOP", "a"])


def test_the_answer_format_shows_no_example_option(fake_openai):
    """The format line names no option number: SmolLM2-135M copied an example `{"index": 0}` (STOP)."""
    fake_openai.answers = ['{"index": 2}']
    assert make_llm(f"openai:m@{fake_openai.url}").choose("where?", ["STOP", "a", "b"]).index == 2
    content = fake_openai.seen[0]["messages"][0]["content"]
    assert content.endswith('Answer with JSON only: {"index": N}, where N is the number of the option you choose.')
    assert "Options:\n0: STOP\n1: a\n2: b" in content and '{"index": 0}' not in content
