# dvf_rt: `make demo` runs the main job, `make test` the tests. Both set everything up
# first on a fresh Debian 12 machine: Debian packages, a virtual environment, the package.
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python

.PHONY: demo test setup deps install lint format stubs clean

demo: install
	$(VENV)/bin/dvf-rt info
	$(VENV)/bin/dvf-rt sim

test: install
	$(PY) -m pytest

setup: install

deps:
	./scripts/install-deps.sh

$(PY): | deps
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

install: deps $(PY)
	$(PY) -m pip install --quiet ".[test,plot]"

lint: install
	command -v clang-format >/dev/null || apt-get install -y -qq clang-format
	$(PY) -m pip install --quiet ruff
	$(VENV)/bin/ruff check python tests
	$(VENV)/bin/ruff format --check python tests
	clang-format --dry-run --Werror cpp/*/*.cpp cpp/include/dvf_rt/*.hpp cpp/bindings/*.hpp

format:
	$(VENV)/bin/ruff format python tests
	clang-format -i cpp/*/*.cpp cpp/include/dvf_rt/*.hpp cpp/bindings/*.hpp

# Regenerate python/dvf_rt/core.pyi from the built module (tests/test_stub.py checks it).
stubs: install
	$(PY) -m pip install --quiet pybind11-stubgen
	cd build && ../$(VENV)/bin/pybind11-stubgen dvf_rt.core -o stubs
	cp build/stubs/dvf_rt/core.pyi python/dvf_rt/core.pyi

clean:
	rm -rf build $(VENV)
