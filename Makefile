# lmm: builds the static library, the host tools (NFF reader, image I/O), the demo, the tests
# and the benchmark without CMake. CXX, AR, CXXFLAGS and ARCHFLAGS may be overridden for cross
# compilers, e.g. make CXX=aarch64-linux-gnu-g++ AR=aarch64-linux-gnu-ar lib
#
#   make demo    set up Debian packages, build, render the paper figures into out/figures/
#   make test    set up, build and run every test (ends with "tests: N passed, N failed")
#   make bench   set up the benchmark extras, build and run every benchmark into out/bench/
#   make lib     only liblmm.a (no dependency but the compiler and xsimd headers)

CXX       ?= g++
AR        ?= ar
PORT      ?= x86
# Host builds use the widest SIMD this CPU has; set ARCHFLAGS=-march=x86-64-v2 for a portable one.
ARCHFLAGS ?= -march=native
CXXFLAGS  ?= -O3 -g
BUILD     ?= build-make
SETUP     ?= scripts/setup-debian.sh

STD       := -std=c++17
LIB_WARN  := -Wall -Wextra -Wconversion -Wdouble-promotion -Werror -Wno-error=uninitialized -Wno-maybe-uninitialized
# The library never reads errno (-fno-math-errno: sqrt and friends inline without a call for
# the error case) and runs with floating-point traps off, as its packets already need (their
# idle lanes compute too; -fno-trapping-math: GCC may then turn branches on numbers into
# selects). Neither changes a result.
LIB_FLAGS := $(STD) $(CXXFLAGS) $(ARCHFLAGS) $(LIB_WARN) -fno-exceptions -fno-rtti -fno-math-errno \
             -fno-trapping-math \
             -Ilib/include -Ilib/src -Iports/$(PORT)
HOST_FLAGS := $(STD) $(CXXFLAGS) $(ARCHFLAGS) -Wall -Wextra -Ilib/include -Idemo

LIB_SRC   := $(wildcard lib/src/*.cpp lib/src/build/*.cpp) $(wildcard ports/$(PORT)/*.cpp)
HOST_SRC  := $(filter-out demo/main.cpp demo/sheet.cpp,$(wildcard demo/*.cpp))
TEST_SRC  := $(wildcard tests/unit/*.cpp)
# Each tests/bench/<name>.cpp is a benchmark program lmm-<name>, linked with tests/bench/common/.
BENCH_MAIN_SRC   := $(wildcard tests/bench/*.cpp)
BENCH_COMMON_SRC := $(wildcard tests/bench/common/*.cpp)

LIB_OBJ   := $(LIB_SRC:%.cpp=$(BUILD)/%.o)
HOST_OBJ  := $(HOST_SRC:%.cpp=$(BUILD)/%.o)
TEST_OBJ  := $(TEST_SRC:%.cpp=$(BUILD)/%.o)
BENCH_COMMON_OBJ := $(BENCH_COMMON_SRC:%.cpp=$(BUILD)/%.o)
# Helper sources of one benchmark program live in tests/bench/<name>/.
SCALING_OBJ := $(patsubst %.cpp,$(BUILD)/%.o,$(wildcard tests/bench/scaling/*.cpp))
BENCH_OBJ := $(BENCH_MAIN_SRC:%.cpp=$(BUILD)/%.o) $(BENCH_COMMON_OBJ) $(SCALING_OBJ)

LIBLMM    := $(BUILD)/liblmm.a
LIBHOST   := $(BUILD)/liblmm_host.a
DEMO      := $(BUILD)/lmm-demo
SHEET     := $(BUILD)/lmm-sheet
TESTS     := $(BUILD)/lmm-tests
BENCHES   := $(BENCH_MAIN_SRC:tests/bench/%.cpp=$(BUILD)/lmm-%)
# lmm-peers needs Embree 3 (an optional benchmark dependency): left out where it is missing.
ifeq ($(wildcard /usr/include/embree3/rtcore.h),)
BENCHES   := $(filter-out $(BUILD)/lmm-peers,$(BENCHES))
endif
FIGURES   ?= out/figures
BENCH_OUT ?= out/bench
BENCH_ARGS ?=

.PHONY: all lib benches setup demo test bench figures clean
all: $(LIBLMM) $(DEMO) $(TESTS) $(BENCHES)
lib: $(LIBLMM)
benches: $(BENCHES)

setup:
	@bash $(SETUP)

demo: setup
	@$(MAKE) --no-print-directory $(DEMO) $(SHEET)
	@bash demo/render_figures.sh $(DEMO) $(FIGURES)

test: setup
	@$(MAKE) --no-print-directory $(TESTS) $(DEMO)
	@LMM_DEMO=$(DEMO) LMM_ARCHIVE=$(LIBLMM) $(TESTS)

bench: setup
	@bash $(SETUP) bench
	@# A new make reads the Makefile again, so lmm-peers is built once Embree is installed.
	@$(MAKE) --no-print-directory benches $(DEMO)
	@bash tests/bench/run_bench.sh $(BUILD) $(BENCH_OUT) $(BENCH_ARGS)

$(BUILD)/lib/%.o: lib/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(LIB_FLAGS) -MMD -MP -c $< -o $@
$(BUILD)/ports/%.o: ports/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(LIB_FLAGS) -MMD -MP -c $< -o $@
$(BUILD)/demo/%.o: demo/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(HOST_FLAGS) -MMD -MP -c $< -o $@
$(BUILD)/tests/%.o: tests/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(HOST_FLAGS) -Ilib/src -Iports/$(PORT) -Itests/bench/common -MMD -MP -c $< -o $@

$(LIBLMM): $(LIB_OBJ)
	$(AR) rcs $@ $^
$(LIBHOST): $(HOST_OBJ)
	$(AR) rcs $@ $^
$(DEMO): $(BUILD)/demo/main.o $(LIBHOST) $(LIBLMM)
	$(CXX) $(HOST_FLAGS) $^ -lpng -pthread -o $@
$(SHEET): $(BUILD)/demo/sheet.o $(LIBHOST) $(LIBLMM)
	$(CXX) $(HOST_FLAGS) $^ -lpng -pthread -o $@
$(TESTS): $(TEST_OBJ) $(LIBHOST) $(LIBLMM)
	$(CXX) $(HOST_FLAGS) $^ -lgtest -lpng -pthread -o $@
# BENCH_LIBS_<name>: extra libraries of benchmark <name> (e.g. a peer renderer).
$(BUILD)/lmm-%: $(BUILD)/tests/bench/%.o $(BENCH_COMMON_OBJ) $(LIBHOST) $(LIBLMM)
	$(CXX) $(HOST_FLAGS) $^ -lpng -pthread $(BENCH_LIBS_$*) -o $@
$(BUILD)/lmm-scaling: $(SCALING_OBJ)

# lmm-peers: Embree 3 and POV-Ray side by side, helpers in tests/bench/peers/.
PEERS_OBJ := $(patsubst %.cpp,$(BUILD)/%.o,$(wildcard tests/bench/peers/*.cpp))
BENCH_LIBS_peers := -lembree3
$(BUILD)/lmm-peers: $(PEERS_OBJ)

# Objects of the pattern-rule programs are kept (make would delete them as intermediates).
.SECONDARY:

clean:
	rm -rf $(BUILD)

-include $(LIB_OBJ:.o=.d) $(HOST_OBJ:.o=.d) $(TEST_OBJ:.o=.d) $(BENCH_OBJ:.o=.d) $(PEERS_OBJ:.o=.d) $(BUILD)/demo/main.d $(BUILD)/demo/sheet.d
