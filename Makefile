# hlad: the face of the build. `make run` and `make test` set up everything they need.
# Build trees: build/ (host, Release), build/asan/ (host, ASan+UBSan), build/arm/ (Cortex-M4F).
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)
BUILD   := build
ASAN    := build/asan
ARM     := build/arm
CMAKE_Q := cmake -S . -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps build asan arm run results belcm-study test test-host test-asan image image-test size bench-arm bench format lint coverage clean help

all: build

help:
	@echo "make run    the paper's scenarios in closed loop (embedded default): tables, plots"
	@echo "make test   every test (host, ASan+UBSan, ECU image, vcan HIL)"
	@echo "make results  make run, then docs/results.md refreshed from build/results/results.md"
	@echo "make traffic  hlad in SUMO's mixed traffic beside SUMO's own drivers (build/traffic/)"
	@echo "make traffic-roads  the same on the curve and the three-lane motorway (build/traffic-ROAD/)"
	@echo "make decision-maps  the decision map's heat maps (both models) into docs/img/"
	@echo "make belcm-study  what the BELCM learns (docs/belcm.md, figures in build/belcm/plots)"
	@echo "make deps | build | image | image-test | size | bench | bench-arm | lint | format | coverage | clean"

deps:
	@tools/deps.sh

$(BUILD)/Makefile:
	$(CMAKE_Q) -B $(BUILD)

build: deps $(BUILD)/Makefile
	cmake --build $(BUILD) -j $(JOBS)

$(ASAN)/Makefile:
	$(CMAKE_Q) -B $(ASAN) -DHLAD_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo

asan: deps $(ASAN)/Makefile
	cmake --build $(ASAN) -j $(JOBS)

$(ARM)/Makefile: | build
	$(CMAKE_Q) -B $(ARM) -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake \
	  -DHLAD_HOST_BIN=$(abspath $(BUILD))/bin

# The cross build: firmware and HAL for the ECU with arm-none-eabi-g++; `image` also proves on
# the linked images that there is no heap, no exception machinery and no soft double.
IMAGES  := $(ARM)/hlad-ecu.elf $(ARM)/hlad-ecu-qemu.elf
BENCH_IMAGE := $(ARM)/hlad-bench-qemu.elf
arm: build $(ARM)/Makefile
	cmake --build $(ARM) -j $(JOBS)

image: arm
	tools/image_symbols_selftest.sh
	tools/image_symbols.sh $(IMAGES) $(BENCH_IMAGE)
	tools/keyslot.py check --blank $(ARM)/hlad-ecu.elf --test $(ARM)/hlad-ecu-qemu.elf

# The QEMU instruction-count plugin (host gcc; Debian's QEMU ships no plugin header).
INSNCOUNT := $(BUILD)/insncount/libinsncount.so
$(INSNCOUNT): tools/insncount/insncount.c tools/insncount/qemu_plugin_min.h
	@mkdir -p $(dir $@)
	gcc -shared -fPIC -O2 -Wall -Wextra -Werror -o $@ tools/insncount/insncount.c

# The qemu image closed over its plant, bounded; exit status, cycle budget, solve and bench counts.
image-test: size $(INSNCOUNT)
	tools/image_test.py --elf $(ARM)/hlad-ecu-qemu.elf --bench-elf $(BENCH_IMAGE) \
	  --stm32-elf $(ARM)/hlad-ecu.elf --plugin $(INSNCOUNT) --budget 100000 --timeout 300

# Flash and RAM by section and the worst-case stack of each image, against the limits.
size: image
	tools/stack_usage_selftest.sh
	tools/image_size.py --objdir $(ARM) --indirect firmware/target/stack_indirect.txt $(IMAGES)

# Fixed point vs single-precision float on the M4F: the kernels' instruction counts (printed).
bench-arm: image $(INSNCOUNT)
	tools/image_test.py --elf $(ARM)/hlad-ecu-qemu.elf --bench-elf $(BENCH_IMAGE) \
	  --plugin $(INSNCOUNT) --timeout 300 --bench-only

# The paper's experiments in the embedded default: Tables III and V printed, build/results/
# metrics.csv, every run's trajectory.csv/metrics.json in build/results/runs/, the figures
# (gnuplot PNG, like the paper's Figs. 11-18) in build/results/plots/; the human-likeness report
# (simulated Table V beside the paper's, errors, TS, findings) in build/results/report.md and
# results.md, which is what docs/results.md holds (the ctest test_report compares the two).
run: build
	$(BUILD)/bin/hlad-sim tables --out $(BUILD)/results
	@for c in 1 2 3 4; do for m in HLM-A HLM-B; do \
	  $(BUILD)/bin/hlad-sim run --scenario curve --case $$c --model $$m \
	    --out $(BUILD)/results/curve/curve_case$${c}_$$m || exit 1; done; done
	@for s in three-lane highway; do for m in HLM-A HLM-B; do \
	  $(BUILD)/bin/hlad-sim run --scenario $$s --case 1 --model $$m \
	    --out $(BUILD)/results/lanes/$${s}_case1_$$m || exit 1; done; done
	@for c in 1 2; do for m in HLM-A HLM-B; do \
	  $(BUILD)/bin/hlad-sim run --scenario lanes --case $$c --model $$m \
	    --out $(BUILD)/results/lanes/lanes_case$${c}_$$m || exit 1; done; done
	$(BUILD)/bin/hlad-sim plot --out $(BUILD)/results
	$(BUILD)/bin/hlad-sim report --out $(BUILD)/results

# After a deliberate change of the parameters or the models: the checked-in results documents
# (docs/results.md, and docs/belcm.md from belcm-study; the ctests test_report and test_belcm_study
# compare them).
results: run belcm-study
	cp $(BUILD)/results/results.md docs/results.md

# The decision map of docs/model.md, "The decision map": heat maps of alpha and a_x over swept
# scenes, both models, from the firmware's fixed-point solve (CSV in build/decision_map/).
.PHONY: decision-maps
decision-maps: build
	$(BUILD)/bin/hlad-sim decide --sweep --out $(BUILD)/decision_map
	mkdir -p docs/img
	cp $(BUILD)/decision_map/decision_*.png docs/img/
# What the BELCM learns: learning on vs frozen vs Table IV's rule under disturbances, 12-25 m/s
# (docs/belcm.md; the traces and gnuplot figures in build/belcm/).
belcm-study: build
	$(BUILD)/bin/hlad-sim belcm-study --out $(BUILD)/belcm
	cp $(BUILD)/belcm/belcm.md docs/belcm.md

test-host: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-asan: asan
	cd $(ASAN) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS)

test: test-host test-asan image image-test vcan-test hil fuzz-short lint
	@echo "make test: all suites passed"

# SocketCAN on real vcan: directly where the host kernel has vcan, else inside Debian's kernel
# under QEMU (tools/vcan/run-in-vcan.sh; kernel and initramfs cached in build/vcan/).
.PHONY: vcan-test
vcan-test: build
	tools/vcan/run-in-vcan.sh --timeout 300 -- $(abspath $(BUILD))/bin/test_socketcan
	tools/vcan/run-in-vcan.sh --timeout 300 -- $(abspath $(BUILD))/bin/test_ecu_vcan
	tools/vcan/run-in-vcan.sh --timeout 300 -- $(abspath $(BUILD))/bin/test_busload_vcan
	@echo "vcan-test: harness measured: $$(cat build/vcan/last-run.txt)"

# HIL: hlad-sim drives hlad-ecu --sync as a separate process over vcan (in the QEMU-booted
# kernel where this one has no CAN), compared with the embedded default (tools/hil.sh); the same
# for one episode in SUMO's traffic (tools/traffic_hil.sh, ~20 s).
.PHONY: hil
hil: build
	tools/hil.sh $(BUILD)
	tools/traffic_hil.sh $(BUILD)

bench: build
	$(BUILD)/bin/hlad-bench

# Line, function and branch coverage of firmware/ and hal/ (gcovr) from the host ctests and the vcan
# runs, in a Debug --coverage tree (build/coverage/); printed per file and summed (tools/coverage.sh).
coverage: deps
	JOBS=$(JOBS) tools/coverage.sh build/coverage

format:
	tools/format.sh

lint: build
	tools/format.sh --check
	tools/lint.sh $(BUILD)

# libFuzzer (clang 14 + ASan + UBSan): the ECU cycle on a loopback bus with its command-limit
# invariants, the codec, hlad-sim run's argument and --fault parsers, the DBC parser. Seeds in
# tests/fuzz/corpus/<target>/, the DBC parser's made by the build from can_dbc/hlad.dbc;
# tools/fuzz.sh prints executions, cov/ft and time per target.
FUZZ    := build/fuzz
FUZZ_TARGETS := hlad-fuzz-ecu hlad-fuzz-codec hlad-fuzz-cli hlad-fuzz-dbc
.PHONY: fuzz fuzz-short fuzz-build
$(FUZZ)/Makefile:
	$(CMAKE_Q) -B $(FUZZ) -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 -DHLAD_FUZZ=ON

fuzz-build: deps $(FUZZ)/Makefile
	cmake --build $(FUZZ) -j $(JOBS) --target $(FUZZ_TARGETS)

fuzz: fuzz-build
	tools/fuzz.sh $(FUZZ) 120

fuzz-short: fuzz-build
	tools/fuzz.sh $(FUZZ) 30

# Mixed traffic in SUMO (docs/traffic.md): hlad's two models beside SUMO's LC2013 and SL2015
# drivers, three densities, 20 seeds a cell, into $(BUILD)/traffic/ (tools/traffic.sh): the table
# printed, summary.csv, lane_changes.csv, plots/; each cell's line gives the episodes' speed.
# traffic-full adds hlad in SL2015 (sublane) traffic; traffic-roads runs the default study's cells
# on the curve and the three-lane motorway ($(BUILD)/traffic-curve/, traffic-motorway3/).
.PHONY: traffic traffic-full traffic-roads
traffic: build
	tools/traffic.sh $(BUILD) 1-20 $(JOBS)

traffic-roads: build
	ROAD=curve tools/traffic.sh $(BUILD) 1-20 $(JOBS)
	ROAD=motorway3 tools/traffic.sh $(BUILD) 1-20 $(JOBS)

traffic-full: build
	tools/traffic.sh $(BUILD) 1-20 $(JOBS) full

# Fault injection in the simulator (hlad-sim run --fault SPEC; host_sim/loop/faults.hpp): the matrix of
# every fault kind x start x duration x HLM-A/HLM-B x scene of both sets in the embedded default
# (docs/model.md, "Minimal-risk manoeuvres"), printed as a table (scene, fault, when, mode reached
# and how soon, lane and speed at the end, min gap, who hit whom, outcome) and its counts into
# $(BUILD)/faults.txt; exit 1 when a row fails. A subset is asserted in make test (test_faults).
.PHONY: faults traffic-faults mutation
faults: build
	$(BUILD)/bin/hlad-sim faults --matrix full --threads $(JOBS) > $(BUILD)/faults.txt; rc=$$?; \
	  tail -n 40 $(BUILD)/faults.txt; exit $$rc

# The fault kinds in SUMO traffic, on the same bus path (tools/traffic_faults.sh): 5 and 30 s at
# 10 s after the host's entry, both models, seeds 1-2, medium density; exit 1 on a collision.
traffic-faults: build
	tools/traffic_faults.sh $(BUILD) 1-2 $(JOBS)

# Mutation check of the safety tests: tools/mutation.py mutates the supervisor/limit code one
# mutant at a time in a copy of the tree (build/mutation/), rebuilds, runs the safety tests;
# prints mutant -> killed by; fails on a surviving mutant.
mutation:
	tools/mutation.py --jobs $(JOBS)

clean:
	rm -rf build
