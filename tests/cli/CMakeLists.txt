# Tests of the creatureshop command line; they run the built binary.
if(TARGET creatureshop AND TARGET cs_capture_testing)
  cs_add_test(cs_capture_cli_test SOURCES capture_cli_test.cpp LIBS cs_capture cs_capture_testing)
  add_dependencies(cs_capture_cli_test creatureshop)
endif()

if(TARGET creatureshop)
  cs_add_test(cs_build_cli_test SOURCES build_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
  add_dependencies(cs_build_cli_test creatureshop)
endif()
