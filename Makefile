# laughlab — two commands: `make demo` (the main job on the embedded default) and `make test`.
# Each installs what is missing first, idempotently: Debian packages, then .venv with the project.

SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SYSTEM_PACKAGES := libportaudio2 espeak-ng libespeak-ng1 xvfb pulseaudio pulseaudio-utils \
	libasound2-plugins libegl-mesa0 libgl1-mesa-dri x11-apps imagemagick fonts-dejavu-core \
	r-base-core r-cran-afex r-cran-emmeans r-cran-lme4 r-cran-lmertest r-cran-ordinal

.PHONY: demo test lint typecheck pytest system venv clean

demo: venv
	$(BIN)/laughlab demo

test: venv lint typecheck pytest

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: venv
	$(BIN)/mypy

pytest: venv
	PYTHON=$(BIN)/python bash .ci/pytest

system:
	@bash .ci/install-system $(SYSTEM_PACKAGES)

venv: system $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $@

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache .hypothesis
