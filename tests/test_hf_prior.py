"""prior=hf with a tiny causal LM that the test builds from a config (no weights download)."""

import numpy as np
import pytest

from llmhrl.priors.base import PriorQuery
from llmhrl.runner import build
from tests.conftest import make_cfg

transformers = pytest.importorskip("transformers")


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory):
    import torch
    from tokenizers import Tokenizer, models, pre_tokenizers

    cfg = make_cfg()
    words = set()
    for e in cfg.env.prompt.examples:
        words |= set(e.goal.split()) | set(e.skill.replace(":", " ").split())
    vocab = ["<unk>", "<pad>", "Yes", "No", *sorted(words - {"Yes", "No"}), "Goal", "So", "far",
             "Question", "Should", "I", "Answer", ":", "?", ",", ".", '"']
    tok = Tokenizer(models.WordLevel({w: i for i, w in enumerate(dict.fromkeys(vocab))}, unk_token="<unk>"))
    tok.pre_tokenizer = pre_tokenizers.Sequence([pre_tokenizers.WhitespaceSplit(),
                                                 pre_tokenizers.Punctuation()])
    fast = transformers.PreTrainedTokenizerFast(tokenizer_object=tok, unk_token="<unk>", pad_token="<pad>")
    torch.manual_seed(0)
    model = transformers.GPT2LMHeadModel(transformers.GPT2Config(
        vocab_size=len(fast), n_positions=4096, n_embd=32, n_layer=2, n_head=2))
    d = tmp_path_factory.mktemp("tiny-lm")
    model.save_pretrained(d)
    fast.save_pretrained(d)
    return d


def test_hf_prior_scores_yes_against_no_in_batches(tiny_model):
    cfg = make_cfg("prior=hf", f"prior.path={tiny_model}", "prior.batch_size=7", "prior.soft=true")
    p = build.prior_provider(cfg)
    skills = tuple(build.option_env(cfg).library.descriptions)
    goal = "open the locked green door and go to the blue box"
    F = p.answer(PriorQuery(goal, "pick:green:key", skills))
    assert F.shape == (len(skills),) and np.all((F > 0) & (F < 1))
    assert len(set(np.round(F, 6))) > 1  # the answer depends on the skill asked about
    # batching (with left padding) gives the same numbers as one prompt at a time
    prompts = [p.prompts.render(goal, "pick:green:key", s, skills) for s in skills[:5]]
    one_by_one = np.concatenate([p.yes_probability([q]) for q in prompts])
    assert np.allclose(p.yes_probability(prompts), one_by_one, atol=1e-5)
    hard = build.prior_provider(make_cfg("prior=hf", f"prior.path={tiny_model}"))
    assert np.array_equal(hard.answer(PriorQuery(goal, "pick:green:key", skills)), (F > 0.5).astype(np.float32))
    assert p.name.startswith("hf(") and p.is_language_model


def test_hf_prior_needs_a_model_directory(tmp_path):
    with pytest.raises(FileNotFoundError, match="prior.path"):
        build.prior_provider(make_cfg("prior=hf", f"prior.path={tmp_path}/missing"))
