# The exporters' readers-back: lib3mf, Draco's decoder, PrusaSlicer and the Khronos validator.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIB3MF REQUIRED IMPORTED_TARGET lib3MF>=1.8)
find_package(draco 1.5 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)
find_program(CS_PRUSA_SLICER prusa-slicer)
find_program(CS_NODE node)

add_library(cs_export_test_mesh STATIC textured_test_mesh.cpp)
target_include_directories(cs_export_test_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(cs_export_test_mesh SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_export_test_mesh PUBLIC cs_pipeline ${OpenCV_LIBS} PRIVATE cs_warnings)

cs_add_test(export_test
  SOURCES print_transform_test.cpp write_textured_obj_test.cpp write_3mf_test.cpp
          write_glb_test.cpp spot_export_test.cpp
  LIBS cs_export_test_mesh cs_pipeline PkgConfig::LIB3MF draco::draco nlohmann_json::nlohmann_json
       ${OpenCV_LIBS})
target_compile_definitions(export_test PRIVATE
  CS_PRUSA_SLICER="${CS_PRUSA_SLICER}" CS_NODE="${CS_NODE}")

# preview.png composition, rendered offscreen through the "egl" MeshRenderer (llvmpipe on CI).
cs_add_test(preview_image_test SOURCES preview_image_test.cpp
            LIBS cs_pipeline cs_render cs_render_test_meshes)
