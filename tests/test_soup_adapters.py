"""scripts.soup_adapters: the soup, loaded by peft, carries the mean of its ingredients' weight changes."""

from __future__ import annotations

import json

import pytest
import torch
from safetensors.torch import load_file, save_file

from scripts.soup_adapters import main, soup


def _tiny_model():
    from transformers import LlamaConfig, LlamaForCausalLM

    torch.manual_seed(0)
    config = LlamaConfig(vocab_size=64, hidden_size=16, intermediate_size=32, num_hidden_layers=2,
                         num_attention_heads=2, num_key_value_heads=1)
    return LlamaForCausalLM(config)


def _adapter(folder, seed: int, rank: int = 4):
    """A LoRA adapter of the tiny model with random (non-zero) A and B, and a score head."""
    from peft import LoraConfig, get_peft_model

    model = get_peft_model(_tiny_model(), LoraConfig(r=rank, lora_alpha=2 * rank, target_modules=["q_proj", "v_proj"],
                                                     layers_to_transform=[1]))
    torch.manual_seed(seed)
    with torch.no_grad():
        for name, p in model.named_parameters():
            if "lora_" in name:
                p.copy_(torch.randn_like(p))
    model.save_pretrained(str(folder))
    save_file({"weight": torch.full((16,), float(seed)), "bias": torch.tensor(float(seed)),
               "stop_bias": torch.tensor(-1.0)}, str(folder / "score_head.safetensors"))
    (folder / "prompt.json").write_text(json.dumps({"candidate_line": "distance"}))
    return folder


def _merged_q(folder):
    from peft import PeftModel

    model = PeftModel.from_pretrained(_tiny_model(), str(folder)).merge_and_unload()
    return model.model.layers[1].self_attn.q_proj.weight.detach().clone()


def test_soup_loads_as_one_lora_with_the_mean_weight_change(tmp_path) -> None:
    folders = [_adapter(tmp_path / f"a{i}", seed=i + 1) for i in range(3)]
    assert main([str(f) for f in folders] + ["--out", str(tmp_path / "soup")]) == 0
    base = _tiny_model().model.layers[1].self_attn.q_proj.weight.detach()
    deltas = [_merged_q(f) - base for f in folders]
    souped = _merged_q(tmp_path / "soup") - base
    assert not torch.allclose(deltas[0], deltas[1])  # the ingredients differ, so the mean is not any one of them
    assert torch.allclose(souped, sum(deltas) / 3, atol=1e-5)
    head = load_file(str(tmp_path / "soup" / "score_head.safetensors"))
    assert set(head) == {"weight", "bias"}  # STOP's offset is calibrated on the soup, not averaged
    assert torch.allclose(head["weight"], torch.full((16,), 2.0)) and float(head["bias"]) == pytest.approx(2.0)
    config = json.loads((tmp_path / "soup" / "adapter_config.json").read_text())
    assert (config["r"], config["lora_alpha"]) == (12, 24)
    assert json.loads((tmp_path / "soup" / "prompt.json").read_text()) == {"candidate_line": "distance"}


def test_adapters_of_other_settings_are_refused_with_the_reason(tmp_path, capsys) -> None:
    a = _adapter(tmp_path / "a", seed=1)
    b = _adapter(tmp_path / "b", seed=2, rank=2)
    with pytest.raises(ValueError, match="differ in r "):
        soup([a, b])
    (tmp_path / "c").mkdir()
    assert main([str(a), str(tmp_path / "c"), "--out", str(tmp_path / "o")]) == 2
    assert "lacks adapter_model.safetensors" in capsys.readouterr().err
    with pytest.raises(ValueError, match="at least two"):
        soup([a])
