# The geometry pipeline: no GL, UI or hardware code, so it builds and tests headless.
add_subdirectory(io)

find_package(CGAL 5.5 REQUIRED)
# freetype (opencv-contrib) draws the preview's labels.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs freetype)
# Exporters: lib3mf 1.8 ships only a pkg-config file; Draco 1.5 a CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIB3MF REQUIRED IMPORTED_TARGET lib3MF>=1.8)
find_package(draco 1.5 REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)  # print/mmu_3mf_writer
pkg_check_modules(LCMS2 REQUIRED IMPORTED_TARGET lcms2)  # print/soft_proof

# Every stage is a .cpp beside its header; stage folders are listed here.
file(GLOB CS_PIPELINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/modeling/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/mesh/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/texture/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/assembly/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/export/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/print/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/obj_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/atomic_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/report_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/image_*.cpp)
list(REMOVE_ITEM CS_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/core/polygon.cpp)  # in cs_annotations
add_library(cs_pipeline STATIC ${CS_PIPELINE_SOURCES})
target_include_directories(cs_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
# OpenCV is public: cs::TexturedMesh holds its texture as a cv::Mat.
target_include_directories(cs_pipeline SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_pipeline
  PUBLIC cs_annotations cs_common Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE CGAL::CGAL nlohmann_json::nlohmann_json Threads::Threads cs_warnings
          PkgConfig::LIB3MF draco::draco PkgConfig::LIBZIP PkgConfig::LCMS2)
# CGAL's sparse solvers (smooth_shape, fairing) run on Eigen.
target_compile_definitions(cs_pipeline PRIVATE CGAL_EIGEN3_ENABLED)
add_subdirectory(capture)
