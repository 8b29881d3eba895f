"""Lower precisions for prior=smollm's fast scoring path (a benchmark, not a test): seconds per
decision and how often each picks float32's top skill, on the same decisions, in one process.

    python experiments/smollm_precision.py [decisions per task] [threads] [task ...]

Modes: ``float32`` (the reference and the default), ``bfloat16`` and ``float16`` (the whole model
cast), ``qint8-dynamic`` (the decoder's linear layers in int8, activations quantized per call),
and ``float32+bf16-matmul`` (float32 weights and activations, oneDNN's matrix products in
bfloat16 with float32 accumulation: ``torch.backends.mkldnn.matmul.fp32_precision = "bf16"``, AMX
where the CPU has it). Decisions are taken along the oracle's trajectories on seeds 500000+ (never
training or evaluation seeds), default UnlockReach and KeyCorridor v1. The shipped answers are
float32's: another dtype is another cache identity, so a run in it asks the model everything anew.
"""

from __future__ import annotations

import copy
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_smollm import decisions  # noqa: E402

from llmhrl.priors.smollm import Scorer, load, shipped_model  # noqa: E402


def _timed(scorer: Scorer, parts) -> tuple[float, list[np.ndarray]]:
    scorer.fast(*parts[0])  # warm-up: the prefix cache, kernels
    t0 = time.perf_counter()
    out = [scorer.fast(*p) for p in parts]
    return (time.perf_counter() - t0) / len(parts), out


def _qint8(model):
    """The decoder's linear layers with int8 weights (per output channel) and int8 activations
    quantized per call (``torch.ao`` dynamic quantization, fbgemm on x86); the output layer
    stays float32 (the scorer reads its " Yes"/" No" rows)."""
    from torch.ao.quantization import default_dynamic_qconfig, per_channel_dynamic_qconfig, quantize_dynamic

    import warnings

    warnings.filterwarnings("ignore", message=".*deprecated.*")  # torch.ao's notices, once per layer
    m = copy.deepcopy(model)
    spec = {name: per_channel_dynamic_qconfig if per_channel_dynamic_qconfig else default_dynamic_qconfig
            for name, mod in m.named_modules() if isinstance(mod, torch.nn.Linear) and "lm_head" not in name}
    return quantize_dynamic(m, spec, dtype=torch.qint8)


def main(n: int = 10, threads: int = 2, tasks: tuple[str, ...] = ("unlock_reach", "key_corridor_v1")) -> list[dict]:
    torch.set_num_threads(threads)
    parts = {t: decisions(t, n) for t in tasks}
    tok, m32 = load(str(shipped_model()), "float32", "cpu")
    modes = {"float32": lambda: m32, "bfloat16": lambda: copy.deepcopy(m32).to(torch.bfloat16),
             "float16": lambda: copy.deepcopy(m32).to(torch.float16), "float32+bf16-matmul": lambda: m32,
             "qint8-dynamic": lambda: _qint8(m32)}
    ref, rows = {}, []
    for mode, model in modes.items():
        matmul = torch.backends.mkldnn.matmul
        before = matmul.fp32_precision
        matmul.fp32_precision = "bf16" if mode == "float32+bf16-matmul" else before
        try:
            scorer = Scorer(tok, model())
            for task, ps in parts.items():
                s, out = _timed(scorer, ps)
                ref.setdefault(task, out)
                same = float(np.mean([np.argmax(a) == np.argmax(b) for a, b in zip(out, ref[task])]))
                dmax = float(max(np.abs(a - b).max() for a, b in zip(out, ref[task])))
                rows.append({"mode": mode, "task": task, "decisions": len(ps), "threads": threads,
                             "s_per_decision": round(s, 3), "same_top_skill_as_float32": same,
                             "max_abs_dF": round(dmax, 4)})
                print(json.dumps(rows[-1]), flush=True)
        finally:
            matmul.fp32_precision = before
    return rows


if __name__ == "__main__":
    a = sys.argv[1:]
    main(int(a[0]) if a else 10, int(a[1]) if len(a) > 1 else 2, tuple(a[2:]) or ("unlock_reach", "key_corridor_v1"))
