# One command to set up and run the main job, one to set up and run the tests.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

TEST_WORKERS ?= 2   # pytest-xdist workers of `make test` (one thread each); 0: one process

.PHONY: demo test test-all lint install bench clean

$(BIN)/pvhdet: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q "torch==2.14.1" "torchvision==0.29.1"
	$(BIN)/pip install -q -e ".[dev,export]"
	$(BIN)/pip install -q --no-deps "trackeval>=1.3" "tabulate>=0.9" "pycocotools>=2.0.7"  # MOT metrics, without GUI OpenCV
	touch $@

install: $(BIN)/pvhdet

demo: install        ## synthetic data, CPU training of baseline and PVH, evaluation, figures
	$(BIN)/pvhdet demo $(ARGS)

lint: install        ## ruff: lint and format check (configured in pyproject.toml)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint           ## lint, then the default (fast) test suite
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup $(ARGS)

test-all: lint      ## everything, slow tests included
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup -m "slow or not slow" $(ARGS)

bench: install
	$(BIN)/pvhdet bench $(ARGS)

clean:
	rm -rf outputs multirun
