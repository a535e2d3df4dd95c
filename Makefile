# symdyn: the two quick-start commands are `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint install clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/python examples/demo.py puma560

# on every core (pytest-xdist, in the test extra): each test file runs whole on one worker
# (its derivations and loaded modules are made once), the heaviest files first
# (tests/conftest.py); the workers share the compile cache on disk
test: $(STAMP)
	$(BIN)/python -m pytest -q -n auto --dist loadfile --no-loadscope-reorder

# ruff with the small rule set of pyproject.toml ([tool.ruff.lint]: real defects, no style)
lint: $(STAMP)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache

.PHONY: generated
# Regenerate the committed modules in generated/ for every bundled robot (`symdyn robots
# --names`, the one list), accepting an intended change of the code.
generated: $(STAMP)
	for robot in $$($(BIN)/symdyn robots --names); do \
		$(BIN)/symdyn emit $$robot --target all -o generated || exit 1; done
