# Conveniences for development; the README's two commands are ./dvf.sh demo and
# ./dvf.sh test (they need nothing but bash on a fresh machine).
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
CPP_FILES = $(shell find cpp -name '*.cpp' -o -name '*.hpp')

.PHONY: demo test install lint format stubs clean

demo:
	./dvf.sh demo

test:
	./dvf.sh test

# Set-up only (what both commands do first).
install:
	./scripts/install-deps.sh
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet ".[test,plot,export,live]"

lint: install
	command -v clang-format >/dev/null || apt-get install -y -qq clang-format
	$(PY) -m pip install --quiet ruff
	$(VENV)/bin/ruff check python tests
	$(VENV)/bin/ruff format --check python tests
	clang-format --dry-run --Werror $(CPP_FILES)

format:
	$(VENV)/bin/ruff format python tests
	clang-format -i $(CPP_FILES)

# Regenerate python/dvf_rt/core.pyi from the built module (tests/test_stub.py checks it).
stubs: install
	$(PY) -m pip install --quiet pybind11-stubgen
	$(VENV)/bin/pybind11-stubgen dvf_rt.core -o build/stubs
	cp build/stubs/dvf_rt/core.pyi python/dvf_rt/core.pyi

clean:
	rm -rf build $(VENV)
