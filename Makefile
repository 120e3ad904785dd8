# RPC Ortho — set-up, tests and demo on Debian/Ubuntu.
#   make demo   install what is missing, then run the bundled example end to end
#   make test   install what is missing, then run every test (core and QGIS tiers, headless)
SHELL := /bin/bash
.DEFAULT_GOAL := help

PY_SYS   := /usr/bin/python3
VENV     := .venv
PY       := $(VENV)/bin/python
DEB_PKGS := qgis qgis-providers python3-qgis gdal-bin python3-gdal python3-numpy python3-scipy \
            python3-pyproj python3-matplotlib proj-data python3-venv python3-pip qttools5-dev-tools pyqt5-dev-tools xvfb zip
PIP_PKGS := pytest pytest-qt pytest-qgis hypothesis ruff
SUDO     := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
RUNTIME  := $(CURDIR)/.runtime
export QT_QPA_PLATFORM := offscreen
export XDG_RUNTIME_DIR := $(RUNTIME)
export PYTHONDONTWRITEBYTECODE := 1
# pyproj in a venv looks for PROJ's data under the venv (and for the `proj` program) and warns on
# import; PROJ itself uses the system folder, which we name so the demo and tests say nothing
export PROJ_DATA ?= $(patsubst %/,%,$(dir $(firstword $(wildcard /usr/share/proj/proj.db /usr/local/share/proj/proj.db))))
export DEBIAN_FRONTEND := noninteractive
PROFILE  ?= default
QGIS_PLUGINS := $(HOME)/.local/share/QGIS/QGIS3/profiles/$(PROFILE)/python/plugins

.PHONY: help deps venv test test-core test-qgis demo lint format install uninstall bench translations screenshots help-pages zip clean

help:
	@echo "make demo     - install what is missing and run the bundled example"
	@echo "make test     - install what is missing and run every test"
	@echo "make lint     - ruff check and format check"
	@echo "make install  - link this checkout into the QGIS profile '$(PROFILE)' as rpc_ortho and enable it"
	@echo "make bench    - run the benchmarks in bench/"
	@echo "make screenshots / make translations - docs/img and i18n/*.qm"
	@echo "make help-pages - the Processing algorithms' bundled help, help/en and help/hu"

deps: $(VENV)/.stamp

# Debian packages: installed only when one is missing (apt-get update first on a fresh machine).
.deps-apt:
	@missing=""; for p in $(DEB_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo ">> installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -q && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $$missing; \
	else echo ">> Debian packages present (QGIS, GDAL, numpy, scipy, pyproj)"; fi
	@touch $@

$(VENV)/.stamp: .deps-apt pyproject.toml
	@echo ">> venv $(VENV) from $(PY_SYS) --system-site-packages, test tools from PyPI: $(PIP_PKGS)"
	@[ -x $(PY) ] || $(PY_SYS) -m venv --system-site-packages $(VENV)
	@$(PY) -m pip install -q --disable-pip-version-check $(PIP_PKGS)
	@$(PY) -c "import qgis.core, osgeo, numpy, scipy, pyproj" || { echo "QGIS Python bindings not importable from $(PY)"; exit 1; }
	@touch $@

$(RUNTIME):
	@mkdir -p $@ && chmod 700 $@

test: deps $(RUNTIME)
	@echo ">> running every test (core + QGIS, offscreen)"
	$(PY) -m pytest tests

test-core: deps
	$(PY) -m pytest tests/core

test-qgis: deps $(RUNTIME)
	$(PY) -m pytest tests/qgis

demo: deps $(RUNTIME)
	@echo ">> demo: synthetic archive photo → orientation → RPCs → orthophoto (output in demo_output/)"
	$(PY) -m scripts.demo demo_output

lint: deps
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: deps
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

bench: deps
	@for b in bench/*.py; do echo ">> $$b"; $(PY) $$b || exit 1; done

install: $(RUNTIME)
	@mkdir -p $(QGIS_PLUGINS)
	@ln -sfn $(CURDIR) $(QGIS_PLUGINS)/rpc_ortho
	@echo ">> linked $(CURDIR) → $(QGIS_PLUGINS)/rpc_ortho"
	@if [ "$(PROFILE)" = default ] && /usr/bin/qgis_process.bin plugins enable rpc_ortho >/dev/null 2>&1; then \
	  echo ">> enabled rpc_ortho in profile $(PROFILE)"; \
	else echo ">> start QGIS with profile $(PROFILE) and enable RPC Ortho under Plugins ▸ Manage and Install Plugins"; fi

uninstall:
	rm -f $(QGIS_PLUGINS)/rpc_ortho

translations: .deps-apt
	@echo ">> building i18n/*.qm from i18n/*.ts"
	lrelease i18n/*.ts

help-pages: deps $(RUNTIME)
	@echo ">> the Processing algorithms' help pages from the algorithms (en, hu) → help/"
	$(PY) -m scripts.help_pages

screenshots: deps $(RUNTIME)
	@echo ">> screenshots of the docks from the real widgets (offscreen) → docs/img"
	$(PY) scripts/screenshots.py docs/img

zip:
	@rm -rf build && mkdir -p build/rpc_ortho
	@git archive HEAD | tar -x -C build/rpc_ortho
	@cd build/rpc_ortho && rm -rf tests bench .ci .venv Makefile pyproject.toml scripts
	@cd build && zip -qr rpc_ortho.zip rpc_ortho && echo "build/rpc_ortho.zip"

clean:
	rm -rf $(VENV) .deps-apt $(RUNTIME) build demo_output .pytest_cache .ruff_cache
