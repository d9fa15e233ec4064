# Google Benchmark executables, one per component. They use the tests' fixtures (tests/), so
# they are built with the tests.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "benchmarks: Google Benchmark not found, skipped")
  return()
endif()

# cs_add_benchmark(NAME SOURCES a.cpp ... LIBS lib ...)
function(cs_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main
                        cs_warnings)
  target_compile_definitions(${name} PRIVATE CS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             CS_BINARY_DIR="${PROJECT_BINARY_DIR}")
endfunction()

# printer_link (owner: printer/daemon issue); needs the test peer helper from tests/.
cs_add_benchmark(printer_link_bench SOURCES printer_link_bench.cpp
                 LIBS cs_printer_sim cs_printer_link cs_ipp_test_printer)

# Single-part modelling (issue: foundation and single-part modelling).
cs_add_benchmark(modeling_bench SOURCES modeling_bench.cpp
                 LIBS cs_pipeline cs_modeling_ground_truth)

# Texture transfer between mirror twins (issue #3, task twin).
cs_add_benchmark(twin_transfer_bench SOURCES twin_transfer_bench.cpp
                 LIBS cs_pipeline cs_twin_fixtures)

# Texturing (issue #3, texture part).
cs_add_benchmark(texture_bench SOURCES texture_bench.cpp LIBS cs_pipeline cs_texture_test_parts)

# Whole build of the 7-part ground-truth creature, union alone, two-sphere reference (issue #3).
cs_add_benchmark(creature_bench SOURCES creature_bench.cpp
                 LIBS cs_pipeline cs_creature_ground_truth)

# Exporters (issue #3): OBJ + MTL + PNG, 3MF, GLB; the generated solid comes from the tests.
cs_add_benchmark(export_bench SOURCES export_bench.cpp LIBS cs_export_test_mesh cs_pipeline)

# Offscreen rendering and preview.png (issue #3, render); the meshes come from the test helpers.
cs_add_benchmark(render_bench SOURCES render_bench.cpp LIBS cs_render cs_render_test_meshes)

# Filament printing (issue #7): quantise + paint, slice, stream.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
cs_add_benchmark(filament_bench
                 SOURCES filament_bench.cpp ${PROJECT_SOURCE_DIR}/tests/pipeline/print/generated_toy.cpp
                 LIBS cs_pipeline cs_printer_sim cs_printer_link cs_kiosk ${OpenCV_LIBS})
target_include_directories(filament_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(filament_bench creatureshop-filament-preview)  # BM_PaintStage20k/1

# Surface inpainting (issue #4); its generated character lives with the inpainting tests.
cs_add_benchmark(inpaint_bench SOURCES inpaint_bench.cpp LIBS cs_inpaint_test_util cs_render)

# Touch UI on llvmpipe (issue #5, uigl): touch-to-frame latency and the annotate frame rate.
cs_add_benchmark(touch_ui_bench SOURCES touch_ui_bench.cpp
                 LIBS cs_touch_ui cs_touch_ui_fixtures)
target_include_directories(touch_ui_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/touch_ui/gl)

# Touch UI core (issue #5, uilogic): annotate screen events, outline snapping, live model.
cs_add_benchmark(touch_ui_core_bench SOURCES touch_ui_core_bench.cpp LIBS cs_touch_ui_test_util)

# The printable toy (issue #15): make_printable on real examples and a 20k-vertex creature.
cs_add_benchmark(print_bench SOURCES print_bench.cpp LIBS cs_pipeline cs_creature_ground_truth)
add_subdirectory(ground_truth)
