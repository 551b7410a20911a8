# Quick start: `make demo` renders the built-in scene to demo.png;
# `make test` runs the whole suite (Release, ASan + UBSan, a short fuzz run,
# the web page in a browser); `make web` builds the page, build-web/site.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: all deps build build-asan build-tsan build-fuzz demo test test-release test-asan test-tsan test-web fuzz fuzz-smoke bench web install clean
PREFIX ?= /usr/local
FUZZ_SECONDS ?= 300
FUZZ_SMOKE_RUNS ?= 3000

all: build

deps:
	@sh scripts/deps.sh

build: deps
	@cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build build -j $(JOBS)

build-asan: deps
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDSP_SANITIZE=ON >/dev/null
	@cmake --build build-asan -j $(JOBS)

# The demo builds the program only, quietly (the build's log is kept).
demo: deps
	@echo "demo: building displace (log: build/demo-build.log)"
	@mkdir -p build
	@(cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build --target displace -j $(JOBS)) \
	    > build/demo-build.log 2>&1 || { tail -20 build/demo-build.log; exit 1; }
	@./build/displace render -o demo.png
	@echo "demo: wrote $(CURDIR)/demo.png"
	@if command -v ffmpeg >/dev/null; then \
	    ./build/displace animate --quiet --size 960x540 --duration 6 --fps 30 --pulse 120 --fade -o demo.mp4 && \
	    echo "demo: wrote $(CURDIR)/demo.mp4"; \
	else echo "demo: ffmpeg not found, no demo.mp4"; fi

test-release: build
	cd build && ctest --output-on-failure -j $(JOBS)

test-asan: build-asan
	cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	    LSAN_OPTIONS=suppressions=$(CURDIR)/fuzz/lsan.supp \
	    ctest --output-on-failure -j $(JOBS)

# ThreadSanitizer: the tests that call the library from several threads
# (one renderer from two, the built-ins and build info from four, the
# pool's renders at every thread count), on the CPU backend (Mesa is not
# instrumented).
build-tsan: deps
	@cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDSP_TSAN=ON >/dev/null
	@cmake --build build-tsan -j $(JOBS) --target test_embed test_images

test-tsan: build-tsan
	TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 ./build-tsan/tests/test_embed cpu
	TSAN_OPTIONS=halt_on_error=1 ./build-tsan/tests/test_images

# libFuzzer harnesses (clang, ASan + UBSan): `make fuzz` runs each for
# FUZZ_SECONDS; `make test` makes a deterministic run of FUZZ_SMOKE_RUNS
# inputs each (seed 1). A crash is saved to fuzz/regressions/ and fails.
build-fuzz: deps
	@CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDSP_FUZZ=ON >/dev/null
	@cmake --build build-fuzz -j $(JOBS)

fuzz: build-fuzz
	sh scripts/fuzz.sh $(FUZZ_SECONDS)

fuzz-smoke: build-fuzz
	sh scripts/fuzz.sh $(FUZZ_SMOKE_RUNS)runs

# The effect browser as a static site, build-web/site (emscripten), and its
# test in headless chromium; then the wasm renderer's frame time (a number,
# not a test).
web: deps
	@sh scripts/web.sh

test-web: build web
	sh tests/test_web.sh build/displace build/tests/compare_png build-web/site build/tests/make_png ../shared/data
	node scripts/web_bench.js build-web/site

test: test-release test-asan test-tsan fuzz-smoke test-web

bench: build
	./build/displace bench

# The program, both libraries, the header, pkg-config and CMake files.
install: build
	cmake --install build --prefix "$(PREFIX)"

clean:
	rm -rf build build-asan build-tsan build-fuzz build-web demo.png demo.mp4
