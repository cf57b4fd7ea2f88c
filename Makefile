# The two commands of the README:
#   make run    set up, build, run configs/quickstart.yaml
#   make test   set up, build, run the whole test suite through ctest
# Set-up installs missing Debian packages when run as root, or names them and stops.
BUILD ?= build
JOBS ?= 2
PKGS := cmake pkg-config gcc make libsuitesparse-dev libyaml-dev libcjson-dev check \
	libcairo2-dev fonts-dejavu-core python3-numpy python3-matplotlib python3-yaml
# the plot tools need numpy and matplotlib: Debian's python3 has them, a python3 earlier
# on PATH may not
PYTHON ?= $(shell for p in /usr/bin/python3 python3; do $$p -c 'import numpy, matplotlib, yaml' 2>/dev/null && { echo $$p; break; }; done)
CMAKE_FLAGS ?=
ifeq ($(CI),true)
CMAKE_FLAGS += -DVMFLOW_WERROR=ON
endif

.PHONY: all deps configure build run test install docs clean bench plots

all: build

deps:
	@sh tools/deps.sh $(PKGS)

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

run: build
	$(BUILD)/vmflow run configs/quickstart.yaml -o out/quickstart
	@echo "make run: outputs in out/quickstart/ (open out/quickstart/tissue.pvd in ParaView)"

test: build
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

# figures of one run: make plots RUN=out/channel_internal
plots:
	@test -n "$(RUN)" || { echo "usage: make plots RUN=out/DIR"; exit 2; }
	$(PYTHON) tools/plot_run.py $(RUN)
