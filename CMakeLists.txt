# lmm: CMake build mirroring the Makefile (same sources, same library flags).
#
#   cmake -B build && cmake --build build -j && ctest --test-dir build
#
# Options: -DLMM_PORT=x86 (ports/<PORT>/), -DLMM_ARCHFLAGS="-march=native" (e.g.
# "-march=x86-64-v2" for a portable build, or "" for none). Release build by default.
cmake_minimum_required(VERSION 3.25)
project(lmm LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
    set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

set(LMM_PORT x86 CACHE STRING "Port directory under ports/")
set(LMM_ARCHFLAGS "-march=native" CACHE STRING "Architecture flags for every target")
option(LMM_BUILD_TESTS "Build lmm-tests (needs GTest)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/ports/${LMM_PORT}")
    message(FATAL_ERROR "LMM_PORT=${LMM_PORT}: no directory ports/${LMM_PORT}")
endif()

separate_arguments(lmm_arch_flags UNIX_COMMAND "${LMM_ARCHFLAGS}")
add_compile_options(${lmm_arch_flags})

# Source lists: the Makefile's wildcards.
file(GLOB LMM_LIB_SRC CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/lib/src/*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/lib/src/build/*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/ports/${LMM_PORT}/*.cpp")
file(GLOB LMM_HOST_SRC CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/demo/*.cpp")
list(REMOVE_ITEM LMM_HOST_SRC
     "${CMAKE_CURRENT_SOURCE_DIR}/demo/main.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/demo/sheet.cpp")
file(GLOB LMM_TEST_SRC CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/unit/*.cpp")
# Benchmarks: each tests/bench/<name>.cpp is a program lmm-<name> over tests/bench/common/.
file(GLOB LMM_BENCH_MAINS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/bench/*.cpp")
file(GLOB LMM_BENCH_COMMON CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/bench/common/*.cpp")

# The library: strict warnings, no exceptions, no RTTI.
add_library(lmm STATIC ${LMM_LIB_SRC})
target_include_directories(lmm
    PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include"
    PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/lib/src" "${CMAKE_CURRENT_SOURCE_DIR}/ports/${LMM_PORT}")
target_compile_options(lmm PRIVATE
    -Wall -Wextra -Wconversion -Wdouble-promotion -Werror
    -Wno-error=uninitialized -Wno-maybe-uninitialized
    -fno-exceptions -fno-rtti -fno-math-errno -fno-trapping-math)

# Host tools: NFF reader, image I/O, render jobs.
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
set(LMM_HOST_WARN -Wall -Wextra)

add_library(lmm_host STATIC ${LMM_HOST_SRC})
target_include_directories(lmm_host PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/demo")
target_compile_options(lmm_host PRIVATE ${LMM_HOST_WARN})
target_link_libraries(lmm_host PUBLIC lmm PNG::PNG Threads::Threads)

add_executable(lmm-demo demo/main.cpp)
target_compile_options(lmm-demo PRIVATE ${LMM_HOST_WARN})
target_link_libraries(lmm-demo PRIVATE lmm_host)

add_executable(lmm-sheet demo/sheet.cpp)
target_compile_options(lmm-sheet PRIVATE ${LMM_HOST_WARN})
target_link_libraries(lmm-sheet PRIVATE lmm_host)

# Tests: the gtest main is tests/unit/test_main.cpp, so only GTest::gtest is linked.
if(LMM_BUILD_TESTS AND LMM_TEST_SRC)
    find_package(GTest REQUIRED)
    add_executable(lmm-tests ${LMM_TEST_SRC})
    target_include_directories(lmm-tests PRIVATE
        "${CMAKE_CURRENT_SOURCE_DIR}/lib/src" "${CMAKE_CURRENT_SOURCE_DIR}/ports/${LMM_PORT}")
    target_compile_options(lmm-tests PRIVATE ${LMM_HOST_WARN})
    target_link_libraries(lmm-tests PRIVATE lmm_host GTest::gtest)

    enable_testing()
    add_test(NAME lmm-tests COMMAND lmm-tests WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}")
    set_tests_properties(lmm-tests PROPERTIES
        ENVIRONMENT "LMM_SOURCE_DIR=${CMAKE_SOURCE_DIR};LMM_DEMO=$<TARGET_FILE:lmm-demo>;LMM_ARCHIVE=$<TARGET_FILE:lmm>")
endif()

# lmm-peers compares with Embree 3, an optional benchmark dependency: built only where found.
find_package(embree 3 QUIET)
if(NOT embree_FOUND)
    list(REMOVE_ITEM LMM_BENCH_MAINS "${CMAKE_CURRENT_SOURCE_DIR}/tests/bench/peers.cpp")
endif()

if(LMM_BENCH_MAINS)
    add_library(lmm_bench_common STATIC ${LMM_BENCH_COMMON})
    target_include_directories(lmm_bench_common PUBLIC
        "${CMAKE_CURRENT_SOURCE_DIR}/tests/bench/common"
        "${CMAKE_CURRENT_SOURCE_DIR}/lib/src" "${CMAKE_CURRENT_SOURCE_DIR}/ports/${LMM_PORT}")
    target_compile_options(lmm_bench_common PRIVATE ${LMM_HOST_WARN})
    target_link_libraries(lmm_bench_common PUBLIC lmm_host)
    foreach(main ${LMM_BENCH_MAINS})
        get_filename_component(name "${main}" NAME_WE)
        add_executable(lmm-${name} "${main}")
        target_compile_options(lmm-${name} PRIVATE ${LMM_HOST_WARN})
        target_link_libraries(lmm-${name} PRIVATE lmm_bench_common)
    endforeach()
    # Helper sources of one benchmark program live in tests/bench/<name>/.
    file(GLOB LMM_SCALING_SRC CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/bench/scaling/*.cpp")
    target_sources(lmm-scaling PRIVATE ${LMM_SCALING_SRC})
    if(TARGET lmm-peers)
        file(GLOB LMM_PEERS_SRC CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/bench/peers/*.cpp")
        target_sources(lmm-peers PRIVATE ${LMM_PEERS_SRC})
        target_link_libraries(lmm-peers PRIVATE embree)
    endif()
endif()
