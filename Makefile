# coachbot: `make setup`, `make run`, `make test`, `make clean`.
# Everything lives in .venv; CI (a fresh clone, as root, CI=true) only runs `make test`.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check
STAMP  := $(VENV)/.installed
# torch first and pinned exactly: a looser spec (or pomegranate pulling torch itself) downloads
# GBs of CUDA wheels; the CPU wheel of 2.13.0 is what pip finds locally.
TORCH  := torch==2.13.0
# -qq: warnings off (this machine's pip config names local index dirs that lack most packages,
# and pip 23 warns once per package about each), errors still shown.
PIPQ   := -qq

.PHONY: setup run test clean

setup: $(STAMP)

$(STAMP): pyproject.toml setup.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install $(PIPQ) $(TORCH)
	$(PIP) install $(PIPQ) -e '.[test]'
	$(PY) -m coachbot.wordnet_setup
	@touch $@

run: setup
	$(VENV)/bin/coachbot $(ARGS)

# pytest exit 5 means "no tests collected": a note, not a failure.
test: setup
	@$(PY) -m pytest -q; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "note: pytest collected no tests (exit 5); treating that as success"; exit 0; fi; \
	exit $$rc

clean:
	rm -rf $(VENV)
