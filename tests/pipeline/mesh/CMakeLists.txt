cs_add_test(mesh_test SOURCES mesh_checks_test.cpp obj_io_test.cpp LIBS cs_pipeline)
