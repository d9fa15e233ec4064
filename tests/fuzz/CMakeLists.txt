# libFuzzer targets, built by the "fuzz" preset (clang, CS_FUZZ_ONLY=ON); run by scripts/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with `cmake --preset fuzz`")
endif()

# The library under test is instrumented too: ASan + UBSan (every UB check fatal), coverage for
# libFuzzer, libstdc++'s bounds assertions, and assert() live (Boost.Geometry, Eigen) despite
# the RelWithDebInfo build type.
set(CS_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all
                     -fno-omit-frame-pointer)
# cs_warnings carries GCC's -Wshadow=local, which clang 14 does not know.
set(CS_FUZZ_FLAGS -Wno-unknown-warning-option -D_GLIBCXX_ASSERTIONS -UNDEBUG)
target_compile_options(cs_annotations PRIVATE ${CS_FUZZ_SANITIZE} -fsanitize=fuzzer-no-link
                       ${CS_FUZZ_FLAGS})

add_executable(annotations_fuzz annotations_fuzz.cpp)
target_link_libraries(annotations_fuzz PRIVATE cs_annotations cs_warnings)
target_compile_options(annotations_fuzz PRIVATE ${CS_FUZZ_SANITIZE} -fsanitize=fuzzer
                       ${CS_FUZZ_FLAGS})
target_link_options(annotations_fuzz PRIVATE ${CS_FUZZ_SANITIZE} -fsanitize=fuzzer)

add_executable(polygon_fuzz polygon_fuzz.cpp)
target_link_libraries(polygon_fuzz PRIVATE cs_annotations cs_warnings)
target_compile_options(polygon_fuzz PRIVATE ${CS_FUZZ_SANITIZE} -fsanitize=fuzzer ${CS_FUZZ_FLAGS})
target_link_options(polygon_fuzz PRIVATE ${CS_FUZZ_SANITIZE} -fsanitize=fuzzer)

# The whole build from a fuzzed valid file: the pipeline is instrumented for coverage and ASan
# (UBSan stays on the target's own code: CGAL's and Eigen's headers trip its alignment checks).
target_compile_options(cs_pipeline PRIVATE -fsanitize=address -fsanitize=fuzzer-no-link
                       -fno-omit-frame-pointer ${CS_FUZZ_FLAGS})
add_executable(build_fuzz build_fuzz.cpp ${PROJECT_SOURCE_DIR}/tests/pipeline/build/random_annotations.cpp)
target_link_libraries(build_fuzz PRIVATE cs_pipeline cs_warnings)
target_compile_options(build_fuzz PRIVATE ${CS_FUZZ_SANITIZE} -fsanitize=fuzzer ${CS_FUZZ_FLAGS})
target_link_options(build_fuzz PRIVATE ${CS_FUZZ_SANITIZE} -fsanitize=fuzzer)
