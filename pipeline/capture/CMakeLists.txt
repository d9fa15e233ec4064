# Capture: from a camera photo of the template sheet to a rectified, white-balanced drawing, and
# suggested annotations for it. OpenCV 4.6 with the contrib aruco module (old API).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d aruco)

add_library(cs_capture STATIC
  colour.cpp
  template_sheet.cpp
  camera_calibration.cpp
  sheet_detection.cpp
  sheet_rectification.cpp
  paper_normalisation.cpp
  photo_io.cpp
  capture.cpp
  suggest_outline.cpp
  suggest_eyes.cpp
  suggest_annotations.cpp)
target_include_directories(cs_capture PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_capture SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_capture PUBLIC cs_annotations cs_common ${OpenCV_LIBS} PRIVATE cs_warnings)

# Writes the printable template sheets (docs/template/) from render_template_sheet().
add_executable(cs_make_template make_template_main.cpp)
target_link_libraries(cs_make_template PRIVATE cs_capture cs_warnings)
