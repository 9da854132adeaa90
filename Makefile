# calib: make demo (one small case end to end), make test (everything), make bench.
PY ?= python3
JOBS ?= 2
OUT ?= out

.PHONY: setup demo test unit lint bench bench-calibration bench-diagnosis kure2021 katinas2025 ucgul2020 publish contact

# paper flows: SCALE=reduced (default, hours on 2 cores), smoke (CI, minutes: a few runs,
# 2 validation seeds on kure2021, ucgul2020 validated on tests 5 and 9: with test 11, one
# pair of each trend) or paper
# (the paper's particle counts, for a cluster; see docs/papers.md)
SCALE ?= reduced
CALIB = cd /tmp && calib
RUNJOBS ?=
# RUNFLAGS: more calib run options for every campaign, e.g. RUNFLAGS="--until 14:55" (one
# deadline for the whole chain; a --walltime counts from each command)
RUNFLAGS ?=
RJ = $(if $(RUNJOBS),--jobs $(RUNJOBS),) $(RUNFLAGS)
# MIRROR=1: each campaign's store is copied into results/$(SCALE)/<paper>/<campaign>/ after
# every finished run (calib run --mirror), where make publish puts it; the sand bin's beds,
# each shared by 14 passes, are packed there too (--mirror-beds)
MIRROR ?=
MR = $(if $(MIRROR),--mirror $(CURDIR)/results/$(SCALE)/$(1)/$(2),)
P = $(CURDIR)/cases
O = $(abspath $(OUT)/$(SCALE))
ifeq ($(SCALE),smoke)
  KURE_CASE = --case $(P)/kure2021/smoke.yaml --budget 2 --validation-replicates 2
  KURE_T3 = --case $(P)/kure2021/smoke.yaml --budget 2
  KAT_AOR = --case $(P)/katinas2025/aor_smoke.yaml --budget 3
  KAT_SB = --case $(P)/katinas2025/sandbin_smoke.yaml --budget 4 --conditions Org,N2
  KAT_NO_CHECK = 1
  UCG = --case $(P)/ucgul2020/smoke.yaml --budget 3 --validate test5,test9
else ifeq ($(SCALE),paper)
  KURE_CASE = --case $(P)/kure2021/case_paper.yaml
  KURE_T3 = --case $(P)/kure2021/case_paper.yaml
  KAT_AOR = --case $(P)/katinas2025/aor_paper.yaml
  KAT_SB = --case $(P)/katinas2025/sandbin_paper.yaml
  KAT_CHK = --case $(P)/katinas2025/aor_paper.yaml
  UCG = --case $(P)/ucgul2020/case_paper.yaml
endif

setup:
	scripts/setup.sh

# the main job end to end on a small default case: a real calibration campaign
demo: setup
	cd /tmp && calib run $(CURDIR)/cases/smoke/doe_aor.yaml --out $(abspath $(OUT))/demo

# installs the package non-editably, then runs the fast unit tests and the
# real-LIGGGHTS tests (two at a time: this machine has two cores)
test: setup
	cd /tmp && $(PY) -m pytest $(CURDIR)/tests -p no:cacheprovider -n $(JOBS) --dist loadfile --no-loadscope-reorder -q \
	    --rootdir=$(CURDIR) -o addopts="" -W ignore::DeprecationWarning --durations=15

unit:
	$(PY) -m pytest tests -q -m "not liggghts"

lint:
	ruff check calib tests bench scripts
	ruff format --check calib tests bench scripts

# figures, not timed tests: throughput and overhead, Dask against the local pool,
# calibration efficiency against ACCES and GrainLearning, the diagnosis proof, the run-time
# estimate against the committed runs
bench: setup
	cd /tmp && $(PY) $(CURDIR)/bench/pipeline_throughput.py --seeds 3
	cd /tmp && $(PY) $(CURDIR)/bench/dask_vs_local.py
	cd $(CURDIR) && $(PY) bench/estimate_accuracy.py

# calib against ACCES, GrainLearning and LHS at equal budgets (hours on 2 cores; resumes
# from results/bench/calibration/state_*.json)
bench-calibration: setup
	$(PY) -m pip install -q coexist==0.3.2 grainlearning==2.0.5
	cd $(CURDIR) && $(PY) bench/calibration_efficiency.py --problems pile_mu_r,pile_two --seeds 5 \
	    --budgets 8,16,32 --jobs $(JOBS)

bench-diagnosis: setup
	cd /tmp && $(PY) $(CURDIR)/bench/diagnosis_proof.py

kure2021:
	$(CALIB) run $(P)/kure2021/doe_table3.yaml --out $(O)/kure2021_table3 $(RJ) $(KURE_T3) --quiet \
	    $(call MR,kure2021,kure2021_table3)
	$(CALIB) run $(P)/kure2021/doe.yaml --out $(O)/kure2021 $(RJ) $(KURE_CASE) $(call MR,kure2021,kure2021)
	$(CALIB) paper kure2021 $(O)/kure2021 $(O)/kure2021_table3 --out $(O)/kure2021_comparison.md

# the AoR calibration, 15 fresh pours at its point (not in smoke: 15 runs), the 14 elements
katinas2025:
	$(CALIB) run $(P)/katinas2025/doe_aor.yaml --out $(O)/katinas2025_aor $(RJ) $(KAT_AOR) \
	    $(call MR,katinas2025,katinas2025_aor)
	$(if $(KAT_NO_CHECK),,$(CALIB) run $(P)/katinas2025/doe_aor_check.yaml --out $(O)/katinas2025_aor_check \
	    $(RJ) $(KAT_CHK) --params-from $(O)/katinas2025_aor/best.yaml $(call MR,katinas2025,katinas2025_aor_check))
	$(CALIB) run $(P)/katinas2025/doe_sandbin.yaml --out $(O)/katinas2025_sandbin $(RJ) $(KAT_SB) \
	    --params-from $(O)/katinas2025_aor/best.yaml $(call MR,katinas2025,katinas2025_sandbin) \
	    $(if $(MIRROR),--mirror-beds,)
	$(CALIB) paper katinas2025 $(O)/katinas2025_aor $(O)/katinas2025_sandbin $(O)/katinas2025_aor_check \
	    --out $(O)/katinas2025_comparison.md

ucgul2020:
	$(CALIB) run $(P)/ucgul2020/doe.yaml --out $(O)/ucgul2020 $(RJ) $(UCG) $(call MR,ucgul2020,ucgul2020)
	$(CALIB) paper ucgul2020 $(O)/ucgul2020 --out $(O)/ucgul2020_comparison.md

# copy a flow's stores (no run folders) into results/$(SCALE)/$(PAPER)/ and rebuild its
# comparison from those copies alone: make publish PAPER=kure2021 [SCALE=reduced]
PAPER ?= kure2021
publish:
	$(PY) scripts/publish_results.py $(PAPER) --scale $(SCALE) --out-root $(OUT)

# the contact law of each paper case, measured by LIGGGHTS (results/contact_law/)
contact:
	cd /tmp && for c in kure2021/case ucgul2020/case katinas2025/sandbin; do \
	  calib contact $$c --json > $(CURDIR)/results/contact_law/contact_$${c%%/*}.json || exit 1; done
