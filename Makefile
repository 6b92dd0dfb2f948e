# gantry-tau codegen. `make demo` and `make test` set up everything they need (.venv).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CC     ?= gcc
# the flags that decide what the library computes: runtime/c/cflags.txt, the one list every build
# of the library takes (its lines that begin with "-"); the warnings are this build's own
LIBRARY_CFLAGS := $(shell grep '^-' runtime/c/cflags.txt)
CFLAGS_STRICT := $(LIBRARY_CFLAGS) -Wall -Wextra -Werror -Wpedantic -Wshadow

.PHONY: venv demo test fmi-sim property regenerate check-generated lib example bench fmu dist install-check clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

## the main job: build the FMUs and co-simulate the long path (plots in build/demo/), after the
## IK, Jacobian and FK of the seed's poses and the shipped paths planned and plotted
demo: $(STAMP)
	$(BIN)/gantrytau demo

## the controller, plant and dynamic plant FMUs, FMI 2.0 and 3.0: build/fmu/GantryTau{Controller,Plant,DynamicPlant}-fmi{2,3}.fmu, and build/fmu/GantryTau.ssp
fmu: $(STAMP)
	$(BIN)/python -m gantrytau.fmu

## fmi-sim (Rust) for the tests, where cargo can build it (optional: its tests skip without it)
fmi-sim: $(STAMP)
	packaging/build_fmi_sim.sh

## the tests (pytest), including the golden check of generated/: on every core (pytest-xdist; a
## file's tests on one worker, so that a module's expensive fixture, the wheel say, is built once;
## the files in conftest.py's order, the longest first, not xdist's by number of tests)
test: $(STAMP)
	$(BIN)/pytest -q -n auto --dist loadfile --no-loadscope-reorder

## the Hypothesis property tests, long (the test suite runs them short)
property: $(STAMP)
	HYPOTHESIS_PROFILE=long $(BIN)/pytest -q -m property -p no:cacheprovider

## the sdist, and the wheel built from it (with the default machine's library and FMUs): dist/
dist: $(STAMP)
	$(BIN)/python -m build --outdir dist

## the wheel installed into a fresh venv and run from outside the checkout, without a compiler;
## then a machine generated, built with CMake and linked (CI runs it)
install-check: $(STAMP)
	./packaging/check_install.sh

## re-derive and re-emit generated/ after a geometry change
regenerate: $(STAMP)
	$(BIN)/gantrytau regenerate

## regenerate into a temporary folder and diff against the checked-in tree
check-generated: $(STAMP)
	@tmp=$$(mktemp -d) && $(BIN)/gantrytau regenerate --output $$tmp > /dev/null && \
	  diff -ru generated $$tmp -x __pycache__ && rm -rf $$tmp && echo "generated/ is up to date"

## static library + header for a real-time target, and the example program that uses it
lib: build/lib/libgantrytau.a

## the hand-written solvers (runtime/c: the translation units; gantrytau.c includes its parts,
## runtime/c/*.inc and gantrytau_internal.h) over the generated headers (generated/c)
C_RUNTIME := runtime/c/gantrytau.c runtime/c/gantrytau_path.c runtime/c/gantrytau_batch.c
C_PARTS   := $(wildcard runtime/c/*.inc runtime/c/*.h)
C_HEADERS := generated/c/gantrytau.h generated/c/gantrytau_path.h generated/c/gantrytau_batch.h \
             generated/c/gantrytau_kernels.h

build/lib/libgantrytau.a: $(C_RUNTIME) $(C_PARTS) $(C_HEADERS) runtime/c/cflags.txt
	mkdir -p build/lib
	$(CC) $(CFLAGS_STRICT) -Igenerated/c -c runtime/c/gantrytau.c -o build/lib/gantrytau.o
	$(CC) $(CFLAGS_STRICT) -Igenerated/c -c runtime/c/gantrytau_path.c -o build/lib/gantrytau_path.o
	$(CC) $(CFLAGS_STRICT) -Igenerated/c -c runtime/c/gantrytau_batch.c -o build/lib/gantrytau_batch.o
	ar rcs $@ build/lib/gantrytau.o build/lib/gantrytau_path.o build/lib/gantrytau_batch.o
	cp generated/c/gantrytau.h generated/c/gantrytau_path.h generated/c/gantrytau_batch.h build/lib/

example: build/lib/libgantrytau.a examples/ik_example.c
	$(CC) $(CFLAGS_STRICT) -Ibuild/lib examples/ik_example.c build/lib/libgantrytau.a -lm -pthread -o build/ik_example
	./build/ik_example

clean:
	rm -rf build dist

DOCS_STAMP := $(VENV)/.docs
$(DOCS_STAMP): $(STAMP)
	$(BIN)/pip install --quiet --disable-pip-version-check -e '.[test,docs]'
	touch $@

## the documentation site (mkdocs.yml, docs/): build/site, warnings as errors
.PHONY: docs
docs: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet

BENCH_STAMP := $(VENV)/.bench
$(BENCH_STAMP): $(STAMP)
	$(BIN)/pip install --quiet --disable-pip-version-check -e '.[test,bench]'
	touch $@

## speed of the generated C (medians; a benchmark, not a test), then every entry point beside its
## peers (bench/peers.py: bench/results.md and results.json, which docs/benchmarks.md includes).
## The first part's output goes to bench/results_other.txt too (docs/benchmarks.md includes it).
## The seed's way with GSL is timed where GSL is installed (gsl-config; apt-get install
## libgsl-dev), its rows skipped otherwise.
BENCH_LOG := bench/results_other.txt
# run a command, print its output and add it to $(BENCH_LOG), keeping its exit status
LOGGED = > build/bench_part.txt; status=$$?; cat build/bench_part.txt; cat build/bench_part.txt >> $(BENCH_LOG); exit $$status
bench: $(BENCH_STAMP) build/lib/libgantrytau.a bench/bench_kinematics.c bench/bench_path.c bench/bench_timing.h
	@command -v gsl-config > /dev/null || echo "make bench: GSL not found (no gsl-config): the seed's way with GSL will be skipped; apt-get install libgsl-dev to time it"
	$(CC) $(LIBRARY_CFLAGS) -Wall -Wextra -Werror -Ibuild/lib -Ibench bench/bench_kinematics.c build/lib/libgantrytau.a -lm -pthread -o build/bench_kinematics
	@echo "make bench, $$(date -u '+%Y-%m-%d %H:%M UTC'), $$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //') ($$(nproc) cores)" > $(BENCH_LOG)
	./build/bench_kinematics $(LOGGED)
	$(BIN)/python bench/emit_path_moves.py paths/long_path.toml build/long_path_moves.h
	$(CC) $(LIBRARY_CFLAGS) -Wall -Wextra -Werror -Ibuild/lib -Ibuild -Ibench bench/bench_path.c build/lib/libgantrytau.a -lm -pthread -o build/bench_path
	./build/bench_path $(LOGGED)
	$(BIN)/python bench/op_counts.py $(LOGGED)
	$(BIN)/python bench/geometry_check_time.py $(LOGGED)
	$(BIN)/python bench/stack_usage.py $(LOGGED)
	$(BIN)/python bench/run_fmu_bench.py $(LOGGED)
	@$(BIN)/python -c "import subprocess, sys, tempfile, time; t = time.perf_counter(); \
	  subprocess.run([sys.executable, '-m', 'gantrytau.cli', 'regenerate', '--output', tempfile.mkdtemp()], check=True, capture_output=True); \
	  print(f'gantrytau regenerate: {time.perf_counter() - t:.2f} s')" $(LOGGED)
	$(BIN)/python bench/peers.py

## the kinematics bench (bench/bench_kinematics.c) on a machine folder that `gantrytau generate`
## wrote, beside the default machine's in the same run: make bench-machine MACHINE=DIR. The
## folder's sources are compiled as the default's library is (the same flags, a static library);
## the two benches run in turn, BENCH_ROUNDS times each. Nothing is written to bench/.
BENCH_ROUNDS ?= 2
MACHINE_BUILD := build/bench-machine
.PHONY: bench-machine
bench-machine: build/lib/libgantrytau.a bench/bench_kinematics.c bench/bench_timing.h
	@test -f "$(MACHINE)/manifest.json" || { echo "make bench-machine MACHINE=DIR: DIR must be a machine folder (gantrytau generate)"; exit 2; }
	mkdir -p $(MACHINE_BUILD)
	for unit in gantrytau gantrytau_path gantrytau_batch; do \
	  $(CC) $(CFLAGS_STRICT) -I$(MACHINE)/include -I$(MACHINE)/src -c $(MACHINE)/src/$$unit.c -o $(MACHINE_BUILD)/$$unit.o || exit 1; done
	ar rcs $(MACHINE_BUILD)/libgantrytau.a $(MACHINE_BUILD)/gantrytau.o $(MACHINE_BUILD)/gantrytau_path.o $(MACHINE_BUILD)/gantrytau_batch.o
	$(CC) $(LIBRARY_CFLAGS) -Wall -Wextra -Werror -Ibuild/lib -Ibench bench/bench_kinematics.c build/lib/libgantrytau.a -lm -pthread -o build/bench_kinematics
	$(CC) $(LIBRARY_CFLAGS) -Wall -Wextra -Werror -I$(MACHINE)/include -Ibench bench/bench_kinematics.c $(MACHINE_BUILD)/libgantrytau.a -lm -pthread -o $(MACHINE_BUILD)/bench_kinematics
	@for round in $$(seq $(BENCH_ROUNDS)); do \
	  echo "== round $$round: the default machine"; ./build/bench_kinematics || exit 1; \
	  echo "== round $$round: $(MACHINE)"; ./$(MACHINE_BUILD)/bench_kinematics || exit 1; done

## the C fuzz harnesses under ASan and UBSan, long (the suite runs both short): the library's
## (tests/c/fuzz_kinematics.c) for FUZZ_SECONDS (300) or FUZZ_COUNT iterations, then the FMI
## entry points of all four FMUs (tests/c/fuzz_fmi.c), FMU_FUZZ_SEQUENCES call sequences each;
## FUZZ_SEED picks the sequences
FUZZ_SECONDS ?= 300
FUZZ_COUNT ?=
FUZZ_SEED ?= 1
FMU_FUZZ_SEQUENCES ?= 100000
.PHONY: fuzz
fuzz: $(STAMP) tests/c/fuzz_kinematics.c $(C_RUNTIME) $(C_PARTS) $(C_HEADERS)
	mkdir -p build
	$(CC) -std=c99 -g -O1 -Wall -Wextra -Werror -fsanitize=address,undefined -fno-sanitize-recover=all \
	  -fno-omit-frame-pointer -Igenerated/c tests/c/fuzz_kinematics.c $(C_RUNTIME) -lm -pthread -o build/fuzz_kinematics
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ./build/fuzz_kinematics $(if $(FUZZ_COUNT),$(FUZZ_COUNT),--seconds $(FUZZ_SECONDS)) $(FUZZ_SEED)
	FMU_FUZZ_SEQUENCES=$(FMU_FUZZ_SEQUENCES) FMU_FUZZ_SEED=$(FUZZ_SEED) \
	  $(BIN)/pytest -q -s tests/test_hostile_fmu.py -k fuzz -p no:cacheprovider
