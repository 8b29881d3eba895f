"""Benchmark (not a test): how far prior=smollm's fast path is from the matrix products it cannot
avoid, in float32 and bfloat16, on this machine.

    python experiments/smollm_bound.py [task] [decisions] [threads]

For decisions along the oracle's trajectories (seeds 500000+, as ``bench_smollm.py``), it times the
fast path per decision and counts the tokens of its packed pass; then it times, for the same number
of tokens, only the model's linear layers (every layer's q, k, v, o, gate, up and down products on
random inputs of that shape, no attention, no norms): the floor that any exact scoring of those
tokens pays in that dtype. It prints both per decision and the floor's achieved GFLOP/s.
"""

from __future__ import annotations

import json
import sys
import time

import torch

from llmhrl.priors.smollm import Scorer, load, shipped_model


def linear_floor(model, tokens: int, dtype, reps: int = 3) -> tuple[float, int]:
    """(seconds, FLOPs) of one pass of the model's linear layers over ``tokens`` rows."""
    cfg = model.config
    h, inter, layers = cfg.hidden_size, cfg.intermediate_size, cfg.num_hidden_layers
    kv = cfg.num_key_value_heads * (h // cfg.num_attention_heads)
    shapes = [(h, h), (kv, h), (kv, h), (h, h), (inter, h), (inter, h), (h, inter)]
    ws = [[torch.randn(o, i, dtype=dtype) * 0.02 for o, i in shapes] for _ in range(layers)]
    x = torch.randn(tokens, h, dtype=dtype)
    xi = torch.randn(tokens, inter, dtype=dtype)

    def one():
        for layer in ws:
            for w in layer:
                torch.nn.functional.linear(xi if w.shape[1] == inter else x, w)

    one()
    t0 = time.perf_counter()
    for _ in range(reps):
        one()
    return (time.perf_counter() - t0) / reps, 2 * tokens * sum(o * i for o, i in shapes) * layers


def main(task: str = "unlock_reach", n: int = 10, threads: int = 2) -> dict:
    from bench_smollm import decisions

    torch.set_num_threads(threads)
    parts = decisions(task, n)
    out = {"task": task, "decisions": n, "threads": threads}
    for dtype in ("float32", "bfloat16"):
        tok, model = load(str(shipped_model()), dtype)
        scorer = Scorer(tok, model)
        scorer.fast(*parts[0])  # warm-up: the prefix cache
        before = scorer.tokens
        t0 = time.perf_counter()
        for p in parts:
            scorer.fast(*p)
        fast_s = (time.perf_counter() - t0) / n
        tokens = round((scorer.tokens - before) / n)
        floor_s, flops = linear_floor(model, tokens, getattr(torch, dtype))
        out[dtype] = {"fast_s_per_decision": round(fast_s, 3), "tokens_per_decision": tokens,
                      "linear_floor_s": round(floor_s, 3), "floor_gflops": round(flops / floor_s / 1e9, 1),
                      "fast_gflops_linear_only": round(flops / fast_s / 1e9, 1)}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    a = sys.argv[1:]
    main(a[0] if a else "unlock_reach", int(a[1]) if len(a) > 1 else 10, int(a[2]) if len(a) > 2 else 2)
