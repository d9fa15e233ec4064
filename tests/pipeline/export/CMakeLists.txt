# preview.png composition, rendered offscreen through the "egl" MeshRenderer (llvmpipe on CI).
cs_add_test(preview_image_test SOURCES preview_image_test.cpp
            LIBS cs_pipeline cs_render cs_render_test_meshes)
