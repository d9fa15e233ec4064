# The kiosk host: daemon, session state machine, hardware backends.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/camera/CMakeLists.txt)
  add_subdirectory(camera)
endif()

find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(QRENCODE REQUIRED IMPORTED_TARGET libqrencode)
pkg_check_modules(LIB3MF_KIOSK REQUIRED IMPORTED_TARGET lib3MF>=1.8)  # the build-volume check

add_library(cs_kiosk STATIC
  session_state.cpp
  session_ui.cpp
  touch_script.cpp
  kiosk_config.cpp
  session_store.cpp
  pipeline_worker.cpp
  claim_ticket.cpp
  print_fit.cpp
  kiosk.cpp)
target_include_directories(cs_kiosk PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cs_kiosk PUBLIC cs_printer_link cs_annotations cs_camera cs_capture
                      nlohmann_json::nlohmann_json
                      PRIVATE cs_pipeline PNG::PNG PkgConfig::QRENCODE PkgConfig::LIB3MF_KIOSK
                              cs_warnings)

# --simulate replays a script's fingers on the annotate screen through the touch UI's annotate
# controller (touch_ui/, cs_touch_ui_core).
add_library(cs_kiosk_touch STATIC annotate_input.cpp)
target_link_libraries(cs_kiosk_touch PUBLIC cs_kiosk cs_touch_ui_core PRIVATE cs_warnings)

# The filament preview of a painted build (printer.driver = marlin), run by the paint stage in a
# fresh process (EGL cannot be used in a fork of the daemon); found beside the running program.
add_executable(creatureshop-filament-preview filament_preview_main.cpp)
target_link_libraries(creatureshop-filament-preview PRIVATE cs_pipeline cs_render
                      nlohmann_json::nlohmann_json cs_warnings)
install(TARGETS creatureshop-filament-preview RUNTIME DESTINATION bin)

add_executable(creatureshop-kiosk kiosk_main.cpp)
add_dependencies(creatureshop-kiosk creatureshop-filament-preview)
target_link_libraries(creatureshop-kiosk PRIVATE cs_kiosk cs_kiosk_touch PkgConfig::LIBSYSTEMD
                      cs_warnings)
# ui.backend = touch: the touch UI (touch_ui/gl's cs_touch_ui). touch_ui/ is added after this
# folder, so the target is named here by whether its source is there (its own configure step
# requires its dependencies).
if(EXISTS ${PROJECT_SOURCE_DIR}/touch_ui/gl/CMakeLists.txt)
  target_link_libraries(creatureshop-kiosk PRIVATE cs_touch_ui)
  target_compile_definitions(creatureshop-kiosk PRIVATE CS_HAVE_TOUCH_UI=1)
endif()
install(TARGETS creatureshop-kiosk RUNTIME DESTINATION bin)
