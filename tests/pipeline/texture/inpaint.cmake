# Inpainting (issue #4). Included from tests/CMakeLists.txt: kept out of this folder's
# CMakeLists.txt, which texturing owns.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
# Generated surfaces, known textures and quality measures: shared by tests, benchmark and docs.
add_library(cs_inpaint_test_util STATIC ${CMAKE_CURRENT_LIST_DIR}/inpaint_test_util.cpp)
target_include_directories(cs_inpaint_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_inpaint_test_util SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_inpaint_test_util PUBLIC cs_pipeline ${OpenCV_LIBS} PRIVATE cs_warnings)

cs_add_test(inpaint_test
            SOURCES ${CMAKE_CURRENT_LIST_DIR}/inpaint_parts_test.cpp ${CMAKE_CURRENT_LIST_DIR}/inpaint_quality_test.cpp
            LIBS cs_inpaint_test_util)

# Side-by-side images and figures for docs/inpainting.md (not a test).
add_executable(inpaint_docs_images ${CMAKE_CURRENT_LIST_DIR}/inpaint_docs_images.cpp)
target_link_libraries(inpaint_docs_images PRIVATE cs_inpaint_test_util cs_warnings)
