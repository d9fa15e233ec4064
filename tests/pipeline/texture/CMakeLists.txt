# Texturing (paper 4.3) and the atlas. cs_pipeline's headers expose cv::Mat (TexturedMesh), its
# OpenCV link is private: the tests link OpenCV themselves.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(cs_texture_test_parts STATIC texture_test_parts.cpp)
target_link_libraries(cs_texture_test_parts PUBLIC cs_pipeline ${OpenCV_LIBS} PRIVATE cs_warnings)
target_include_directories(cs_texture_test_parts SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_include_directories(cs_texture_test_parts PUBLIC ${PROJECT_SOURCE_DIR})

cs_add_test(texture_test
  SOURCES harmonic_texture_test.cpp texture_visibility_test.cpp mirror_texture_test.cpp
          texture_atlas_test.cpp texture_check_test.cpp
  LIBS cs_pipeline cs_texture_test_parts ${OpenCV_LIBS})

cs_add_test(texture_modelled_part_test
  SOURCES texture_modelled_part_test.cpp
  LIBS cs_pipeline cs_modeling_ground_truth cs_texture_test_parts)
