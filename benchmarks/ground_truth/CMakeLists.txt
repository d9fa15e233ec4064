# Geometry accuracy on independent ground truth (issue #12): cs-ground-truth-bench.
find_package(CGAL 5.5 REQUIRED)
add_executable(ground_truth_bench ground_truth_main.cpp truth_model.cpp drawing.cpp spot_parts.cpp)
set_target_properties(ground_truth_bench PROPERTIES OUTPUT_NAME cs-ground-truth-bench)
target_link_libraries(ground_truth_bench PRIVATE cs_pipeline CGAL::CGAL cs_warnings)
target_compile_definitions(ground_truth_bench PRIVATE CS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
