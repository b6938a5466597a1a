# liggfoam: set up, build and test.
#   make demo    everything below, then the demo case, its post-processing and report
#   make deps    Debian packages, OpenFOAM headers + wmake, Python venv (root, idempotent)
#   make build   build/bin/liggghts-pcdd and build/bin/pcddFoam
#   make test    everything above, then every test
#   make bench   side by side: stock LIGGGHTS, liggghts-pcdd, pcddFoam, coupled, DPMFoam (bench/)
#   make case CASE=cases/smoke   run a coupled case (folder runs/<case name>)
SHELL := /bin/bash
VENV  := .venv
BIN   := build/bin

COUPLING_HEADERS := $(wildcard coupling/include/liggfoam/*.h)
PLUGIN_SOURCES := $(wildcard liggghts_plugin/CMakeLists.txt liggghts_plugin/src/* liggghts_plugin/tests/*) $(COUPLING_HEADERS)
SOLVER_SOURCES := $(wildcard openfoam_solver/pcddFoam/*.[CH] openfoam_solver/pcddFoam/*/*.[CH] openfoam_solver/pcddFoam/*/*/*.[CH] openfoam_solver/pcddFoam/Make/*) $(COUPLING_HEADERS)
CLOCK_SOURCES := $(wildcard openfoam_solver/gasClockCheck/*.C openfoam_solver/gasClockCheck/Make/*) $(COUPLING_HEADERS)

.PHONY: all deps build test bench case demo clean

all: build

deps:
	bash tools/install_deps.sh

build: deps $(BIN)/liggghts-pcdd $(BIN)/pcddFoam $(BIN)/gasClockCheck

$(BIN)/liggghts-pcdd: $(PLUGIN_SOURCES)
	cmake -S liggghts_plugin -B build/liggghts_plugin -DCMAKE_BUILD_TYPE=Release
	cmake --build build/liggghts_plugin -j 2

# wmake needs the OpenFOAM development environment of tools/openfoam_env.sh.
$(BIN)/pcddFoam: $(SOLVER_SOURCES)
	. tools/openfoam_env.sh build && cd openfoam_solver/pcddFoam && WM_NCOMPPROCS=2 wmake

# The gas clock against LIGGGHTS's over a full run's exchanges (a test's tool).
$(BIN)/gasClockCheck: $(CLOCK_SOURCES)
	. tools/openfoam_env.sh build && cd openfoam_solver/gasClockCheck && wmake

test: build
	$(VENV)/bin/python -m pytest -ra

CASE ?= cases/smoke
case: build
	$(VENV)/bin/liggfoam run $(CASE)

# The main job: set up, build, run the demo (skipped if runs/demo holds a
# complete run of it; an unfinished one is kept aside), post-process, report.
demo: build
	$(VENV)/bin/liggfoam run cases/demo --out runs/demo --if-needed
	$(VENV)/bin/liggfoam report runs/demo

# Timings as ratios on this machine (not a test: the numbers go in reports).
bench: build
	$(VENV)/bin/liggfoam bench

clean:
	rm -rf build/liggghts_plugin $(BIN) build/tests openfoam_solver/pcddFoam/Make/linux64* openfoam_solver/gasClockCheck/Make/linux64*
