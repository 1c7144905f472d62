"""The planner adapter's training arithmetic over cached layers: the frozen lower decoder layers
run once per example (``lower_states``), the LoRA-adapted top layers run each epoch from those
states (``top_logits`` for the number-token answer, ``top_scores`` for option scoring). Both give
the full model's values (tests/test_cog_ga_train_planner.py)."""

from __future__ import annotations


def _llama(model):
    """The transformers causal LM under a peft wrapper (or the model itself)."""
    return model.get_base_model() if hasattr(model, "get_base_model") else model


def _run_layers(model, h, layers):
    """Run decoder ``layers`` on hidden states ``h`` (1, T, D) with causal attention."""
    import torch

    lm = _llama(model)
    pos = torch.arange(h.shape[1])[None]
    rope = lm.model.rotary_emb(h, pos)
    for layer in layers:
        h = layer(h, position_embeddings=rope, attention_mask=None, position_ids=pos)
        h = h[0] if isinstance(h, tuple) else h
    return h


def lower_states(model, ids: list[int], top: int):
    """Hidden states entering the top ``top`` decoder layers (T, D), float16: the frozen part of
    the network, run once per example and cached."""
    import torch

    lm = _llama(model)
    with torch.inference_mode():
        h = lm.model.embed_tokens(torch.tensor([ids]))
        h = _run_layers(model, h, lm.model.layers[:len(lm.model.layers) - top])
    return h[0].to(torch.float16)


def _top_hidden(model, states, top: int):
    """The model's final (normed) hidden states (T, D), running the top ``top`` layers over
    cached ``lower_states``."""
    lm = _llama(model)
    h = _run_layers(model, states[None].float(), lm.model.layers[len(lm.model.layers) - top:])
    return lm.model.norm(h)[0]


def top_logits(model, states, answers: list[int], top: int):
    """Logits of the option numbers at the answer position, from cached ``lower_states``."""
    return _llama(model).lm_head(_top_hidden(model, states, top)[-1])[answers].float()


def top_scores(model, states, positions: list[int], head: dict, top: int):
    """Option scores of the score head at the option lines' ends, from cached ``lower_states``."""
    return _top_hidden(model, states, top)[positions] @ head["weight"] + head["bias"]
