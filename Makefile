# Two entry points: `make run` (default bench against the emulated board) and
# `make test` (mypy over the packages, then the whole suite). Both create .venv on
# first use and reinstall only when pyproject.toml changes.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
PIP    := $(BIN)/python -m pip --disable-pip-version-check -q

.PHONY: run test bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# An editable install in setuptools' "compat" mode is a path entry in a .pth file: the
# default mode's import hook costs every process start some 15 ms.
EDITABLE := --config-settings editable_mode=compat -e

$(VENV)/.installed-run: pyproject.toml | $(BIN)/python
	$(PIP) install $(EDITABLE) .
	@touch $@

# MAVProxy, the real ground station tests/groundstation/test_gcs_mavproxy.py runs against,
# without its declared dependencies: its console needs only pymavlink, pyserial and numpy
# (installed already), not the OpenCV and VTK (some 300 MB) its map and 3D views use.
MAVPROXY := MAVProxy==1.8.75

$(VENV)/.installed-test: pyproject.toml Makefile | $(BIN)/python
	$(PIP) install $(EDITABLE) '.[test]'
	$(PIP) install --no-deps '$(MAVPROXY)'
	@touch $@ $(VENV)/.installed-run

# Byte-compiled once per change of the sources: an environment with
# PYTHONDONTWRITEBYTECODE set would otherwise compile every module at every start,
# the host's and each board process's (README, "Speed").
SOURCES := $(shell find hil firmware_model nmea -name '*.py')
$(VENV)/.compiled: $(SOURCES) | $(BIN)/python
	$(BIN)/python -m compileall -q hil firmware_model nmea
	@touch $@

# The airframe's compiled kernel (hil/dynamics/kernel.c, hil/dynamics/native.py): built
# by the C compiler in about half a second when the source, the flags or the compiler
# change, then every run opens it in a millisecond. Without a C compiler runs are as
# correct, only slower (numba's kernel or the Python one).
$(VENV)/.kernel: hil/dynamics/kernel.c hil/dynamics/native.py $(VENV)/.installed-run
	$(BIN)/python -m hil.dynamics.native || true
	@touch $@

run: $(VENV)/.installed-run $(VENV)/.compiled $(VENV)/.kernel
	$(BIN)/hil run bench.toml

test: $(VENV)/.installed-test $(VENV)/.compiled $(VENV)/.kernel
	$(BIN)/python -m mypy
	$(BIN)/python -m pytest

bench: $(VENV)/.installed-test $(VENV)/.compiled $(VENV)/.kernel
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) runs .pytest_cache
