# Offscreen rendering tests (Mesa llvmpipe on the CI runner: no GPU, no display).
cs_add_test(egl_context_test SOURCES egl_context_test.cpp LIBS cs_render)
# Runs without an EGL driver (glvnd pointed at a missing vendor file inside the test).
cs_add_test(egl_unavailable_test SOURCES egl_unavailable_test.cpp LIBS cs_render)
cs_add_test(mesh_renderer_test SOURCES mesh_renderer_test.cpp test_meshes.cpp LIBS cs_render)
