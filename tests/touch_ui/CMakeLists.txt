# touch_ui core (issue #5): layouts, annotation editor, outline snapping, annotate controller
# (touch scripts replayed with the daemon's parser), live model worker. tests/touch_ui/gl is the
# GL painter's (touch_ui/gl).
add_library(cs_touch_ui_test_util STATIC touch_ui_test_util.cpp)
target_include_directories(cs_touch_ui_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cs_touch_ui_test_util PUBLIC cs_touch_ui_core PRIVATE cs_warnings)

cs_add_test(touch_ui_layout_test SOURCES layout_test.cpp LIBS cs_touch_ui_core cs_kiosk)
cs_add_test(touch_ui_editor_test SOURCES annotation_editor_test.cpp LIBS cs_touch_ui_test_util)
cs_add_test(touch_ui_snapping_test SOURCES outline_snapping_test.cpp LIBS cs_touch_ui_test_util)
cs_add_test(touch_ui_controller_test SOURCES annotate_controller_test.cpp
            LIBS cs_touch_ui_test_util cs_kiosk)
cs_add_test(touch_ui_live_model_test SOURCES live_model_test.cpp LIBS cs_touch_ui_test_util)
