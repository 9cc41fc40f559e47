# A thin wrapper over Meson so that a fresh machine needs only `make demo`
# and `make test`. The build lives in build/ (and build-asan/ for sanitizers).
BUILD ?= build
ASAN_BUILD ?= build-asan
FUZZ_BUILD ?= build-fuzz
# Seconds per fuzz target: `make fuzz` runs long, `make fuzz-short` a minute each.
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= scene obj png exr texture
MESON ?= meson
NINJA ?= ninja

.PHONY: all deps demo gallery test test-asan test-valgrind bench fuzz fuzz-short clean test-farm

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

# The showcase scenes rendered into docs/gallery/ with their times and counts.
gallery: all
	tools/gallery.sh $(BUILD)

test: all
	$(MESON) test -C $(BUILD) --print-errorlogs

# The render farm on a local single-node Slurm (docs/farm.md): starts and
# stops its own daemons, so it stays out of `make test`. Needs root.
test-farm: all
	BUILD=$(BUILD) tools/test-farm.sh

# GCC's -fsanitize=undefined leaves out float-to-int overflow; coil converts
# many floats (raster and texel coordinates), so it is asked for too.
# Sanitizer builds link every library at start-up (b_asneeded=false), Embree
# included, which coil otherwise opens when first needed (util/dynlib.h):
# a library opened later keeps its thread-local storage where the
# sanitizers' __tls_get_addr interceptor (GCC 12, LLVM 14) can misread it,
# and LeakSanitizer then crashed at exit, now and then, in processes that
# had traced rays. The dlopen finds the copy already loaded.
$(ASAN_BUILD)/build.ninja:
	@tools/deps.sh --check >/dev/null 2>&1 || tools/deps.sh
	$(MESON) setup $(ASAN_BUILD) --buildtype=debug -Db_sanitize=address,undefined -Db_lundef=false -Db_asneeded=false \
	  -Dc_args=-fsanitize=float-cast-overflow -Dc_link_args=-fsanitize=float-cast-overflow

test-asan: $(ASAN_BUILD)/build.ninja
	$(NINJA) -C $(ASAN_BUILD)
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
	  $(MESON) test -C $(ASAN_BUILD) --print-errorlogs

# The whole suite under valgrind memcheck: any error or definite leak fails.
test-valgrind: all
	$(MESON) test -C $(BUILD) --print-errorlogs --timeout-multiplier=10 \
	  --wrap='valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite'

# libFuzzer targets (fuzz/, docs/robustness.md): clang with ASan + UBSan.
$(FUZZ_BUILD)/build.ninja:
	@tools/deps.sh --check >/dev/null 2>&1 || tools/deps.sh
	CC=clang CXX=clang++ $(MESON) setup $(FUZZ_BUILD) --buildtype=debugoptimized -Dfuzz=true -Dtests=false \
	  -Db_sanitize=address,undefined -Db_lundef=false -Db_asneeded=false

fuzz: $(FUZZ_BUILD)/build.ninja
	$(NINJA) -C $(FUZZ_BUILD)
	fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

fuzz-short:
	$(MAKE) fuzz FUZZ_SECONDS=60

# The frame workload's reference (issue 13): commit 7231760 built beside
# this tree from the git history, for the bench's side-by-side line. Where
# the history does not have it (a shallow clone) the line is skipped.
# The stamp names the commit built, so another REFERENCE builds afresh.
REFERENCE ?= 7231760
REF_BUILD ?= build-ref
REF_STAMP = $(REF_BUILD)/built-$(REFERENCE)
$(REF_STAMP):
	@git cat-file -e $(REFERENCE)^{commit} 2>/dev/null || { echo "no commit $(REFERENCE) in this history"; exit 1; }
	rm -rf $(REF_BUILD)/src $(REF_BUILD)/build $(REF_BUILD)/built-* && mkdir -p $(REF_BUILD)/src
	git archive $(REFERENCE) | tar -x -C $(REF_BUILD)/src
	$(MESON) setup $(REF_BUILD)/build $(REF_BUILD)/src --buildtype=release -Dtests=false
	$(NINJA) -C $(REF_BUILD)/build coil
	touch $@

bench: all
	@$(MAKE) --no-print-directory $(REF_STAMP) || echo "(no reference build: the bench skips its side-by-side line)"
	$(BUILD)/tools/coil-bench $$(test -f $(REF_STAMP) && echo --reference $(REF_BUILD)/build/coil)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) $(REF_BUILD) out
