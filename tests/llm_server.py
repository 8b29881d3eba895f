"""A real HTTP server on loopback that speaks the OpenAI chat-completions protocol.

Its "model" is a small deterministic rule over the last question of the prompt (Yes when the
skill's color is named in the goal and the skill is not already done), so runs against it are
reproducible. Tests script failures: HTTP status codes for the next requests, a delay, garbage
answers, dropped log-probabilities. It counts requests per prompt.
"""

from __future__ import annotations

import json
import math
import re
import threading
import time
from collections import Counter
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

_BLOCK = re.compile(r"Goal: ([^\n]*)\nSo far: ([^\n]*)\n(?:Question: Should I ([^\n]*)\?\nAnswer:|"
                    r"Questions:\n(.*)\nAnswers:)\s*$", re.DOTALL)


def rule_answer(goal: str, done: str, skill: str) -> bool:
    parts = skill.split(":")
    return len(parts) == 3 and parts[1] in goal and skill not in done


class FakeLLMServer:
    def __init__(self):
        self.counts: Counter[str] = Counter()
        self.gets = 0
        self.fail_next: list[int] = []  # HTTP status codes for the next requests
        self.delay = 0.0
        self.garbage = False
        self.logprobs = True
        self.lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def _send(self, code, body):
                data = json.dumps(body).encode()
                self.send_response(code)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def do_GET(self):
                with server.lock:
                    server.gets += 1  # the preflight check's GET /models
                self._send(200, {"object": "list", "data": [{"id": "rule-model", "object": "model"}]})

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                prompt = body["messages"][-1]["content"]
                with server.lock:
                    server.counts[prompt] += 1
                    code = server.fail_next.pop(0) if server.fail_next else 200
                if server.delay:
                    time.sleep(server.delay)
                if code != 200:
                    return self._send(code, {"error": {"message": f"scripted {code}", "type": "server_error",
                                                       "code": code}})
                self._send(200, server.reply(body, prompt))

        class Server(ThreadingHTTPServer):
            def handle_error(self, request, client_address):
                pass  # clients that time out and hang up are part of the tests

        self.httpd = Server(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.port = self.httpd.server_address[1]
        self.url = f"http://127.0.0.1:{self.port}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    def reply(self, body: dict, prompt: str) -> dict:
        m = _BLOCK.search(prompt)
        logprobs = None
        if self.garbage or m is None:
            text = "Maybe, it depends on the maze."
        elif m.group(3) is not None:
            yes = rule_answer(m.group(1), m.group(2), m.group(3))
            text = "Yes" if yes else "No"
            if self.logprobs and body.get("logprobs"):
                p = 0.8 if yes else 0.3
                top = [{"token": "Yes", "logprob": math.log(p), "bytes": None},
                       {"token": "No", "logprob": math.log(1 - p), "bytes": None}]
                logprobs = {"content": [{"token": text, "logprob": top[0 if yes else 1]["logprob"],
                                         "bytes": None, "top_logprobs": top}]}
        else:
            skills = re.findall(r"^\d+\. Should I (.*)\?$", m.group(4), re.MULTILINE)
            text = "\n".join(f"{i + 1}. {'Yes' if rule_answer(m.group(1), m.group(2), s) else 'No'}"
                             for i, s in enumerate(skills))
        n_prompt = len(prompt.split())
        return {
            "id": "cmpl-test", "object": "chat.completion", "created": 0, "model": body["model"],
            "choices": [{"index": 0, "message": {"role": "assistant", "content": text},
                         "finish_reason": "stop", "logprobs": logprobs}],
            "usage": {"prompt_tokens": n_prompt, "completion_tokens": len(text.split()),
                      "total_tokens": n_prompt + len(text.split())},
        }

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop()

    def stop(self):
        self.httpd.shutdown()
        self.httpd.server_close()


if __name__ == "__main__":  # a server for manual runs: python tests/llm_server.py
    with FakeLLMServer() as s:
        print(s.url, flush=True)
        s.thread.join()
