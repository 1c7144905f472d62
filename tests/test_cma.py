"""Tests of the CMA baseline: policy forward on real observations, masking, BC, SB3, checkpoints."""

from __future__ import annotations

import csv
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

import vlnce_gym  # noqa: F401
from baselines.cma.agent import CMAAgent
from baselines.cma.bc import KEYS, Buffer, act, rollout, to_tensors, train_epochs
from baselines.cma.checkpoint import DEFAULT_CHECKPOINT, build_policy, load_policy, safe_load, save_policy
from baselines.cma.obs import CMAObservation, History, policy_space, preprocess
from baselines.cma.policy import MASKED_LOGIT

RES = 16
TINY = {"hidden": 32, "embed": 16, "view_dim": 32}


@pytest.fixture(scope="module")
def env():
    """A rendering train env at 16x16 (one shader compile for the module)."""
    e = gym.make("VLNCE-Waypoint-v0", split="train", render=True, max_steps=6, teacher=True,
                 sensor={"width": RES, "height": RES, "semantic": False})
    yield e
    e.close()


@pytest.fixture(scope="module")
def samples(env):
    """Teacher-labelled real policy observations from a few train episodes."""
    buf = Buffer()
    rollout(env, build_policy(RES, **TINY), [0, 60, 120], 1.0, RES, np.random.default_rng(0), buf,
            progress=False)
    return buf.arrays()


def test_forward_pass_on_real_observations(samples):
    torch.manual_seed(0)
    policy = build_policy(RES, **TINY)
    batch = to_tensors(samples)
    logits = policy.action_logits(batch)
    n = len(samples["label"])
    assert n >= 8 and logits.shape == (n, 6)
    mask = torch.as_tensor(samples["action_mask"]).bool()
    assert torch.isfinite(logits[mask]).all() and (logits[mask].abs() < 1e3).all()
    assert (logits[~mask] == MASKED_LOGIT).all()
    actions, values, log_prob = policy(batch)
    assert actions.shape == (n,) and values.shape == (n, 1) and torch.isfinite(log_prob).all()
    assert samples["rgb"].shape[1:] == (12, 3, RES, RES) and samples["rgb"].any()  # really rendered
    assert samples["instruction"][:, 0].min() > 0  # tokenized text


def test_masking_never_selects_an_invalid_action():
    torch.manual_seed(1)
    policy = build_policy(RES, **TINY)
    space = policy_space(RES, 5)
    space.seed(0)
    obs = [space.sample() for _ in range(64)]
    for o in obs:
        o["action_mask"][0] = 1  # STOP is always valid in the env
    batch = to_tensors({k: np.stack([o[k] for o in obs]) for k in KEYS})
    masks = batch["action_mask"].bool()
    assert (~masks).any()  # some candidates are masked
    with torch.no_grad():
        dist = policy.get_distribution(batch)
        for _ in range(50):
            sampled = dist.sample()
            assert masks[torch.arange(64), sampled].all()
        assert masks[torch.arange(64), dist.mode()].all()
    rng = np.random.default_rng(0)
    for o in obs[:16]:
        assert o["action_mask"][act(policy, o, deterministic=False, rng=rng)] == 1


def test_a_few_hundred_bc_steps_lower_the_loss(samples):
    torch.manual_seed(2)
    policy = build_policy(RES // 2, hidden=16, embed=8, view_dim=16)  # half-size views: fast steps
    opt = torch.optim.Adam(policy.parameters(), lr=3e-3)
    data = {k: v[:16] for k, v in samples.items()}
    data["rgb"], data["depth"] = data["rgb"][..., ::2, ::2], data["depth"][..., ::2, ::2]
    data["instruction"] = data["instruction"][:, :24]  # the GRU takes any length; shorter is faster
    assert len(data["label"]) == 16
    fit = train_epochs(policy, data, opt, 100, 8, np.random.default_rng(0), progress=False)  # 200 steps
    assert fit["first_loss"] > 1.0
    assert fit["loss"] < 0.5 * fit["first_loss"]
    assert fit["accuracy"] > 0.8


def test_sb3_ppo_learn_smoke_with_in_policy_mask(env):
    from stable_baselines3 import PPO

    from baselines.cma.policy import CMAPolicy

    class CountInvalid(gym.Wrapper):
        invalid = 0
        steps = 0

        def step(self, action):
            out = self.env.step(action)
            CountInvalid.invalid += int(out[4]["invalid_action"])
            CountInvalid.steps += 1
            return out

    wrapped = CMAObservation(CountInvalid(env), size=RES)
    model = PPO(CMAPolicy, wrapped, n_steps=32, batch_size=16, n_epochs=1, seed=0, device="cpu",
                policy_kwargs={"features_extractor_kwargs": TINY})
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(32)
    assert CountInvalid.steps >= 32 and CountInvalid.invalid == 0
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters()))
    assert callable(wrapped.action_masks) and wrapped.action_masks()[0]


def test_saved_checkpoint_reloads_to_identical_actions(tmp_path, env):
    torch.manual_seed(3)
    policy = build_policy(RES, **TINY)
    path = save_policy(policy, tmp_path / "cma.pt", {"note": "test"})
    loaded, meta = load_policy(path)
    assert meta == {"note": "test"}
    agent = CMAAgent(checkpoint=str(path))
    obs, info = env.reset(options={"episode_index": 180})
    agent.reset(obs, info)
    history = History()
    for _ in range(4):
        p = preprocess(obs, history.observation(), RES)
        a = act(policy, p)
        assert act(loaded, p) == a
        assert agent.act(obs) == a
        history.record(a, obs["candidates"])
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    with pytest.raises(ValueError, match="not a CMA checkpoint"):
        torch.save({"x": 1}, tmp_path / "bad.pt")
        load_policy(tmp_path / "bad.pt")
    with pytest.raises(FileNotFoundError, match="vlnce-train-cma"):
        load_policy(tmp_path / "missing.pt")


def test_agent_takes_raw_observations_at_any_resolution(env):
    obs, info = env.reset(options={"episode_index": 240})
    agent = CMAAgent()  # the shipped checkpoint
    assert DEFAULT_CHECKPOINT.is_file() and DEFAULT_CHECKPOINT.stat().st_size < 20e6
    for scale in (1, 3):  # 16 px and 48 px views of the same panorama
        big = dict(obs)
        big["rgb"] = obs["rgb"].repeat(scale, 1).repeat(scale, 2)
        big["depth"] = obs["depth"].repeat(scale, 1).repeat(scale, 2)
        agent.reset(big, info)
        a = agent.act(big)
        assert isinstance(a, int) and big["action_mask"][a] == 1


def test_history_dead_reckons_moves_in_the_current_frame():
    h = History()
    cands = np.array([[0.0, 2.0, 1.0], [np.pi / 2, 1.0, 1.0], [0.0, 0.0, 0.0]], np.float32)
    h.record(1, cands)           # 2 m straight ahead
    h.record(3, cands)           # invalid candidate: no move
    h.record(2, cands)           # turn left 90 degrees, 1 m
    obs = h.observation()
    assert obs[:, 5].sum() == 2
    # most recent move first: it started 1 m behind the agent (agent now faces +y of the start frame)
    np.testing.assert_allclose(obs[0, 3:5], [-1.0 / 5, 0.0], atol=1e-6)
    np.testing.assert_allclose(obs[1, 3:5], [-1.0 / 5, 2.0 / 5], atol=1e-6)  # the start point
    np.testing.assert_allclose(obs[0, :3], [1.0, 0.0, 1.0 / 3], atol=1e-6)


def test_train_script_writes_log_curve_checkpoint_and_resumes(tmp_path):
    from scripts.train_cma import main

    out, ckpt = tmp_path / "run", tmp_path / "cma.pt"
    common = ["--out", str(out), "--checkpoint", str(ckpt), "--resolution", "8", "--hidden", "16",
              "--epochs", "1", "--val-episodes", "1", "--val-start", "0", "--quiet"]
    assert main(common + ["--betas", "1", "--episodes", "1"]) == 0
    assert main(common + ["--betas", "1,0", "--episodes", "1", "--resume", "--stop-weight", "3"]) == 0
    rows = list(csv.DictReader(open(out / "log.csv")))
    assert [r["round"] for r in rows] == ["0", "1"]
    assert int(rows[1]["env_steps"]) > int(rows[0]["env_steps"]) > 0
    assert (out / "curve.png").stat().st_size > 1000 and (out / "data" / "round_1.npz").is_file()
    policy, meta = load_policy(ckpt)
    assert meta["resolution"] == 8 and policy.features_extractor.hidden == 16
    assert load_policy(out / "last.pt")[1]["args"]["stop_weight"] == 3.0
    assert [load_policy(out / "rounds" / f"round_{r}.pt")[1]["round"] for r in (0, 1)] == [0, 1]
    assert main(common + ["--betas", "1,0", "--episodes", "1,2,3"]) == 2
    assert main(common + ["--betas", "1", "--episodes", "1", "--val-split", "test"]) == 2
    assert main(common + ["--betas", "1", "--episodes", "1", "--val-split", "test@v2"]) == 2
    assert main(common + ["--betas", "1", "--episodes", "1", "--train-split", "val_unseen"]) == 2
    # the run's text version is pinned: resuming with another generator version is refused
    assert safe_load(out / "state.pt")["splits"] == ["train@v3", "val_unseen@v3"]
    assert main(common + ["--betas", "1,0,0", "--episodes", "1", "--resume", "--train-split", "train@v2"]) == 2


class _Evil:
    """Unpickling this would create the marker file (a stand-in for arbitrary code)."""

    def __init__(self, marker) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def test_crafted_pickle_checkpoint_and_state_run_nothing(tmp_path):
    """A checkpoint or training state carrying a code-running pickle is refused; its code never runs."""
    from scripts.train_cma import main

    marker = tmp_path / "pwned"
    evil = tmp_path / "evil.pt"
    torch.save({"format": "vlnce-cma-v1", "config": {}, "state_dict": {}, "meta": _Evil(marker)}, evil)
    with pytest.raises(ValueError, match="weights_only=True; nothing in it ran"):
        load_policy(evil)
    out = tmp_path / "run"
    out.mkdir()
    torch.save({"policy": _Evil(marker), "round": 0}, out / "state.pt")
    with pytest.raises(ValueError, match="nothing in it ran"):
        main(["--out", str(out), "--resolution", "8", "--hidden", "16", "--resume", "--quiet",
              "--betas", "1", "--episodes", "1", "--epochs", "1", "--val-episodes", "1"])
    assert not marker.exists()
    load_policy(DEFAULT_CHECKPOINT)  # the shipped checkpoint loads under weights_only=True


def test_shipped_seq2seq_checkpoint_is_the_attention_free_model():
    """The headline's second learned baseline: loads under weights_only=True, small, no cross attention."""
    from baselines.cma.seq2seq import Seq2SeqExtractor

    for seed in range(3):  # the three seeds of the headline
        path = DEFAULT_CHECKPOINT.with_name(f"seq2seq_seed{seed}.pt")
        assert path.is_file() and path.stat().st_size < 20e6
        policy, _ = load_policy(path)
        assert isinstance(policy.features_extractor, Seq2SeqExtractor)
        assert not any("attn" in name or "attention" in name for name, _ in policy.named_parameters())


def test_shipped_capacity_checkpoint_is_the_best_validated_round_of_its_run():
    """cma_cap_seed0.pt: the capacity run's best round by val SR, with its provenance in the file."""
    from baselines.cma.seq2seq import Seq2SeqExtractor

    path = DEFAULT_CHECKPOINT.with_name("cma_cap_seed0.pt")
    assert path.is_file() and path.stat().st_size < 20e6
    policy, meta = load_policy(path)
    assert not isinstance(policy.features_extractor, Seq2SeqExtractor)
    assert (meta["seed"], meta["round"], meta["env_steps"]) == (0, 4, 11688)
    assert meta["val_split"] == "val_unseen" and meta["val_episodes"] == list(range(200, 250))
    assert meta["val_sr"] == 0.28 and meta["resolution"] == 32


@pytest.mark.parametrize("seed", [1, 2])
def test_shipped_v3_seed_checkpoints_are_their_runs_best_validated_rounds(seed):
    """cma_cap_v3_seed{1,2}.pt: each run's best round by per-round val SR over its whole log (run past 50k env steps)."""
    path = DEFAULT_CHECKPOINT.with_name(f"cma_cap_v3_seed{seed}.pt")
    assert path.is_file() and path.stat().st_size < 20e6
    _, meta = load_policy(path)
    assert meta["seed"] == seed and meta["val_split"] == "val_unseen@v3"
    assert meta["args"]["train_split"] == "train@v3" and meta["val_episodes"] == list(range(200, 250))
    log = Path(__file__).resolve().parents[1] / "docs" / f"cma_capacity_v3_seed{seed}_log.csv"
    rows = list(csv.DictReader(log.open()))
    assert int(rows[-1]["env_steps"]) >= 50_000  # the capacity recipe, taken past 50k env steps as seed 0 was
    best = max(rows, key=lambda r: (float(r["val_sr"]), int(r["round"])))  # train.py: val_sr >= best, a tie goes to the later round
    assert (meta["round"], meta["env_steps"], meta["val_sr"]) == (
        int(best["round"]), int(best["env_steps"]), float(best["val_sr"]))


def test_killed_training_resumes_to_the_same_run(tmp_path, monkeypatch):
    """A run killed in round 1 and resumed logs the same rounds and weights as one never killed."""
    import baselines.cma.bc as bc
    from scripts.train_cma import main

    common = ["--resolution", "8", "--hidden", "16", "--epochs", "1", "--val-episodes", "1",
              "--val-start", "0", "--quiet", "--betas", "1,0", "--episodes", "2"]
    assert main(["--out", str(tmp_path / "a"), "--resume"] + common) == 0  # --resume on a fresh folder starts one
    real, calls = bc.train_epochs, []

    def dies_in_round_1(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt  # killed after round 1's rollouts were saved
        return real(*args, **kwargs)

    monkeypatch.setattr(bc, "train_epochs", dies_in_round_1)
    with pytest.raises(KeyboardInterrupt):
        main(["--out", str(tmp_path / "b")] + common)
    monkeypatch.setattr(bc, "train_epochs", real)
    assert len(list(csv.DictReader(open(tmp_path / "b" / "log.csv")))) == 1
    assert main(["--out", str(tmp_path / "b"), "--resume"] + common) == 0
    logs = [list(csv.DictReader(open(tmp_path / d / "log.csv"))) for d in ("a", "b")]
    timing = ("wall_s", "rollout_s", "fit_s", "val_s")
    strip = lambda rows: [{k: v for k, v in r.items() if k not in timing} for r in rows]  # noqa: E731
    assert len(logs[0]) == 2 and strip(logs[0]) == strip(logs[1])
    wa, wb = (torch.load(tmp_path / d / "last.pt", weights_only=True)["state_dict"] for d in ("a", "b"))
    assert all(torch.equal(wa[k], wb[k]) for k in wa)


def test_two_rollout_workers_label_the_same_kind_of_data(tmp_path):
    """--workers 2 collects every episode of the round once, labelled, and stops at --until-round."""
    from scripts.train_cma import main

    out = tmp_path / "w2"
    args = ["--out", str(out), "--resolution", "8", "--hidden", "16", "--epochs", "1", "--val-episodes", "2",
            "--val-start", "0", "--quiet", "--betas", "1,0", "--episodes", "4", "--workers", "2"]
    assert main(args + ["--until-round", "0"]) == 0
    rows = list(csv.DictReader(open(out / "log.csv")))
    assert [r["round"] for r in rows] == ["0"] and float(rows[0]["rollout_s"]) > 0
    with np.load(out / "data" / "round_0.npz") as shard:
        assert len(shard["episode_indices"]) == 4 and len(shard["label"]) == int(rows[0]["train_steps"])
        assert shard["rgb"].shape[1:] == (12, 3, 8, 8)
        assert set(np.unique(shard["label"])) <= set(range(6)) and (shard["label"] == 0).sum() <= 4  # <= 1 STOP per episode


def test_diagnose_counts_premature_stops_of_a_policy_that_always_stops(env):
    """A policy forced to STOP: one state per episode, every one a premature stop, SR = OSR = 0."""
    from baselines.cma.diagnose import diagnose

    policy = build_policy(RES, **TINY)
    with torch.no_grad():
        policy.action_net.stop[-1].bias.fill_(1e6)
    out = diagnose(policy, env, [0, 60], RES)
    assert out["states"] == 2 and out["move_states"] == 2 and out["stop_states"] == 0
    assert out["premature_stop_rate"] == 1.0 and out["move_accuracy"] == 0.0 and out["stop_recall"] is None
    assert out["sr"] == 0.0 and out["passed_goal_without_stopping"] == out["osr"]


def test_seq2seq_shares_the_loop_has_no_attention_and_round_trips(samples, tmp_path):
    """Seq2Seq: fewer parameters than the CMA, fits a small batch, saves and reloads as itself."""
    from baselines.cma.seq2seq import Seq2SeqExtractor

    torch.manual_seed(3)
    s2s, cma = build_policy(RES // 2, hidden=16, embed=8, view_dim=16, model="seq2seq"), \
        build_policy(RES // 2, hidden=16, embed=8, view_dim=16)
    count = lambda p: sum(x.numel() for x in p.parameters())  # noqa: E731
    assert isinstance(s2s.features_extractor, Seq2SeqExtractor) and count(s2s) < count(cma)
    data = {k: v[:16] for k, v in samples.items()}
    data["rgb"], data["depth"] = data["rgb"][..., ::2, ::2], data["depth"][..., ::2, ::2]
    data["instruction"] = data["instruction"][:, :24]
    fit = train_epochs(s2s, data, torch.optim.Adam(s2s.parameters(), lr=3e-3), 60, 8,
                       np.random.default_rng(0), progress=False)
    assert fit["loss"] < 0.6 * fit["first_loss"]
    path = save_policy(s2s, tmp_path / "s2s.pt")
    again, _ = load_policy(path)
    assert isinstance(again.features_extractor, Seq2SeqExtractor)
    batch = to_tensors({k: v[:4] for k, v in data.items() if k in KEYS})
    assert torch.equal(s2s.action_logits(batch), again.action_logits(batch))
    with pytest.raises(ValueError, match="unknown model"):
        build_policy(8, model="transformer")


def test_fit_probe_splits_states_into_episodes(tmp_path):
    """Episodes start where the history is empty; held-out episodes never share states with the fit."""
    from baselines.cma.fit_probe import episode_ids, load_shards

    h = np.zeros((7, 8, 6), np.float32)
    h[[1, 2, 5], 0, 5] = 1.0  # steps 1-2 continue episode 0; 3, 4 start new ones; 5 continues 4; 6 starts
    np.testing.assert_array_equal(episode_ids(h), [0, 0, 0, 1, 2, 2, 3])
    with pytest.raises(FileNotFoundError, match="round_"):
        load_shards(tmp_path)


def test_stop_weight_scales_the_loss_of_stop_states():
    """With no update (lr 0) the reported loss is the STOP-weighted mean cross-entropy."""
    from torch.nn import functional as F

    torch.manual_seed(0)
    policy = build_policy(8, hidden=16, embed=8, view_dim=16)
    space = policy_space(8, 5)
    space.seed(0)
    data = {k: np.stack([space.sample()[k] for _ in range(12)]) for k in KEYS}
    data["action_mask"][:] = 1
    data["label"] = np.array([0, 1, 2, 0, 3, 1, 0, 2, 4, 5, 1, 1])
    with torch.no_grad():
        ce = F.cross_entropy(policy.action_logits(to_tensors(data)), torch.as_tensor(data["label"]),
                             reduction="none").numpy()
    w = np.where(data["label"] == 0, 5.0, 1.0)
    opt = torch.optim.SGD(policy.parameters(), lr=0.0)
    fit = train_epochs(policy, data, opt, 1, 12, np.random.default_rng(0), progress=False, stop_weight=5.0)
    assert fit["loss"] == pytest.approx(float((ce * w).sum() / w.sum()), rel=1e-4)
    plain = train_epochs(policy, data, opt, 1, 12, np.random.default_rng(0), progress=False)
    assert plain["loss"] == pytest.approx(float(ce.mean()), rel=1e-4) and plain["loss"] != fit["loss"]


def test_instructions_become_wordpiece_ids_with_no_unknown_word():
    """Words outside the v1 generator's vocabulary get real WordPiece ids, never [UNK]."""
    from baselines.cma.obs import MAX_TOKENS, tokens, vocab_size
    from vlnce_gym import tokenizer
    from vlnce_gym.episodes.instructions import WORD_TO_ID

    text = "Saunter past the chaise longue, then linger beside the credenza near the aquarium."
    words = [w.strip(",.").lower() for w in text.split()]
    assert {"saunter", "chaise", "longue", "linger", "credenza", "aquarium"}.isdisjoint(WORD_TO_ID)  # all v1-unknown
    ids = tokens(text)
    unk = tokenizer.load_tokenizer().unk_token_id
    assert ids.shape == (MAX_TOKENS,) and ids.dtype == np.int64 and MAX_TOKENS == tokenizer.MAX_INSTRUCTION_TOKENS
    assert unk not in ids and ids.max() < vocab_size() == 30522
    assert np.array_equal(ids, tokenizer.encode_instruction(text))  # the env's TokenizeInstruction ids
    assert tokenizer.decode(ids).replace(" ,", ",").replace(" .", ".") == text.lower()  # nothing lost
    n = int((ids != 0).sum())
    assert n > len(words) and ids[n:].sum() == 0  # [CLS] pieces [SEP], then padding


def test_checkpoint_records_its_tokenizer_and_refuses_the_v1_vocabulary(tmp_path, samples):
    """A saved policy names its tokenizer and reloads to the same logits; a v1-vocabulary file is refused."""
    from baselines.cma.checkpoint import FORMAT
    from baselines.cma.obs import TOKENIZER

    torch.manual_seed(4)
    policy = build_policy(RES, **TINY)
    assert policy.features_extractor.embedding.num_embeddings == 30522
    path = save_policy(policy, tmp_path / "wp.pt")
    blob = torch.load(path, weights_only=True)
    assert blob["format"] == FORMAT and blob["tokenizer"] == TOKENIZER and blob["config"]["max_tokens"] == 128
    again, _ = load_policy(path)
    batch = to_tensors({k: v[:4] for k, v in samples.items() if k in KEYS})
    assert torch.equal(policy.action_logits(batch), again.action_logits(batch))
    old = dict(blob, format="vlnce-cma-v1")
    old.pop("tokenizer")
    torch.save(old, tmp_path / "v1.pt")
    with pytest.raises(ValueError, match=r"v1 word vocabulary .* no longer reads .* retrain it"):
        load_policy(tmp_path / "v1.pt")
    torch.save(dict(blob, tokenizer="some-other-vocab"), tmp_path / "other.pt")
    with pytest.raises(ValueError, match="tokenizer 'some-other-vocab'"):
        load_policy(tmp_path / "other.pt")


def test_minilm_init_gives_related_words_related_rows() -> None:
    """MiniLM's embeddings by PCA: synonyms are closer than unrelated words; scale and padding as documented."""
    from baselines.cma.embed_init import minilm_rows
    from baselines.cma.extractor import EMBED_INIT_STD
    from vlnce_gym import tokenizer

    rows = minilm_rows(30522, 32, EMBED_INIT_STD)
    assert rows.shape == (30522, 32) and rows.dtype == np.float32
    assert abs(float(rows.std()) - EMBED_INIT_STD) < 0.01 and not rows[0].any()
    assert np.array_equal(rows, minilm_rows(30522, 32, EMBED_INIT_STD))  # deterministic
    tok = tokenizer.load_tokenizer()

    def dist(a: str, b: str) -> float:
        ia, ib = tok.convert_tokens_to_ids([a, b])
        assert tok.unk_token_id not in (ia, ib)
        return float(np.linalg.norm(rows[ia] - rows[ib]))

    for near, far in ((("sofa", "couch"), ("sofa", "kitchen")), (("fridge", "refrigerator"), ("fridge", "stairs")),
                      (("walk", "go"), ("walk", "bathroom"))):
        assert dist(*near) < dist(*far)
    with pytest.raises(ValueError, match="MiniLM has 30522"):
        minilm_rows(102, 32, EMBED_INIT_STD)


def test_embedding_init_round_trips_through_the_checkpoint(tmp_path, monkeypatch) -> None:
    """The option is recorded, loading keeps the trained rows and never reads the MiniLM weights file."""
    from baselines.cma import embed_init
    from baselines.cma.embed_init import minilm_rows
    from baselines.cma.extractor import EMBED_INIT_STD

    policy = build_policy(RES, **TINY, embedding_init="minilm")
    weight = policy.features_extractor.embedding.weight.detach()
    assert torch.equal(weight, torch.from_numpy(minilm_rows(30522, TINY["embed"], EMBED_INIT_STD)))
    path = save_policy(policy, tmp_path / "m.pt")
    assert torch.load(path, weights_only=True)["config"]["embedding_init"] == "minilm"
    monkeypatch.setattr(embed_init, "WEIGHTS_FILE", "absent.safetensors")
    embed_init._minilm_word_embeddings.cache_clear()
    embed_init._pca_rows.cache_clear()
    again, _ = load_policy(path)
    assert again.features_extractor.embedding_init == "minilm"
    assert torch.equal(again.features_extractor.embedding.weight, weight)
    with pytest.raises(FileNotFoundError, match="absent.safetensors is missing"):
        build_policy(RES, **TINY, embedding_init="minilm")
    with pytest.raises(ValueError, match="unknown embedding_init 'glove'"):
        build_policy(RES, **TINY, embedding_init="glove")
    assert build_policy(RES, **TINY).features_extractor.embedding_init == "random"
