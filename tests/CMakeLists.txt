find_package(GTest REQUIRED)
include(GoogleTest)

# cs_add_test(NAME SOURCES... LIBS ...): one gtest executable registered with CTest.
function(cs_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main cs_warnings)
  target_compile_definitions(${name} PRIVATE
    CS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(dir pipeline/io pipeline/modeling pipeline/mesh pipeline/capture cli
            printer_link firmware_host firmware_host/camera systemd touch_ui render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Inpainting tests (issue #4) sit beside texturing's in tests/pipeline/texture but have their own
# file, so the two owners do not share one CMakeLists.txt.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/texture/inpaint.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline/texture/inpaint.cmake)
endif()
