# Camera sources for the kiosk: one interface, backends registered by name ("file", "v4l2",
# "libcamera"). libcamera is pinned to Debian 12's 0.0.3: its API is not stable across versions.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera=0.0.3)

add_library(cs_camera STATIC
  camera_source.cpp
  file_camera.cpp
  v4l2_camera.cpp
  libcamera_camera.cpp)
target_include_directories(cs_camera PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_camera SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_camera PUBLIC cs_common ${OpenCV_LIBS} Threads::Threads
                      PRIVATE PkgConfig::LIBCAMERA cs_warnings)
