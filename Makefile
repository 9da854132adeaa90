# calib: make demo (one small case end to end), make test (everything), make bench.
PY ?= python3
JOBS ?= 2
OUT ?= out

.PHONY: setup demo test unit lint bench kure2021 katinas2025 ucgul2020

setup:
	scripts/setup.sh

# the main job end to end on a small default case: a real calibration campaign
demo: setup
	cd /tmp && calib run $(CURDIR)/cases/smoke/doe_aor.yaml --out $(CURDIR)/$(OUT)/demo

# installs the package non-editably, then runs the fast unit tests and the
# real-LIGGGHTS tests (two at a time: this machine has two cores)
test: setup
	cd /tmp && $(PY) -m pytest $(CURDIR)/tests -p no:cacheprovider -n $(JOBS) -q \
	    --rootdir=$(CURDIR) -o addopts="" -W ignore::DeprecationWarning

unit:
	$(PY) -m pytest tests -q -m "not liggghts"

lint:
	ruff check calib tests bench
	ruff format --check calib tests bench

bench: setup
	cd /tmp && $(PY) $(CURDIR)/bench/pipeline_throughput.py
