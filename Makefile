# Set-up and the everyday jobs. Everything lives in a local .venv.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MPLBACKEND := Agg
export MUJOCO_GL ?= egl

.PHONY: run test test-slow bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[rl,dist,gpu,test]"
	touch $(STAMP)

# The main job: the walker, headless, printing its summary.
run: $(STAMP)
	$(BIN)/eco-mpc walk --controller mpc --speed 0.1 --duration 10 --seed 0

test: $(STAMP)
	$(BIN)/python -m pytest -q

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

clean:
	rm -rf $(VENV) .pytest_cache
