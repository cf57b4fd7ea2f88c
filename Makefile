# The two commands of the README:
#   make run    set up, build, run configs/quickstart.yaml
#   make test   set up, build, run the whole test suite through ctest
# Set-up installs missing Debian packages when run as root, or names them and stops.
BUILD ?= build
JOBS ?= 2
PKGS := cmake pkg-config gcc make libsuitesparse-dev libyaml-dev libcjson-dev check \
	libcairo2-dev fonts-dejavu-core python3-numpy python3-matplotlib python3-yaml snakemake
# the tests also bring up a one-node SLURM on localhost (tests/slurm.sh)
TEST_PKGS := slurmctld slurmd slurm-client munge
# the plot tools need numpy and matplotlib: Debian's python3 has them, a python3 earlier
# on PATH may not
PYTHON ?= $(shell for p in /usr/bin/python3 python3; do $$p -c 'import numpy, matplotlib, yaml' 2>/dev/null && { echo $$p; break; }; done)
CMAKE_FLAGS ?=
ifeq ($(CI),true)
CMAKE_FLAGS += -DVMFLOW_WERROR=ON
endif

.PHONY: all deps configure build run test install docs clean bench bench-accuracy plots test-sanitize fuzz valgrind

all: build

deps:
	@sh tools/deps.sh $(PKGS)

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

run: build
	$(BUILD)/vmflow run configs/quickstart.yaml -o out/quickstart --overwrite
	@echo "make run: outputs in out/quickstart/ (open out/quickstart/tissue.pvd in ParaView)"

test: build
	@sh tools/deps.sh $(TEST_PKGS)
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

install: build
	cmake --install $(BUILD)

# regenerate the plugin reference from the plugins' own schemas
docs: build
	$(BUILD)/vmflow plugins --markdown > docs/config-reference.md

clean:
	rm -rf $(BUILD)

# speed and memory figures (not part of the tests)
bench: build
	$(BUILD)/vmflow_bench

# the speed-against-accuracy chart and stability limits (docs/integrators.md), ~15 min
bench-accuracy: build
	bench/accuracy.sh $(BUILD) $(PYTHON)

# figures of one run: make plots RUN=out/channel_internal
plots:
	@test -n "$(RUN)" || { echo "usage: make plots RUN=out/DIR"; exit 2; }
	$(PYTHON) tools/plot_run.py $(RUN)

# the whole suite built with AddressSanitizer and UndefinedBehaviorSanitizer
test-sanitize: deps
	@cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Debug -DVMFLOW_ASAN=ON -DVMFLOW_UBSAN=ON >/dev/null
	@cmake --build build-sanitize -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir build-sanitize --output-on-failure -j$(JOBS)

# libFuzzer (clang): FUZZ_RUNS executions of each target, starting from tests/fuzz/corpus
# (an input of fuzz_checkpoint is a whole resume: with ASan's default 256 MB quarantine of
# freed memory it page-faults its way through, at a third of the speed)
FUZZ_RUNS ?= 1000000
fuzz: deps
	@cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVMFLOW_FUZZ=ON -DVMFLOW_ASAN=ON -DVMFLOW_UBSAN=ON >/dev/null
	@cmake --build build-fuzz -j$(JOBS)
	@mkdir -p build-fuzz/corpus/pipeline build-fuzz/corpus/state build-fuzz/corpus/checkpoint
	build-fuzz/tests/fuzz/fuzz_pipeline -runs=$(FUZZ_RUNS) -max_len=4096 build-fuzz/corpus/pipeline tests/fuzz/corpus/pipeline
	build-fuzz/tests/fuzz/fuzz_state -runs=$(FUZZ_RUNS) -max_len=16384 build-fuzz/corpus/state tests/fuzz/corpus/state
	ASAN_OPTIONS=quarantine_size_mb=16 build-fuzz/tests/fuzz/fuzz_checkpoint -runs=$(FUZZ_RUNS) -max_len=32768 build-fuzz/corpus/checkpoint tests/fuzz/corpus/checkpoint

# a short run under valgrind: no errors, no leaks
valgrind: build
	valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
	  --suppressions=tests/valgrind.supp \
	  $(BUILD)/vmflow run configs/channel_internal.yaml -o out/valgrind --overwrite -q --max-steps 200 \
	  --set tissue.cells=[12,8]
