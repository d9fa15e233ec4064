# The touch UI on GLES 3 (issue #5): painter, FreeType text, display backends (offscreen, kms),
# touch input backends (script, libinput), the screens and TouchUi (cs::kiosk::SessionUi).
# Only the kiosk and the tests link it.
find_package(PkgConfig REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(LIBINPUT REQUIRED IMPORTED_TARGET libinput)
pkg_check_modules(LIBUDEV REQUIRED IMPORTED_TARGET libudev)
pkg_check_modules(LIBDRM REQUIRED IMPORTED_TARGET libdrm)
pkg_check_modules(GBM_UI REQUIRED IMPORTED_TARGET gbm)
pkg_check_modules(X11_UI REQUIRED IMPORTED_TARGET x11)  # the "window" display (development)

set(CS_TOUCH_UI_SOURCES
  painter.cpp
  text.cpp
  icons.cpp
  display.cpp
  display_kms.cpp
  display_x11.cpp
  touch_input.cpp
  mesh_view.cpp
  screens.cpp
  screens_panels.cpp
  touch_ui.cpp)

add_library(cs_touch_ui STATIC ${CS_TOUCH_UI_SOURCES})
target_include_directories(cs_touch_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_touch_ui SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_touch_ui
  PUBLIC cs_render cs_touch_ui_core cs_session ${OpenCV_LIBS} Threads::Threads
  PRIVATE PkgConfig::FREETYPE PkgConfig::LIBINPUT PkgConfig::LIBUDEV PkgConfig::LIBDRM
          PkgConfig::GBM_UI PkgConfig::X11_UI cs_warnings)
