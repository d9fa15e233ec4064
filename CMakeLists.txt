cmake_minimum_required(VERSION 3.25)
project(CreatureShopKiosk VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Developers' machines share compiled objects across work trees when ccache is installed; CI
# does not install it and builds as before.
find_program(CS_CCACHE ccache)
if(CS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${CS_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CS_CCACHE})
endif()

option(CS_BUILD_TESTS "Build the test suite" ON)
option(CS_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(CS_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)
option(CS_FUZZ_ONLY "Build only the fuzz targets (clang + libFuzzer)" OFF)

# Project-wide warnings; third-party headers come in as SYSTEM includes. GCC 12 raises a false
# -Wrestrict inside libstdc++ for `"literal" + std::string` at -O3 (GCC bug 105329).
add_library(cs_warnings INTERFACE)
target_compile_options(cs_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local -Wno-restrict>
                       $<$<BOOL:${CS_WARNINGS_AS_ERRORS}>:-Werror>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

if(CS_FUZZ_ONLY)
  add_subdirectory(common)
  add_subdirectory(pipeline)  # pipeline/io and the build, for build_fuzz
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(common)
add_subdirectory(pipeline)
add_subdirectory(render)
add_subdirectory(printer_link)
add_subdirectory(session)
add_subdirectory(firmware_host)
add_subdirectory(touch_ui)
add_subdirectory(cli)

if(CS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CS_BUILD_BENCHMARKS AND CS_BUILD_TESTS)  # the benchmarks use the tests' fixtures
  add_subdirectory(benchmarks)
endif()
