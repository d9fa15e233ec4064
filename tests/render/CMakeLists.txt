# Offscreen rendering tests (Mesa llvmpipe on the CI runner: no GPU, no display).
# Generated meshes and the CPU reference renderer, shared with tests/pipeline/export.
add_library(cs_render_test_meshes STATIC test_meshes.cpp)
target_link_libraries(cs_render_test_meshes PUBLIC cs_pipeline PRIVATE cs_warnings)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(cs_render_test_meshes SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_render_test_meshes PUBLIC ${OpenCV_LIBS})

cs_add_test(egl_context_test SOURCES egl_context_test.cpp LIBS cs_render)
# Runs without an EGL driver (glvnd pointed at a missing vendor file inside the test).
cs_add_test(egl_unavailable_test SOURCES egl_unavailable_test.cpp LIBS cs_render)
cs_add_test(mesh_renderer_test SOURCES mesh_renderer_test.cpp LIBS cs_render cs_render_test_meshes)
# The EGL disc voter against the CPU reference on inpainting's own voting problems.
cs_add_test(disc_voting_egl_test SOURCES disc_voting_egl_test.cpp
            LIBS cs_render cs_render_test_meshes cs_inpaint_test_util)
