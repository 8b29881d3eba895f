"""all-MiniLM-L6-v2 as sentence-transformers computes it, in plain torch: the wheel's tokenizer
(``tokenizers``) and weights (``safetensors``), a 6-layer BERT encoder, mean pooling over the
tokens, L2 normalization.

Why not ``SentenceTransformer(path)``: importing sentence-transformers (and through it the
transformers model zoo) took 3.4 s of a 7 s start-up here, in every run and every sweep worker
that builds ``prior=minilm``; this module imports in milliseconds once torch is loaded, and loads
the model in about 0.3 s. The embeddings are the same up to float rounding (compared with
sentence-transformers' in ``tests/test_priors.py``, within 1e-5).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import torch
from torch import nn

MAX_TOKENS = 256  # sentence_bert_config.json: max_seq_length


class _Layer(nn.Module):
    def __init__(self, d: int, heads: int, inner: int, eps: float):
        super().__init__()
        self.heads = heads
        self.q, self.k, self.v, self.o = (nn.Linear(d, d) for _ in range(4))
        self.ln1 = nn.LayerNorm(d, eps=eps)
        self.up, self.down = nn.Linear(d, inner), nn.Linear(inner, d)
        self.ln2 = nn.LayerNorm(d, eps=eps)

    def forward(self, x: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
        b, t, d = x.shape
        split = lambda y: y.view(b, t, self.heads, d // self.heads).transpose(1, 2)  # noqa: E731
        a = nn.functional.scaled_dot_product_attention(split(self.q(x)), split(self.k(x)),
                                                       split(self.v(x)), attn_mask=bias)
        x = self.ln1(x + self.o(a.transpose(1, 2).reshape(b, t, d)))
        return self.ln2(x + self.down(nn.functional.gelu(self.up(x))))


class MiniLMEncoder(nn.Module):
    """``encode(texts) -> [n, 384]`` unit vectors, as ``SentenceTransformer.encode(texts,
    normalize_embeddings=True)`` of the same model directory."""

    def __init__(self, model_dir: Path):
        super().__init__()
        from safetensors.torch import load_file
        from tokenizers import Tokenizer

        model_dir = Path(model_dir)
        cfg = json.loads((model_dir / "config.json").read_text())
        if cfg.get("model_type") != "bert" or cfg.get("hidden_act") != "gelu":
            raise ValueError(f"{model_dir}: not a BERT model with gelu ({cfg.get('model_type')})")
        d, eps = cfg["hidden_size"], cfg["layer_norm_eps"]
        self.tok = Tokenizer.from_file(str(model_dir / "tokenizer.json"))
        self.tok.enable_truncation(MAX_TOKENS)
        self.tok.enable_padding(pad_id=cfg.get("pad_token_id", 0), pad_token="[PAD]")
        self.word = nn.Embedding(cfg["vocab_size"], d)
        self.pos = nn.Embedding(cfg["max_position_embeddings"], d)
        self.token_type = nn.Embedding(cfg["type_vocab_size"], d)
        self.ln = nn.LayerNorm(d, eps=eps)
        self.layers = nn.ModuleList(_Layer(d, cfg["num_attention_heads"], cfg["intermediate_size"], eps)
                                    for _ in range(cfg["num_hidden_layers"]))
        w = load_file(str(model_dir / "model.safetensors"))
        own = {"word.weight": "embeddings.word_embeddings.weight",
               "pos.weight": "embeddings.position_embeddings.weight",
               "token_type.weight": "embeddings.token_type_embeddings.weight",
               "ln.weight": "embeddings.LayerNorm.weight", "ln.bias": "embeddings.LayerNorm.bias"}
        parts = {"q": "attention.self.query", "k": "attention.self.key", "v": "attention.self.value",
                 "o": "attention.output.dense", "ln1": "attention.output.LayerNorm",
                 "up": "intermediate.dense", "down": "output.dense", "ln2": "output.LayerNorm"}
        for i in range(len(self.layers)):
            for mine, theirs in parts.items():
                for p in ("weight", "bias"):
                    own[f"layers.{i}.{mine}.{p}"] = f"encoder.layer.{i}.{theirs}.{p}"
        self.load_state_dict({mine: w[theirs] for mine, theirs in own.items()})
        self.eval()
        self.requires_grad_(False)

    @torch.inference_mode()
    def encode(self, texts: list[str], batch_size: int = 32) -> np.ndarray:
        out = []
        order = sorted(range(len(texts)), key=lambda i: -len(texts[i]))  # batches of like length
        for i in range(0, len(texts), batch_size):
            enc = self.tok.encode_batch([texts[j] for j in order[i: i + batch_size]])
            ids = torch.tensor([e.ids for e in enc])
            mask = torch.tensor([e.attention_mask for e in enc], dtype=torch.bool)
            x = self.word(ids) + self.pos(torch.arange(ids.shape[1])) + self.token_type(torch.zeros_like(ids))
            x = self.ln(x)
            bias = torch.zeros(mask.shape, dtype=x.dtype).masked_fill_(~mask, -math.inf)[:, None, None, :]
            for layer in self.layers:
                x = layer(x, bias)
            m = mask.unsqueeze(-1).to(x.dtype)
            e = (x * m).sum(1) / m.sum(1).clamp(min=1e-9)
            out.append(nn.functional.normalize(e, p=2, dim=1))
        if not out:
            return np.zeros((0, self.word.embedding_dim), np.float32)
        return torch.cat(out)[torch.tensor(order).argsort()].numpy()
