# Thin wrapper over CMake: the two commands of the README's quick start.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
DEMO_DIR ?= demo-out
# Let ccache reuse objects across clones in different folders (CI clones anew).
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := true
FUZZ_SECONDS ?= 60
# Extra CMake settings for a new build folder, e.g. -DMESHLM_WERROR=ON (CI).
CMAKE_ARGS ?=
SANITIZE_DIR ?= build-sanitize

.PHONY: all deps configure build test test-sanitize check-docs commands-doc demo bench fuzz clean sweep-cpu-data sweep-cpu corpus pretrain-data pretrain generalization-data

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_ARGS)

configure: deps $(BUILD_DIR)/CMakeCache.txt

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The test suite built with AddressSanitizer and UBSan in its own folder
# (about twice the build and three times the test time of `make test`).
test-sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMESHLM_SANITIZE=ON
	cmake --build $(SANITIZE_DIR) -j $(JOBS) --target meshlm meshlm-torch meshlm_tests meshlm_model_tests
	cd $(SANITIZE_DIR) && ASAN_OPTIONS=$${ASAN_OPTIONS:-detect_leaks=1} UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS)

# Every path and link in README.md and docs/ points at something that exists.
check-docs:
	@bash scripts/check_docs.sh

# docs/commands.md's reference part rewritten from every --help (ctest checks it).
commands-doc: build
	@sh scripts/write_commands_doc.sh $(BUILD_DIR)

demo: build
	@bash scripts/demo.sh $(BUILD_DIR) $(DEMO_DIR)

# Real meshes from Debian data packages (configs/corpus/packages.tsv) into corpus/.
corpus: build
	MESHLM=$(BUILD_DIR)/meshlm scripts/corpus.sh corpus

# Data for the CPU tokenization study: meshes of 40..100 faces from CORPUS,
# 32 held out. The default is `make corpus`'s meshes (built when missing);
# the README's study ran on CORPUS=../shared/corpus/dev (41 train, 32 eval).
CORPUS ?= corpus/meshes
sweep-cpu-data: build
	@if [ "$(CORPUS)" = corpus/meshes ] && [ ! -f corpus/manifest.tsv ]; then MESHLM=$(BUILD_DIR)/meshlm scripts/corpus.sh corpus; fi
	$(BUILD_DIR)/meshlm prepare --quiet --config configs/data/default.yaml --input $(CORPUS) \
	  --out sweep-data/tokenization-cpu data.eval_size=32 data.eval_max_fraction=0.5 data.max_faces=100

# Encoder pretraining data: make corpus's meshes (built when missing) with
# occupancy samples, 20% held out; then the pretraining run.
PRETRAIN_DIR ?= runs/pretrain-occupancy
pretrain-data: build
	@if [ ! -f corpus/manifest.tsv ]; then MESHLM=$(BUILD_DIR)/meshlm scripts/corpus.sh corpus; fi
	$(BUILD_DIR)/meshlm prepare --quiet --config configs/data/default.yaml --input corpus/meshes --out pretrain-data/corpus

pretrain: pretrain-data
	$(BUILD_DIR)/meshlm train --config configs/train/pretrain-occupancy.yaml --run-dir $(PRETRAIN_DIR) \
	  $$([ -d $(PRETRAIN_DIR)/checkpoints ] && echo --resume)
	$(BUILD_DIR)/meshlm eval-occupancy --checkpoint $(PRETRAIN_DIR) --data pretrain-data/corpus/eval.h5 --out $(PRETRAIN_DIR)-eval

# Issue 21's generalization study (configs/sweeps/generalization-cpu.yaml):
# make corpus's shapes with occupancy labels at 32^3 (20% held out), the
# tiny encoder pretrained on them, and the meshes of 40..100 faces of each
# split, so that a held-out mesh is unseen by the encoder as well; and the
# meshes' neighbours files model.reference trains and validates with.
GEN_DIR ?= generalization-data
generalization-data: build
	@if [ ! -f corpus/manifest.tsv ]; then MESHLM=$(BUILD_DIR)/meshlm scripts/corpus.sh corpus; fi
	$(BUILD_DIR)/meshlm prepare --quiet --config configs/data/default.yaml --input corpus/meshes --out $(GEN_DIR)/shapes \
	  data.occupancy.resolution=32
	$(BUILD_DIR)/meshlm select-records --data $(GEN_DIR)/shapes/train.h5 --out $(GEN_DIR)/meshes/train.h5 --min-faces 40 --max-faces 100
	$(BUILD_DIR)/meshlm select-records --data $(GEN_DIR)/shapes/eval.h5 --out $(GEN_DIR)/meshes/eval.h5 --min-faces 40 --max-faces 100
	$(BUILD_DIR)/meshlm neighbours --data $(GEN_DIR)/meshes/train.h5 --held-out $(GEN_DIR)/shapes/eval.h5
	$(BUILD_DIR)/meshlm neighbours --data $(GEN_DIR)/meshes/eval.h5 --references $(GEN_DIR)/meshes/train.h5 \
	  --held-out $(GEN_DIR)/shapes/eval.h5 --k 1
	$(BUILD_DIR)/meshlm train --config configs/train/pretrain-occupancy.yaml --run-dir $(GEN_DIR)/encoder \
	  train.train_data=$(GEN_DIR)/shapes/train.h5 train.eval_data=$(GEN_DIR)/shapes/eval.h5 \
	  $$([ -d $(GEN_DIR)/encoder/checkpoints ] && echo --resume)

sweep-cpu: sweep-cpu-data
	$(BUILD_DIR)/meshlm sweep --config configs/sweeps/tokenization-cpu.yaml

bench: build
	$(BUILD_DIR)/bench/bench_tokenizers

# libFuzzer targets for decode, the mesh loaders and the safetensors header
# (clang), each run briefly.
fuzz: deps
	cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMESHLM_FUZZ=ON
	cmake --build build-fuzz -j $(JOBS) --target fuzz_decode fuzz_load fuzz_safetensors
	build-fuzz/fuzz/fuzz_decode -max_total_time=$(FUZZ_SECONDS)
	build-fuzz/fuzz/fuzz_load -max_total_time=$(FUZZ_SECONDS)
	mkdir -p build-fuzz/corpus-safetensors
	build-fuzz/fuzz/fuzz_safetensors -max_total_time=$(FUZZ_SECONDS) build-fuzz/corpus-safetensors fuzz/seeds/safetensors

clean:
	rm -rf $(BUILD_DIR)
