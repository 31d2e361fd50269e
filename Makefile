# The two commands a user needs (see README.md):
#   make demo   install dependencies, build, run the demo
#   make test   install dependencies, build, run the whole test suite
# PRESET picks a CMakePresets.json preset: release (default), debug, asan, ci.
PRESET ?= release
BUILD_DIR := build/$(PRESET)

.PHONY: demo test setup build bench format format-check clean docker-test fuzz soak test-portable \
  test-arm64 web-load bench-map-scale

demo: build
	$(BUILD_DIR)/tools/zenith self-check
	tools/demo.sh $(BUILD_DIR)

test: build
	ctest --preset $(PRESET)

setup:
	tools/setup-debian.sh

build: setup
	cmake --preset $(PRESET)
	cmake --build --preset $(PRESET)

bench: build
	$(BUILD_DIR)/test/zenith_bench --benchmark_min_time=0.2 --benchmark_repetitions=5 \
	  --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
	$(BUILD_DIR)/test/zenith_dds_bench --seconds 10
	$(BUILD_DIR)/test/zenith_aravis_bench --seconds 60
	test/interop/image_rates.sh $(BUILD_DIR) . 10
	test/integration/security_bench.sh $(BUILD_DIR) . 10
	$(MAKE) bench-map-scale

# Mapping at site scale: 100, 400 and 1,600 landmarks (2,000 to 32,000 frames), time and
# peak memory per stage, growth exponents, the map against the truth (issue 23's targets:
# exponents <= 1.3, 16x within 60 s on one core); then the map server's intake from 50
# robots at 30 Hz, without rebuilds and with them in the background.
bench-map-scale: build
	$(BUILD_DIR)/test/zenith_map_scale_bench --scales 1,4,16 --json $(BUILD_DIR)/map_scale.json \
	  --max-shape-error-mm 1.0 --max-exponent 1.3 --max-total-s 60
	$(BUILD_DIR)/test/zenith_mapper_ingest_bench --robots 50 --rate-hz 30 --seconds 30 --rebuild-every 0
	$(BUILD_DIR)/test/zenith_mapper_ingest_bench --robots 50 --rate-hz 30 --seconds 30

# The detector's portable loops (what CPUs without SSE2 or NEON run), built here too
# (preset portable): the detection tests pass, and every scenario's detections are the
# same, to the last bit, as the SIMD kernels' of $(BUILD_DIR).
test-portable: build
	cmake --preset portable
	cmake --build --preset portable
	ctest --test-dir build/portable -j 2 --output-on-failure -R "Detect|ScenarioMatrix|Localize"
	$(BUILD_DIR)/test/detect_digest 4 > build/portable/digest_simd.txt
	build/portable/test/detect_digest 4 > build/portable/digest_portable.txt
	cmp build/portable/digest_simd.txt build/portable/digest_portable.txt
	@echo "test-portable: $$(wc -l < build/portable/digest_portable.txt) lines of detections identical"

# The core on aarch64 (most robot computers): cross-built with Debian's arm64 tool chain
# against an arm64 sysroot of Debian's packages (tools/arm64-sysroot.sh, build/arm64-sysroot),
# its unit tests run under qemu-user, and every scenario's detections (NEON and portable
# kernels) compared with the x86 build's (SSE2): the same landmarks, IDs, dots and
# rejections, numbers within 1e-8 (fused multiply-adds and libm differ in the last bits).
ARM64_SYSROOT := $(abspath build/arm64-sysroot)
QEMU_ARM64 := qemu-aarch64-static -L $(ARM64_SYSROOT)
test-arm64: build
	tools/setup-debian.sh --arm64
	tools/arm64-sysroot.sh $(ARM64_SYSROOT)
	cmake -S . -B build/arm64 -G Ninja -DCMAKE_BUILD_TYPE=Release -DZENITH_CORE_ONLY=ON \
	  -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake -DZENITH_ARM64_SYSROOT=$(ARM64_SYSROOT)
	cmake --build build/arm64 --target core_unit_tests detect_digest
	@start=$$(date +%s); $(QEMU_ARM64) build/arm64/test/core_unit_tests --gtest_brief=1 && \
	  echo "test-arm64: core unit tests passed on aarch64 (qemu-user) in $$(( $$(date +%s) - start )) s"
	$(QEMU_ARM64) build/arm64/test/detect_digest 4 > build/arm64/digest_arm64.txt
	$(BUILD_DIR)/test/detect_digest 4 > build/arm64/digest_x86.txt
	test/unit/compare_digests.py build/arm64/digest_x86.txt build/arm64/digest_arm64.txt 1e-8

# The libFuzzer targets (test/fuzz) under ASan and UBSan, FUZZ_SECONDS each (CI: 60).
FUZZ_SECONDS ?= 600
fuzz: setup
	cmake --preset fuzz
	cmake --build --preset fuzz
	tools/fuzz.sh build/fuzz $(FUZZ_SECONDS)

# The soak: the pipeline at 100 frames/s for SOAK_MINUTES (default 30) with a monitor, the
# map republished every minute, a calibration session every five; fails when anonymous
# resident memory (heap, arenas, stacks) grows after the warm-up. Then the churn: transient
# participants and calibration sessions, until Cyclone's receive buffer is replaced and
# twice as long again; fails when memory climbs more than one buffer above its low.
SOAK_MINUTES ?= 30
soak: build
	test/soak/soak.sh $(BUILD_DIR) . $(SOAK_MINUTES)
	test/soak/churn.sh $(BUILD_DIR) .

# The web monitor under load (test/web/web_load_test.py): WEB_ROBOTS robots at 30 Hz
# (poses, truth, overlays, diagnostics) and WEB_PAGES pages in headless Chromium for
# WEB_SECONDS; reports the server's CPU per robot, the pages' update rate and latency,
# memory over time, and fails when memory grows. Screenshot in $(BUILD_DIR)/web-artifacts.
WEB_ROBOTS ?= 10
WEB_PAGES ?= 20
WEB_SECONDS ?= 600
web-load: build
	/usr/bin/python3 test/web/web_load_test.py $(BUILD_DIR) . $(BUILD_DIR)/web-artifacts \
	  $(WEB_ROBOTS) 30 $(WEB_PAGES) $(WEB_SECONDS)

# The containerised fleet test (test/docker/fleet_test.sh): installs the container tools,
# starts a Docker daemon if none runs, builds the images, runs the fleet with its faults.
docker-test:
	tools/setup-debian.sh --docker
	test/docker/fleet_test.sh

format: build
	cmake --build $(BUILD_DIR) --target format

format-check: build
	cmake --build $(BUILD_DIR) --target format-check

clean:
	rm -rf build
