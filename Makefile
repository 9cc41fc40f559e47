# A thin wrapper over Meson so that a fresh machine needs only `make demo`
# and `make test`. The build lives in build/ (and build-asan/ for sanitizers).
BUILD ?= build
ASAN_BUILD ?= build-asan
MESON ?= meson
NINJA ?= ninja

.PHONY: all deps demo test test-asan bench fuzz clean

all: $(BUILD)/build.ninja
	$(NINJA) -C $(BUILD)

deps:
	@tools/deps.sh

$(BUILD)/build.ninja:
	@command -v $(MESON) >/dev/null 2>&1 || tools/deps.sh
	@tools/deps.sh --check >/dev/null 2>&1 || tools/deps.sh
	$(MESON) setup $(BUILD) --buildtype=release

demo: all
	@mkdir -p out
	@start=$$(date +%s%N); \
	$(BUILD)/coil render -o out/demo.png || exit $$?; \
	end=$$(date +%s%N); \
	ms=$$(( (end - start) / 1000000 )); \
	printf 'wrote out/demo.png in %d.%03d s\n' $$((ms / 1000)) $$((ms % 1000))

test: all
	$(MESON) test -C $(BUILD) --print-errorlogs

$(ASAN_BUILD)/build.ninja:
	@tools/deps.sh --check >/dev/null 2>&1 || tools/deps.sh
	$(MESON) setup $(ASAN_BUILD) --buildtype=debug -Db_sanitize=address,undefined -Db_lundef=false

test-asan: $(ASAN_BUILD)/build.ninja
	$(NINJA) -C $(ASAN_BUILD)
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
	  $(MESON) test -C $(ASAN_BUILD) --print-errorlogs

bench: all
	$(BUILD)/tools/coil-bench

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) out
