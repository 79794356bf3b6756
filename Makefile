# The project's front door. Every target first installs what is missing (scripts/install_deps.sh),
# then drives CMake in build/ (Release) with two parallel jobs.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
CLANG_FORMAT ?= clang-format
# Every C++ file under version control (the style is .clang-format's).
CXX_SOURCES = $(shell git ls-files '*.h' '*.cc' 2>/dev/null)
BLACK ?= black
FLAKE8 ?= flake8
# Every Python file under version control (black's style, pyproject.toml; flake8's checks, .flake8).
PY_SOURCES = $(shell git ls-files '*.py' 2>/dev/null)

# make sweep: SAMPLES=N overrides the definitions' sample counts; SWEEP_ARGS passes anything else
# to studies/sweep.py (e.g. SWEEP_ARGS="--scheduler tcp://HOST:8786" or "hopper_claims").
SAMPLES ?=
SWEEP_ARGS ?=

.PHONY: all deps configure build test test-fast studies studies-full sweep bench sanitize format format-check clean

all: build

deps:
	@./scripts/install_deps.sh

configure: deps
	@mkdir -p $(BUILD)
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD)/configure.log 2>&1 \
	  || { cat $(BUILD)/configure.log; exit 1; }

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

# Every test, the quick runs of every study included.
test: build
	@cd $(BUILD) && ctest -j$(JOBS) --output-on-failure

test-fast: build
	@cd $(BUILD) && ctest -j$(JOBS) --output-on-failure -L fast

# Reruns every study of the paper and writes paper/generated/ (results.json, figures, report.md).
studies: build
	@cmake --build $(BUILD) --target studies

# make studies and the runs it leaves out to stay within its time (the manifest's full_only:
# the hopper's sensitivity to its ASSUMED periodicity weight, about 200 s).
studies-full: build
	@cmake --build $(BUILD) --target studies-full

# The full uncertainty sweeps over the ASSUMED values (studies/sweeps/*.json) into
# paper/generated/sweeps/, on an embedded Dask LocalCluster (one worker per core) or a running
# cluster (SWEEP_ARGS="--scheduler tcp://HOST:PORT"). Resumable: a rerun skips the samples done.
# Then report.md is rewritten with the sweeps' section, if make studies has written its results.
sweep: build
	@OMP_NUM_THREADS=1 $$(sed -n 's/^MULTIPHASE_PYTHON:[A-Z]*=//p' $(BUILD)/CMakeCache.txt) \
	  studies/sweep.py --python-path $(BUILD)/python --out paper/generated/sweeps \
	  $(if $(SAMPLES),--samples $(SAMPLES)) $(SWEEP_ARGS)
	@if [ -f paper/generated/results.json ]; then python3 studies/report.py --results paper/generated; \
	  else echo "[sweep] report.md's sweep section is written by the next make studies (no study results yet)"; fi

bench: build
	@cmake --build $(BUILD) --target bench

# The fast tests under AddressSanitizer + UndefinedBehaviorSanitizer with Eigen's assertions on
# (no NDEBUG) and warnings as errors, in their own build tree; CMAKE_FLAGS given to make are passed on.
# Without the Python module: its tests need an interpreter with libasan preloaded, which is
# fragile, so they do not run there, and its ASan build alone took minutes of CI.
sanitize: deps
	@$(MAKE) --no-print-directory test-fast BUILD=build-sanitize \
	  CMAKE_FLAGS="$(CMAKE_FLAGS) -DMULTIPHASE_SANITIZE=ON -DMULTIPHASE_WERROR=ON -DMULTIPHASE_BUILD_BENCH=OFF -DMULTIPHASE_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo"

# Rewrites every C++ file in the style of .clang-format, every Python file in black's.
format: deps
	@$(CLANG_FORMAT) -i $(CXX_SOURCES)
	@$(BLACK) -q $(PY_SOURCES)

# Fails (and lists the files) if any C++ or Python file differs from what `make format` would
# write, or if flake8 finds anything in a Python file.
format-check: deps
	@$(CLANG_FORMAT) --dry-run -Werror $(CXX_SOURCES) 2>/dev/null || { \
	  for f in $(CXX_SOURCES); do \
	    $(CLANG_FORMAT) --dry-run -Werror $$f >/dev/null 2>&1 || echo "not formatted: $$f"; \
	  done; echo "run 'make format'"; exit 1; }
	@$(BLACK) -q --check $(PY_SOURCES) || { \
	  $(BLACK) --check $(PY_SOURCES) 2>&1 | sed -n 's/^would reformat /not formatted: /p'; \
	  echo "run 'make format'"; exit 1; }
	@$(FLAKE8) $(PY_SOURCES)

clean:
	rm -rf $(BUILD) build-sanitize paper/generated
