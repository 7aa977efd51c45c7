# Two-command set-up: `make demo` and `make test` install what they need (apt, quietly, only if missing),
# build into build/, import the star catalogue, then run. Plain `make` installs and builds only.
BUILD      ?= build
JOBS       ?= $(shell nproc)
STARFIX    := $(BUILD)/bin/starfix
CATALOG    := $(BUILD)/data/catalog_v8.fits
KSTARS_DAT := $(BUILD)/third_party/kstars/stars.dat

.PHONY: all deps configure build catalog test demo bench clean
all: build

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: | deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	@cmake --build $(BUILD) -j $(JOBS) -- --no-print-directory

$(KSTARS_DAT):
	@scripts/fetch-catalog $(dir $@)

$(CATALOG): $(KSTARS_DAT) | build
	@$(STARFIX) catalog build --source kstars --input $(KSTARS_DAT) --mag-max 8 --out $@

catalog: build $(CATALOG)

test: build catalog
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1500

demo: build catalog
	@$(STARFIX) demo --out $(BUILD)/demo

bench: build catalog
	@cmake --build $(BUILD) -j $(JOBS) --target benches -- --no-print-directory
	@scripts/run-bench $(BUILD)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
