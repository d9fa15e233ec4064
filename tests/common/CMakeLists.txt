cs_add_test(expected_test SOURCES expected_test.cpp LIBS cs_common)
