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

# Every test folder with a CMakeLists.txt, two levels deep (tests/ mirrors the source tree); the
# fuzz targets build only in the fuzz preset.
file(GLOB CS_TEST_DIRS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt ${CMAKE_CURRENT_SOURCE_DIR}/*/*/CMakeLists.txt)
list(SORT CS_TEST_DIRS)
foreach(file ${CS_TEST_DIRS})
  get_filename_component(dir ${file} DIRECTORY)
  if(NOT dir STREQUAL "fuzz")
    add_subdirectory(${dir})
  endif()
endforeach()

# Inpainting's tests sit beside texturing's in tests/pipeline/texture, in a file of their own.
include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline/texture/inpaint.cmake)
