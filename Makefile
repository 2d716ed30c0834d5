# lmm: builds the static library, the host tools (NFF reader, image I/O), the demo, the tests
# and the benchmark without CMake. CXX, AR, CXXFLAGS and ARCHFLAGS may be overridden for cross
# compilers, e.g. make CXX=aarch64-linux-gnu-g++ AR=aarch64-linux-gnu-ar lib
#
#   make demo    set up Debian packages, build, render the paper figures into out/figures/
#   make test    set up, build and run every test (ends with "tests: N passed, N failed")
#   make bench   build and run the benchmark
#   make lib     only liblmm.a (no dependency but the compiler and xsimd headers)

CXX       ?= g++
AR        ?= ar
PORT      ?= x86
# Host builds use the widest SIMD this CPU has; set ARCHFLAGS=-march=x86-64-v2 for a portable one.
ARCHFLAGS ?= -march=native
CXXFLAGS  ?= -O2 -g
BUILD     ?= build-make
SETUP     ?= scripts/setup-debian.sh

STD       := -std=c++17
LIB_WARN  := -Wall -Wextra -Wconversion -Wdouble-promotion -Werror -Wno-error=uninitialized -Wno-maybe-uninitialized
LIB_FLAGS := $(STD) $(CXXFLAGS) $(ARCHFLAGS) $(LIB_WARN) -fno-exceptions -fno-rtti \
             -Ilib/include -Ilib/src -Iports/$(PORT)
HOST_FLAGS := $(STD) $(CXXFLAGS) $(ARCHFLAGS) -Wall -Wextra -Ilib/include -Idemo

LIB_SRC   := $(wildcard lib/src/*.cpp lib/src/build/*.cpp) $(wildcard ports/$(PORT)/*.cpp)
HOST_SRC  := $(filter-out demo/main.cpp demo/sheet.cpp,$(wildcard demo/*.cpp))
TEST_SRC  := $(wildcard tests/unit/*.cpp)
BENCH_SRC := $(wildcard tests/bench/*.cpp)

LIB_OBJ   := $(LIB_SRC:%.cpp=$(BUILD)/%.o)
HOST_OBJ  := $(HOST_SRC:%.cpp=$(BUILD)/%.o)
TEST_OBJ  := $(TEST_SRC:%.cpp=$(BUILD)/%.o)
BENCH_OBJ := $(BENCH_SRC:%.cpp=$(BUILD)/%.o)

LIBLMM    := $(BUILD)/liblmm.a
LIBHOST   := $(BUILD)/liblmm_host.a
DEMO      := $(BUILD)/lmm-demo
SHEET     := $(BUILD)/lmm-sheet
TESTS     := $(BUILD)/lmm-tests
BENCH     := $(BUILD)/lmm-bench
FIGURES   ?= out/figures

.PHONY: all lib setup demo test bench figures clean
all: $(LIBLMM) $(DEMO) $(TESTS) $(BENCH)
lib: $(LIBLMM)

setup:
	@bash $(SETUP)

demo: setup
	@$(MAKE) --no-print-directory $(DEMO) $(SHEET)
	@bash demo/render_figures.sh $(DEMO) $(FIGURES)

test: setup
	@$(MAKE) --no-print-directory $(TESTS) $(DEMO)
	@LMM_DEMO=$(DEMO) $(TESTS)

bench: setup
	@$(MAKE) --no-print-directory $(BENCH)
	@$(BENCH)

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
	$(CXX) $(HOST_FLAGS) -Ilib/src -Iports/$(PORT) -MMD -MP -c $< -o $@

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
$(BENCH): $(BENCH_OBJ) $(LIBHOST) $(LIBLMM)
	$(CXX) $(HOST_FLAGS) $^ -lpng -pthread -o $@

clean:
	rm -rf $(BUILD)

-include $(LIB_OBJ:.o=.d) $(HOST_OBJ:.o=.d) $(TEST_OBJ:.o=.d) $(BENCH_OBJ:.o=.d) $(BUILD)/demo/main.d $(BUILD)/demo/sheet.d
