add_library(cs_modeling_ground_truth STATIC ground_truth.cpp)
target_link_libraries(cs_modeling_ground_truth PUBLIC cs_pipeline PRIVATE cs_warnings)
target_include_directories(cs_modeling_ground_truth PUBLIC ${PROJECT_SOURCE_DIR})

cs_add_test(modeling_test
  SOURCES triangulate_outline_test.cpp model_part_test.cpp silhouette_matching_test.cpp
          fibermesh_solver_test.cpp part_fallbacks_test.cpp
  LIBS cs_pipeline cs_modeling_ground_truth)
cs_add_test(modeling_accuracy_test
  SOURCES accuracy_test.cpp
  LIBS cs_pipeline cs_modeling_ground_truth)
