# Tests of the creatureshop command line; they run the built binary.
cs_add_test(cs_capture_cli_test SOURCES capture_cli_test.cpp LIBS cs_capture cs_capture_testing)
add_dependencies(cs_capture_cli_test creatureshop)

cs_add_test(cs_build_cli_test SOURCES build_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(cs_build_cli_test creatureshop)

# The printable toy (issue #15), checked through its files by tests/pipeline/print's independent
# checks (cs_printable_checks, defined there; linked by name, resolved at generation).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
cs_add_test(cs_printable_toy_test SOURCES printable_toy_test.cpp
            LIBS cs_printable_checks nlohmann_json::nlohmann_json ${OpenCV_LIBS})
add_dependencies(cs_printable_toy_test creatureshop)
