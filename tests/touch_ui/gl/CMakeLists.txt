# Touch UI on GLES (issue #5, uigl): painter, text, backends, screens against docs/screens, TouchUi
# replaying touch scripts. All offscreen on llvmpipe.
if(NOT TARGET cs_touch_ui)
  return()
endif()
add_library(cs_touch_ui_fixtures STATIC ui_fixtures.cpp
            ${PROJECT_SOURCE_DIR}/tests/pipeline/print/generated_toy.cpp)  # the filament toy
target_link_libraries(cs_touch_ui_fixtures PUBLIC cs_touch_ui PRIVATE cs_warnings)
target_compile_definitions(cs_touch_ui_fixtures PRIVATE CS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

cs_add_test(touch_ui_gl_test SOURCES painter_test.cpp backends_test.cpp window_display_test.cpp
            LIBS cs_touch_ui cs_touch_ui_fixtures)
find_package(PkgConfig REQUIRED)
pkg_check_modules(X11_UI_TEST REQUIRED IMPORTED_TARGET x11)
target_link_libraries(touch_ui_gl_test PRIVATE PkgConfig::X11_UI_TEST)  # sends the window events
cs_add_test(touch_ui_screens_test SOURCES screens_test.cpp
            LIBS cs_touch_ui cs_touch_ui_fixtures cs_kiosk)  # cs_kiosk: the ticket's QR code
cs_add_test(touch_ui_session_test SOURCES touch_ui_test.cpp
            LIBS cs_touch_ui cs_touch_ui_fixtures)
