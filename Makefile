# Two commands do all the set-up on a fresh machine:
#   make demo   - install quadsym alone (no test extras) into .venv, regenerate and verify the default design's gains, certify it,
#                 fly the paper's scenarios and the fault cases in simulation, export the C controller, compile it and
#                 fly it in the loop (SIL), write out/report.md
#   make test   - install quadsym with its test extras into .venv and run the whole test suite
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# The demo's own stamp: the package and its dependencies only (the test extras, jupyter, rotorpy,
# pyarrow and dask, are most of a 1.3 GB .venv and the demo uses none of them).
DEMO_STAMP := $(VENV)/.installed-demo
OUT    ?= out

.PHONY: demo test test-fast notebooks activate bench errata clean

$(STAMP): pyproject.toml
	@echo "installing quadsym and its dependencies into $(VENV) (about a minute the first time) ..."
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]" > $(VENV)/install.log 2>&1 || (cat $(VENV)/install.log; exit 1)
	touch $(STAMP)

$(DEMO_STAMP): pyproject.toml
	@echo "installing quadsym into $(VENV) (without the test extras) ..."
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e . > $(VENV)/install-demo.log 2>&1 || (cat $(VENV)/install-demo.log; exit 1)
	touch $(DEMO_STAMP)

demo: $(DEMO_STAMP)
	mkdir -p $(OUT)
	$(BIN)/quadsym gains | tee $(OUT)/gains.txt
	$(BIN)/quadsym gains --json > $(OUT)/gains.json
	$(BIN)/python -m quadsym.verify.roots --out $(OUT)
	$(BIN)/python -m quadsym.derivations.errata --check
	$(BIN)/python -m quadsym.derivations.errata --out $(OUT)/ERRATA.md
	$(BIN)/quadsym verify --out $(OUT)/certificate --force
	$(BIN)/python -m quadsym.experiments.section8 --out $(OUT)/paper --force > /dev/null
	$(BIN)/python -m quadsym.experiments.fault_cases --out $(OUT)/faults --force > /dev/null
	$(BIN)/quadsym export-c --out $(OUT)/controller --force > /dev/null
	$(MAKE) -s -C $(OUT)/controller
	cd $(OUT)/controller && ./quadsym_sil reference_figure8.csv sil_figure8.csv
	$(BIN)/python -m quadsym.report.demo_report --out $(OUT)
	@echo "report: $(OUT)/report.md"

# pytest exits 5 when it collects no test: that fails this target like any other failure.
# On every core (pytest-xdist), a test file per worker: module fixtures are built once.
test: $(STAMP)
	$(BIN)/pytest -n auto --dist loadfile

# The edit loop: the suite without its slowest files (the demo run, notebooks, C fuzzing).
test-fast: $(STAMP)
	$(BIN)/pytest -q --ignore=tests/test_report.py --ignore=tests/test_notebooks.py --ignore=tests/test_fuzz_c.py

# Every notebook run top to bottom and written as HTML (with its outputs) under $(OUT)/notebooks.
notebooks: $(STAMP)
	mkdir -p $(OUT)/notebooks
	$(BIN)/jupyter nbconvert --to html --execute --output-dir $(OUT)/notebooks notebooks/*.ipynb
	@echo "notebooks: $(OUT)/notebooks/*.html"

# quadsym on the PATH: print the line to type (make cannot change its caller's shell).
activate: $(STAMP)
	@echo ". $(VENV)/bin/activate"

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_c_step.py
	$(BIN)/python benchmarks/bench_gains_startup.py
	$(BIN)/python benchmarks/bench_simulation.py
	$(BIN)/python benchmarks/bench_lyapunov.py
	$(BIN)/python benchmarks/bench_campaign.py

errata: $(STAMP)
	$(BIN)/python -m quadsym.derivations.errata

clean:
	rm -rf $(OUT) build *.egg-info .pytest_cache
