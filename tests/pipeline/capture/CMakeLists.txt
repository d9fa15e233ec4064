if(NOT TARGET cs_capture)
  return()
endif()
add_library(cs_capture_testing STATIC synthetic_photo.cpp)
target_include_directories(cs_capture_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cs_capture_testing PUBLIC cs_capture PRIVATE cs_warnings)

cs_add_test(cs_capture_test
  SOURCES capture_test.cpp colour_test.cpp template_sheet_test.cpp photo_io_test.cpp
          calibration_test.cpp
  LIBS cs_capture cs_capture_testing)
cs_add_test(cs_suggest_test SOURCES suggest_test.cpp LIBS cs_capture cs_capture_testing)
