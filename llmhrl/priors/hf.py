"""A causal language model in a local directory, through transformers (the ``hf`` extra).

For each skill the paper's prompt is scored in one forward pass: the next-token logits after
``Answer:`` give P(" Yes") against P(" No"). ``F = P(yes) / (P(yes) + P(no))`` in soft mode, else
``F = 1`` when "Yes" is the likelier word. Prompts are scored in batches (left padding), so one
decision costs ``ceil(skills / batch_size)`` forward passes. Nothing is downloaded: the model
and tokenizer are read with ``local_files_only``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from llmhrl.priors.base import PriorProvider, PriorQuery
from llmhrl.priors.logs import quiet_hf
from llmhrl.priors.prompts import PromptSet


class HFPrior(PriorProvider):
    def __init__(self, path: str, prompts: PromptSet, soft: bool = False, batch_size: int = 16,
                 max_length: int = 2048):
        super().__init__()
        try:
            import torch  # noqa: F401
            from transformers import AutoModelForCausalLM, AutoTokenizer
        except ImportError as e:  # pragma: no cover - transformers comes with the project
            raise RuntimeError("prior=hf needs transformers: pip install -e '.[hf]'") from e
        if not Path(path).is_dir():
            raise FileNotFoundError(f"prior.path={path} is not a directory holding a model "
                                    f"(config.json, weights and tokenizer files)")
        quiet_hf()
        self.tokenizer = AutoTokenizer.from_pretrained(path, local_files_only=True)
        self.tokenizer.padding_side = "left"
        if self.tokenizer.pad_token is None:
            self.tokenizer.pad_token = self.tokenizer.eos_token or self.tokenizer.unk_token
        self.model = AutoModelForCausalLM.from_pretrained(path, local_files_only=True).eval()
        self.prompts, self.soft = prompts, bool(soft)
        self.batch_size, self.max_length = int(batch_size), int(max_length)
        self.yes_ids = self._word_ids("Yes")
        self.no_ids = self._word_ids("No")
        self.name = f"hf({Path(path).name})"

    def _word_ids(self, word: str) -> list[int]:
        """First token ids of the answer word, with and without a leading space, both cases."""
        ids = set()
        for form in (word, " " + word, word.lower(), " " + word.lower()):
            toks = self.tokenizer(form, add_special_tokens=False)["input_ids"]
            if toks and toks[0] != self.tokenizer.unk_token_id:
                ids.add(toks[0])
        if not ids:
            raise ValueError(f"the tokenizer at prior.path cannot spell {word!r}")
        return sorted(ids)

    def yes_probability(self, prompts: list[str]) -> np.ndarray:
        """P(yes) / (P(yes) + P(no)) of the next token after each prompt."""
        import torch

        out = []
        for i in range(0, len(prompts), self.batch_size):
            self.tokenizer.truncation_side = "left"
            enc = self.tokenizer(prompts[i : i + self.batch_size], return_tensors="pt", padding=True,
                                 truncation=True, max_length=self.max_length)
            with torch.no_grad():
                logits = self.model(**enc).logits[:, -1, :].float()
            logp = torch.log_softmax(logits, dim=-1)
            yes = torch.logsumexp(logp[:, self.yes_ids], dim=-1)
            no = torch.logsumexp(logp[:, self.no_ids], dim=-1)
            out.append(torch.sigmoid(yes - no).numpy())
        return np.concatenate(out)

    def _answer(self, query: PriorQuery) -> np.ndarray:
        prompts = [self.prompts.render(query.goal, query.traj, s, query.skills, query.state)
                   for s in query.skills]
        p = self.yes_probability(prompts)
        return p if self.soft else (p > 0.5).astype(np.float32)
