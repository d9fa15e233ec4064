# Positioning and union of parts (paper 5.2).
cs_add_test(assembly_test
  SOURCES union_parts_test.cpp position_parts_test.cpp ../modeling/ground_truth.cpp
  LIBS cs_pipeline)

# Texture transfer between mirror twins (paper 5.2).
add_library(cs_twin_fixtures STATIC twin_fixtures.cpp)
target_link_libraries(cs_twin_fixtures PUBLIC cs_pipeline PRIVATE cs_warnings)
target_include_directories(cs_twin_fixtures PUBLIC ${PROJECT_SOURCE_DIR})

cs_add_test(twin_transfer_test
  SOURCES twin_texture_transfer_test.cpp twin_idsc_disc_test.cpp twin_drawing_test.cpp
  LIBS cs_pipeline cs_twin_fixtures)

# The ground-truth creature (body, head, two mirror pairs of legs, tail) for the accuracy run and
# the 7-part build benchmark.
add_library(cs_creature_ground_truth STATIC ground_truth_creature.cpp)
target_link_libraries(cs_creature_ground_truth PUBLIC cs_pipeline cs_modeling_ground_truth
                      PRIVATE cs_warnings)
target_include_directories(cs_creature_ground_truth PUBLIC ${PROJECT_SOURCE_DIR})

cs_add_test(creature_accuracy_test
  SOURCES creature_accuracy_test.cpp
  LIBS cs_pipeline cs_creature_ground_truth)
