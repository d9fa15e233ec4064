cs_add_test(assembly_test
  SOURCES union_parts_test.cpp position_parts_test.cpp ../modeling/ground_truth.cpp
  LIBS cs_pipeline)
