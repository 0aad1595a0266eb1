# granrheo quick start (Debian 12):
#   make run    install build dependencies if missing, build Release, run the default job
#   make test   same set-up, then the whole ctest suite
# Other targets: build, asan-test (unit and physics tests under ASan+UBSan), format-check, bench,
# clean.

APT_PACKAGES := build-essential cmake g++ libomp-dev libtomlplusplus-dev libcli11-dev \
                nlohmann-json3-dev libfmt-dev libeigen3-dev libgtest-dev libgmock-dev \
                libbenchmark-dev clang-format python3-matplotlib libopenmpi-dev openmpi-bin \
                snakemake slurm-wlm munge
# Only `make fuzz` needs these (clang's libFuzzer runtime is libclang_rt.fuzzer-x86_64.a).
FUZZ_APT_PACKAGES := clang-14 libclang-rt-14-dev
FUZZ_SECONDS ?= 30
JOBS ?= $(shell nproc)
RUN_DIR ?= runs/default

.PHONY: deps build run test asan-test format-check bench paper fig2 protocols jamming validation \
        rheology friction friction-jamming fuzz clean

# Installs only what is missing, so a prepared machine makes no apt call.
deps:
	@missing=$$(for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing:" $$missing; \
	  SUDO=$$( [ "$$(id -u)" -eq 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi

build: deps
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

run: build
	./build/release/src/cli/granrheo run --overwrite --out $(RUN_DIR)
	./build/release/src/cli/granrheo plot $(RUN_DIR)

test: build
	ctest --preset release -j $(JOBS)

asan-test: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

format-check: deps
	clang-format --dry-run -Werror $$(git ls-files '*.cpp' '*.hpp')

# libFuzzer targets of fuzz/ under ASan+UBSan, FUZZ_SECONDS each (fuzz/run.sh).
fuzz: deps
	@$(MAKE) --no-print-directory deps APT_PACKAGES="$(FUZZ_APT_PACKAGES)"
	cmake --preset fuzz
	cmake --build --preset fuzz -j $(JOBS) --target fuzz_config fuzz_checkpoint fuzz_packing
	FUZZ_SECONDS=$(FUZZ_SECONDS) bash fuzz/run.sh build/fuzz

# The paper's Figs. 1-3 in 3D and 2D (long: see docs/paper-reproduction.md).
paper: build
	bash scripts/paper.sh

# Fig. 2 alone in 3D, the whole-figure benchmark (docs/performance.md).
fig2: build
	bash scripts/fig2.sh

# Every protocol at N = 4000, their figures and the flow-curve fit (docs/protocols.md).
protocols: build
	bash scripts/protocols.sh

# The jamming point in 3D (N = 4000, 16000) and 2D, 8 packings per phi (docs/jamming.md);
# resumes.
jamming: build
	bash scripts/jamming.sh

# The frictional runs of docs/friction.md (time-step series, Fig. 2 protocol at mu = 0, 0.1, 1),
# then their tables and figure.
friction: build
	bash scripts/friction.sh
	/usr/bin/python3 scripts/friction_tables.py runs/friction docs/figures/friction-fig2.png

# Frictional jamming against mu (docs/friction.md): granrheo compress, 4 packings per mu.
friction-jamming: build
	bash scripts/friction_jamming.sh
	/usr/bin/python3 scripts/friction_jamming.py runs/friction-jamming docs/figures/friction-jamming.png

# Linear modulus, softening strain and flow-curve scaling across jamming, 3D and 2D
# (docs/rheology.md), with phi_J from make jamming's fits; resumes.
rheology: build
	bash scripts/rheology.sh

# Time step, system size, cycle-to-cycle drift and energy balance (docs/validation.md); resumes.
validation: build
	bash scripts/validation.sh

bench: build
	./build/release/bench/bench_engine

clean:
	rm -rf build
