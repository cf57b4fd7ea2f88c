# The two commands of the README:
#   make run    set up, build, run configs/quickstart.yaml
#   make test   set up, build, run the whole test suite through ctest
# Set-up installs missing Debian packages when run as root, or names them and stops.
BUILD ?= build
JOBS ?= 2
PKGS := cmake pkg-config gcc make libsuitesparse-dev libyaml-dev libcjson-dev check \
	libcairo2-dev fonts-dejavu-core libhdf5-dev zlib1g-dev \
	python3-numpy python3-matplotlib python3-yaml python3-pandas python3-h5py snakemake
# the tests also bring up a one-node SLURM on localhost (tests/slurm.sh), pip-install the
# Python package into a venv and run its pytest suite, the tutorial notebook and VTK's own
# reader on our files (tests/python.sh)
TEST_PKGS := slurmctld slurmd slurm-client munge python3-venv python3-pip python3-setuptools \
	python3-wheel python3-pytest python3-nbclient python3-ipykernel python3-vtk9 dpkg-dev
# the plot tools need numpy and matplotlib: Debian's python3 has them, a python3 earlier
# on PATH may not
PYTHON ?= $(shell for p in /usr/bin/python3 python3; do $$p -c 'import numpy, matplotlib, yaml' 2>/dev/null && { echo $$p; break; }; done)
CMAKE_FLAGS ?=
ifeq ($(CI),true)
CMAKE_FLAGS += -DVMFLOW_WERROR=ON
endif

.PHONY: all deps configure build run test install package docs clean bench bench-accuracy plots test-sanitize fuzz valgrind

all: build

deps:
	@sh tools/deps.sh $(PKGS)

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

run: build
	$(BUILD)/vmflow run configs/quickstart.yaml -o out/quickstart --overwrite
	@echo "make run: the final picture:  out/quickstart/snapshot_final.png"
	@echo "          $$(ls out/quickstart/frames | wc -l) frames:          out/quickstart/frames/frame_*.png (a movie: $(BUILD)/vmflow movie out/quickstart)"
	@echo "          ParaView:            out/quickstart/tissue.pvd"

test: build
	@sh tools/deps.sh $(TEST_PKGS)
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

install: build
	cmake --install $(BUILD)

# a .deb (CPack) in $(BUILD)/; relocatable: dpkg-deb -x it anywhere and run usr/bin/vmflow
package: build
	@sh tools/deps.sh dpkg-dev
	@cd $(BUILD) && cpack -G DEB 2>&1 | sed -n 's/^CPack: - package: \(.*\) generated\./make package: \1/p'

# regenerate the plugin reference from the plugins' own schemas
docs: build
	$(BUILD)/vmflow plugins --markdown > docs/config-reference.md

clean:
	rm -rf $(BUILD)

# speed and memory figures (not part of the tests)
bench: build
	sh bench/make_scenes.sh $(BUILD)/vmflow $(BUILD)/scenes
	$(BUILD)/vmflow_bench

# the speed-against-accuracy chart and stability limits (docs/integrators.md), ~15 min
bench-accuracy: build
	bench/accuracy.sh $(BUILD) $(PYTHON)

# figures of one run into RUN/plots: make plots RUN=out/channel_internal. RUN reaches the
# shell as one quoted word, unexpanded by make: a folder name with spaces, quotes, $ or ;
# is a name, never a command
# (unexported: make would expand it to pass it on, running a $(shell ...) in it)
unexport RUN
RUN_ARG = '$(subst ','\'',$(value RUN))'
plots:
	@$(if $(value RUN),:,echo "usage: make plots RUN=out/DIR"; exit 2)
	$(PYTHON) tools/plot_run.py -- $(RUN_ARG)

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
	@mkdir -p build-fuzz/corpus/pipeline build-fuzz/corpus/state build-fuzz/corpus/sweep build-fuzz/corpus/checkpoint
	build-fuzz/tests/fuzz/fuzz_pipeline -runs=$(FUZZ_RUNS) -max_len=4096 build-fuzz/corpus/pipeline tests/fuzz/corpus/pipeline
	build-fuzz/tests/fuzz/fuzz_state -runs=$(FUZZ_RUNS) -max_len=16384 build-fuzz/corpus/state tests/fuzz/corpus/state
	build-fuzz/tests/fuzz/fuzz_sweep -runs=$(FUZZ_RUNS) -max_len=4096 build-fuzz/corpus/sweep tests/fuzz/corpus/sweep
	ASAN_OPTIONS=quarantine_size_mb=16 build-fuzz/tests/fuzz/fuzz_checkpoint -runs=$(FUZZ_RUNS) -max_len=32768 build-fuzz/corpus/checkpoint tests/fuzz/corpus/checkpoint

# a short run under valgrind: no errors, no leaks
valgrind: build
	valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
	  --suppressions=tests/valgrind.supp \
	  $(BUILD)/vmflow run configs/channel_internal.yaml -o out/valgrind --overwrite -q --max-steps 200 \
	  --set tissue.cells=[12,8]
