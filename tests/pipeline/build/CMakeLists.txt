# The whole build from annotations to a printable solid, over random valid files.
add_library(cs_random_annotations STATIC random_annotations.cpp)
target_link_libraries(cs_random_annotations PUBLIC cs_pipeline PRIVATE cs_warnings)
target_include_directories(cs_random_annotations PUBLIC ${PROJECT_SOURCE_DIR})

cs_add_test(build_property_test
  SOURCES build_property_test.cpp
  LIBS cs_pipeline cs_random_annotations)

# Writes random valid annotation files and their drawings (scripts/property-test.sh).
add_executable(cs_random_annotations_tool random_annotations_main.cpp)
set_target_properties(cs_random_annotations_tool PROPERTIES OUTPUT_NAME cs-random-annotations)
target_link_libraries(cs_random_annotations_tool PRIVATE cs_random_annotations cs_warnings)
