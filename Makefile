VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: setup test demo bench dataset clean
setup:
	bash scripts/setup.sh

test: setup
	$(PY) -m pytest -q tests

demo: setup
	$(PY) -m scripts.render_episode --split val_unseen --episode 0 --agent oracle --out runs/demo
	$(PY) -m scripts.evaluate --agent random,oracle --split val_unseen --episodes 20 --out runs/demo

bench: setup
	$(PY) scripts/benchmark_env.py

dataset: setup
	$(PY) -m scripts.make_dataset --split val_unseen --out data/val_unseen.json.gz

clean:
	rm -rf runs .pytest_cache
