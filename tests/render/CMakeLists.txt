# Offscreen rendering tests (Mesa llvmpipe on the CI runner: no GPU, no display).
cs_add_test(egl_context_test SOURCES egl_context_test.cpp LIBS cs_render)
cs_add_test(egl_unavailable_test SOURCES egl_unavailable_test.cpp LIBS cs_render)
