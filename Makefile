# Two entry points: `make demo` and `make test`. Both create .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml setup.py setup.cfg | cksum | cut -d' ' -f1)

# DDS stays on this machine whatever the caller's environment says; the domain is the
# caller's ROS_DOMAIN_ID (ROS's default, 0, if none is set).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
# one BLAS thread per process: the nodes and Dask workers already use both cores
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: demo test lint clean

$(STAMP):
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[ros,plot,dask,test]'
	rm -f $(VENV)/.installed-*
	touch $@

demo: $(STAMP)
	$(BIN)/vmv demo

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

test: lint
	$(BIN)/pytest

clean:
	rm -rf $(VENV) build install log runs .mypy_cache .pytest_cache .ruff_cache
