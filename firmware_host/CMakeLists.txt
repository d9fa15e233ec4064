# The kiosk host: daemon, session state machine, hardware backends.
add_subdirectory(camera)

find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(QRENCODE REQUIRED IMPORTED_TARGET libqrencode)
pkg_check_modules(LIB3MF_KIOSK REQUIRED IMPORTED_TARGET lib3MF>=1.8)  # the build-volume check

add_library(cs_kiosk STATIC
  kiosk_config.cpp
  session_store.cpp
  pipeline_worker.cpp
  build_folder.cpp
  claim_ticket.cpp
  print_fit.cpp
  printer_service.cpp
  camera_service.cpp
  staff_console.cpp
  session_driver.cpp
  kiosk.cpp)
target_include_directories(cs_kiosk PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cs_kiosk PUBLIC cs_common cs_session cs_printer_link cs_annotations cs_camera cs_capture
                      nlohmann_json::nlohmann_json
                      PRIVATE cs_pipeline PNG::PNG PkgConfig::QRENCODE PkgConfig::LIB3MF_KIOSK
                              cs_warnings)

# The hardware by name from the configuration (kiosk_deps.h): the real backends and, for
# printer.backend = fake (--simulate, the demo, the tests), the simulated printer.
add_library(cs_kiosk_deps STATIC kiosk_deps.cpp)
target_link_libraries(cs_kiosk_deps PUBLIC cs_kiosk cs_camera PRIVATE cs_printer_sim cs_warnings)

# The daemon's side of the touch UI: --simulate replays a script's fingers on the annotate screen
# through the UI's annotate controller (cs_touch_ui_core), and the UI's options come from the
# kiosk's configuration (cs_touch_ui). The UI itself links only the session contract.
add_library(cs_kiosk_touch STATIC annotate_input.cpp touch_ui_options.cpp)
target_link_libraries(cs_kiosk_touch PUBLIC cs_kiosk cs_touch_ui_core cs_touch_ui
                      PRIVATE cs_warnings)

# The filament preview of a painted build (printer.driver = marlin), run by the paint stage in a
# fresh process (EGL cannot be used in a fork of the daemon); found beside the running program.
add_executable(creatureshop-filament-preview filament_preview_main.cpp)
target_link_libraries(creatureshop-filament-preview PRIVATE cs_pipeline cs_render
                      nlohmann_json::nlohmann_json cs_warnings)
install(TARGETS creatureshop-filament-preview RUNTIME DESTINATION bin)

add_executable(creatureshop-kiosk kiosk_main.cpp)
add_dependencies(creatureshop-kiosk creatureshop-filament-preview)
target_link_libraries(creatureshop-kiosk PRIVATE cs_kiosk cs_kiosk_deps cs_kiosk_touch PkgConfig::LIBSYSTEMD
                      cs_warnings)
install(TARGETS creatureshop-kiosk RUNTIME DESTINATION bin)
