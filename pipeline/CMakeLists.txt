# The geometry pipeline: no GL, UI or hardware code, so it builds and tests headless.
add_subdirectory(io)

find_package(CGAL 5.5 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)  # print/mmu_3mf_writer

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
target_include_directories(cs_pipeline SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_pipeline
  PUBLIC cs_annotations Eigen3::Eigen
  PRIVATE CGAL::CGAL nlohmann_json::nlohmann_json ${OpenCV_LIBS} Threads::Threads cs_warnings
          PkgConfig::LIBZIP)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/capture/CMakeLists.txt)
  add_subdirectory(capture)
endif()
