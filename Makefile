# Two-command set-up: `make demo` and `make test` install what they need (apt, quietly, only if missing),
# build into build/, import the star catalogue, then run. Plain `make` installs and builds only.
BUILD      ?= build
JOBS       ?= $(shell nproc)
STARFIX    := $(BUILD)/bin/starfix
CATALOG    := $(BUILD)/data/catalog_v8.fits
KSTARS_DAT := $(BUILD)/third_party/kstars/stars.dat

SANITIZE   ?= build-sanitize
# Under the sanitizers (3-10x slower) the suite leaves out what only repeats work measured elsewhere: the MPI jobs,
# the Python module and the install (not built there), and the multi-minute studies.
SANITIZE_SKIP := cluster|python|install|e2e|ImageLoop|MonteCarlo|nav_linear_twin|nav_calibrate

FUZZ       ?= build-fuzz
FUZZ_RUNS  ?= 20000
FUZZ_READERS := frame catalog calibration poses results sensor scenario png tiff

.PHONY: all deps configure build command catalog test test-sanitize fuzz demo bench clean
all: build

deps:
	@scripts/install-deps

# Ninja for a new build folder: it schedules every target's files together, without Make's recursive per-target
# steps. A folder configured before keeps its generator (CMake refuses to switch one).
generator   = $(if $(wildcard $(1)/CMakeCache.txt),,-G Ninja)

$(BUILD)/CMakeCache.txt: | deps
	@cmake -S . -B $(BUILD) $(call generator,$(BUILD)) -DCMAKE_BUILD_TYPE=Release > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The command alone (and the libraries under it): what the demo and the catalogue import need, not the tests.
command: configure
	@cmake --build $(BUILD) -j $(JOBS) --target starfix

$(KSTARS_DAT):
	@scripts/fetch-catalog $(dir $@)

$(CATALOG): $(KSTARS_DAT) | command
	@$(STARFIX) catalog build --source kstars --input $(KSTARS_DAT) --mag-max 8 --out $@

catalog: build $(CATALOG)

test: build catalog
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1500

# ASan + UBSan (RelWithDebInfo): the unit and command tests with every finding fatal; leaks inside third-party
# libraries are suppressed in tests/sanitize/lsan.supp, each with its reason.
test-sanitize: catalog
	@cmake -S . -B $(SANITIZE) $(call generator,$(SANITIZE)) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTARFIX_SANITIZE=ON -DSTARFIX_PYTHON=OFF \
	  -DSTARFIX_MPI=OFF > $(SANITIZE).configure.log 2>&1 || (cat $(SANITIZE).configure.log; exit 1)
	@cmake --build $(SANITIZE) -j $(JOBS)
	@mkdir -p $(SANITIZE)/data && cp -u $(CATALOG) $(SANITIZE)/data/
	@cd $(SANITIZE) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 3000 -E '$(SANITIZE_SKIP)'

# libFuzzer (clang, ASan + UBSan) on every reader, FUZZ_RUNS inputs each from the seed corpus in tests/fuzz/corpus
# (new inputs go to $(FUZZ)/corpus, never into the repository). A crash leaves its input in $(FUZZ)/findings/: copy
# it to tests/fuzz/regressions/<reader>/ once fixed, and ctest replays it from then on.
fuzz:
	@scripts/install-deps fuzz
	@cmake -S . -B $(FUZZ) $(call generator,$(FUZZ)) -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DSTARFIX_FUZZ=ON -DSTARFIX_WERROR=OFF -DSTARFIX_BUILD_TESTS=OFF -DSTARFIX_PYTHON=OFF -DSTARFIX_MPI=OFF \
	  > $(FUZZ).configure.log 2>&1 || (cat $(FUZZ).configure.log; exit 1)
	@cmake --build $(FUZZ) -j $(JOBS) --target fuzzers
	@fail=0; for r in $(FUZZ_READERS); do \
	  rm -rf $(FUZZ)/findings/$$r; mkdir -p $(FUZZ)/corpus/$$r $(FUZZ)/findings/$$r; \
	  ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp \
	  $(FUZZ)/fuzz/fuzz_$$r -runs=$(FUZZ_RUNS) -max_len=65536 -timeout=10 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ)/findings/$$r/ $(FUZZ)/corpus/$$r tests/fuzz/corpus/$$r > $(FUZZ)/$$r.log 2>&1 \
	    || { fail=1; tail -40 $(FUZZ)/$$r.log; }; \
	  echo "fuzz $$r: $$(grep -E '^stat::number_of_executed_units' $(FUZZ)/$$r.log | tr -s ' ' | cut -d' ' -f2) inputs," \
	    "$$(ls $(FUZZ)/findings/$$r | wc -l) findings (log $(FUZZ)/$$r.log)"; \
	done; exit $$fail

demo: command $(CATALOG)
	@$(STARFIX) demo --out $(BUILD)/demo

bench: build catalog
	@cmake --build $(BUILD) -j $(JOBS) --target benches
	@scripts/run-bench $(BUILD)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log $(SANITIZE) $(SANITIZE).configure.log $(FUZZ) $(FUZZ).configure.log
