"""Shared fixtures: small, fast env settings and a loopback stand-in for an OpenAI-compatible server."""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

SMALL = {"sensor": {"width": 32, "height": 32}}


@pytest.fixture
def small_env_kwargs() -> dict:
    """Env keywords for tiny renders."""
    return {"split": "val_unseen", "sensor": {"width": 32, "height": 32}}


@dataclass
class FakeOpenAI:
    """What the stand-in answers, and every request body it got.

    Attributes:
        url: The base URL (``http://127.0.0.1:PORT/v1``).
        answers: Answer texts, taken in order; then ``default`` every time.
        mode: "ignore" response_format/logprobs, "reject" them with HTTP 400, or "honour" logprobs.
        delay: Seconds each request waits before answering (a stalled server).
        prompt_tokens: The usage's prompt token count of each answer (3 completion tokens).
    """

    url: str = ""
    answers: list[str] = field(default_factory=list)
    default: str = "?"
    mode: str = "ignore"
    delay: float = 0.0
    prompt_tokens: int = 7
    seen: list[dict] = field(default_factory=list)

    def reply(self, body: dict) -> tuple[int, dict]:
        """(HTTP status, JSON body) for one chat-completions request."""
        self.seen.append(body)
        if self.delay:
            time.sleep(self.delay)
        if self.mode == "reject" and ("response_format" in body or "logprobs" in body):
            return 400, {"error": {"message": "unsupported parameter", "type": "invalid_request_error"}}
        text = self.answers.pop(0) if self.answers else self.default
        choice = {"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": text}}
        if self.mode == "honour" and body.get("logprobs"):
            choice["logprobs"] = {"content": [
                {"token": '{"', "logprob": 0.0, "bytes": None, "top_logprobs": []},
                {"token": "1", "logprob": -0.1, "bytes": None,
                 "top_logprobs": [{"token": "1", "logprob": -0.1, "bytes": None},
                                  {"token": "0", "logprob": -2.5, "bytes": None}]}]}
        usage = {"prompt_tokens": self.prompt_tokens, "completion_tokens": 3, "total_tokens": self.prompt_tokens + 3}
        return 200, {"id": "x", "object": "chat.completion", "created": 0, "model": body["model"],
                     "choices": [choice], "usage": usage}


class _Handler(BaseHTTPRequestHandler):
    fake: FakeOpenAI  # set on the per-fixture subclass

    def do_POST(self):  # noqa: N802 - http.server API
        code, out = self.fake.reply(json.loads(self.rfile.read(int(self.headers["Content-Length"]))))
        data = json.dumps(out).encode()
        self.send_response(code)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def log_message(self, *args):
        pass


@pytest.fixture()
def fake_openai():
    """A loopback OpenAI-compatible chat server on a free port (the real SDK talks to it)."""
    fake = FakeOpenAI()
    server = ThreadingHTTPServer(("127.0.0.1", 0), type("Handler", (_Handler,), {"fake": fake}))
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    fake.url = f"http://127.0.0.1:{server.server_port}/v1"
    yield fake
    server.shutdown()
    server.server_close()
