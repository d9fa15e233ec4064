# touch_ui core (issue #5): the UI's headless logic (layouts, annotation editor, outline
# snapping, annotate controller, live model worker). No GL, no libinput: touch_ui/gl builds
# the painter and platforms on top of it. Only the enums of session/session_state.h and
# session_ui.h are used (header only), so this does not link cs_kiosk.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)

add_library(cs_touch_ui_core STATIC
  layout.cpp
  annotation_editor.cpp
  outline_snapping.cpp
  annotate_controller.cpp
  live_model.cpp)
target_include_directories(cs_touch_ui_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_touch_ui_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_touch_ui_core
  PUBLIC cs_session cs_annotations cs_pipeline cs_capture ${OpenCV_LIBS} Threads::Threads
  PRIVATE cs_warnings)

add_subdirectory(gl)
