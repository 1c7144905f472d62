VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: setup test demo bench dataset waypoints compare headline clean
setup:
	bash scripts/setup.sh

test: setup
	$(PY) -m pytest -q -n 2 --dist loadfile tests

# The mission in miniature: Cog-GA (embedded SmolLM2-135M: the LLM planner and the rules baseline)
# against the RL baseline (CMA) and the random / oracle bounds on the first 10 val_unseen episodes;
# prints the tables and the report path. Its own prompt cache, so a fresh runs/demo makes every
# LLM call (re-running resumes, instantly).
demo: setup
	$(PY) -m scripts.compare --agents random,oracle,cma,cog-ga-rules,cog-ga --llm embedded \
	    --agent-kwargs '{"cog-ga": {"cache": "runs/demo/prompt_cache.sqlite"}, "cog-ga-rules": {"cache": "runs/demo/prompt_cache.sqlite"}}' \
	    --split val_unseen --episodes 10 --workers 2 --resolution 64 --report-episodes 10 --report-resolution 64 \
	    --out runs/demo --quiet

bench: setup
	$(PY) scripts/benchmark_env.py

dataset: setup
	$(PY) -m scripts.make_dataset --split val_unseen --out data/val_unseen.json.gz

compare: setup
	$(PY) -m scripts.compare --agents random,forward,oracle,cma,cog-ga --llm embedded --split val_unseen --episodes 20 --workers 2 --resolution 64 --out runs/compare

# The headline: every agent on the whole test split of the benchmark (v3), run once after choices are frozen; resumable.
# The v2 headline (docs/results_test_v2.md) is the same line with --split test@v2 --out runs/headline_test_v2.
headline: setup
	OMP_NUM_THREADS=1 $(PY) -m scripts.compare --agents random,forward,oracle,cma,cma-cap-seed0=cma,cma-cap-seed1=cma,cma-cap-seed2=cma,seq2seq-seed0=cma,seq2seq-seed1=cma,seq2seq-seed2=cma,cog-ga-rules,cog-ga --llm embedded \
	    --agent-kwargs '{"cma-cap-seed0": {"checkpoint": "baselines/cma/checkpoints/cma_cap_seed0.pt"}, "cma-cap-seed1": {"checkpoint": "baselines/cma/checkpoints/cma_cap_v3_seed1.pt"}, "cma-cap-seed2": {"checkpoint": "baselines/cma/checkpoints/cma_cap_v3_seed2.pt"}, "seq2seq-seed0": {"checkpoint": "baselines/cma/checkpoints/seq2seq_seed0.pt"}, "seq2seq-seed1": {"checkpoint": "baselines/cma/checkpoints/seq2seq_seed1.pt"}, "seq2seq-seed2": {"checkpoint": "baselines/cma/checkpoints/seq2seq_seed2.pt"}}' --split test@v3 --episodes 360 --workers 2 --resolution 64 --episode-timeout 900 --report-episodes 10 --quiet --out runs/headline_test
	$(PY) -m agents.report runs/headline_test --episodes 0 --no-strips --markdown docs/results_test.md --curve "CMA WordPiece seed 0=docs/cma_capacity_wp_seed0_log.csv" --curve "CMA v3 text seed 1=docs/cma_capacity_v3_seed1_log.csv" --curve "CMA v3 text seed 2=docs/cma_capacity_v3_seed2_log.csv" --curve "CMA v1 words seed 0=docs/cma_capacity_seed0_log.csv" --curve-episodes 50

waypoints: setup
	OMP_NUM_THREADS=1 nice -n 10 $(PY) -m scripts.make_waypoint_data --split train --poses 100 --out runs/waypoint_data/train
	OMP_NUM_THREADS=1 nice -n 10 $(PY) -m scripts.train_waypoints --data runs/waypoint_data/train --epochs 24 --work runs/waypoint_train --out vlnce_gym/waypoints/checkpoints/learned.pt
	$(PY) -m scripts.eval_waypoints --predictor learned --split val_unseen --poses 30 --out runs/waypoint_eval/learned.json

clean:
	rm -rf runs .pytest_cache
