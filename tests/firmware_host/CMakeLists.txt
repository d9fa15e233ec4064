find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(QRENCODE_T REQUIRED IMPORTED_TARGET libqrencode)

add_library(cs_kiosk_test_util STATIC kiosk_test_util.cpp)
target_include_directories(cs_kiosk_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cs_kiosk_test_util PUBLIC cs_ipp_test_printer PRIVATE PNG::PNG cs_warnings)
target_compile_definitions(cs_kiosk_test_util PRIVATE
  CS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CS_BINARY_DIR="${PROJECT_BINARY_DIR}")

cs_add_test(kiosk_config_test SOURCES kiosk_config_test.cpp LIBS cs_kiosk)
cs_add_test(kiosk_worker_test SOURCES pipeline_worker_test.cpp LIBS cs_kiosk cs_ipp_test_printer)
cs_add_test(kiosk_store_test SOURCES session_store_test.cpp
            LIBS cs_kiosk cs_kiosk_test_util PNG::PNG PkgConfig::QRENCODE_T)
# Photos of a drawing on the template sheet, by the capture tests' synthetic camera.
add_library(cs_kiosk_photo_util STATIC kiosk_photo_util.cpp)
target_include_directories(cs_kiosk_photo_util PUBLIC ${PROJECT_SOURCE_DIR})
pkg_check_modules(LIB3MF_T REQUIRED IMPORTED_TARGET lib3MF>=1.8)
target_link_libraries(cs_kiosk_photo_util PUBLIC cs_capture cs_capture_testing cs_annotations
                      PRIVATE PkgConfig::LIB3MF_T cs_warnings)

cs_add_test(kiosk_session_test SOURCES kiosk_session_test.cpp
            LIBS cs_kiosk cs_kiosk_deps cs_kiosk_test_util)
cs_add_test(kiosk_print_fit_test SOURCES print_fit_test.cpp
            LIBS cs_kiosk cs_kiosk_photo_util cs_kiosk_test_util)

cs_add_test(kiosk_daemon_test SOURCES kiosk_daemon_test.cpp
            LIBS cs_kiosk cs_kiosk_test_util cs_kiosk_photo_util cs_touch_ui_core)
add_dependencies(kiosk_daemon_test creatureshop-kiosk creatureshop)  # the photo-to-print test runs the real build
# Slicing in the worker (filament printers): the generated toy stands in for a built model.
cs_add_test(kiosk_filament_slicing_test
            SOURCES filament_slicing_test.cpp ${PROJECT_SOURCE_DIR}/tests/pipeline/print/generated_toy.cpp
            LIBS cs_kiosk cs_pipeline cs_render cs_ipp_test_printer)
add_dependencies(kiosk_filament_slicing_test creatureshop-filament-preview)

# The daemon's two seams (issue #5-#7): a session on the touch UI (offscreen display, scripted
# fingers), and a session printed on the simulated Marlin printer through the filament driver.
cs_add_test(kiosk_touch_ui_test SOURCES kiosk_touch_ui_test.cpp
            LIBS cs_kiosk cs_kiosk_deps cs_kiosk_touch cs_kiosk_test_util cs_kiosk_photo_util)
add_dependencies(kiosk_touch_ui_test creatureshop-kiosk)
cs_add_test(kiosk_touch_ui_options_test SOURCES touch_ui_options_test.cpp LIBS cs_kiosk_touch)
cs_add_test(kiosk_marlin_test
            SOURCES kiosk_marlin_test.cpp ${PROJECT_SOURCE_DIR}/tests/pipeline/print/generated_toy.cpp
            LIBS cs_kiosk cs_kiosk_deps cs_kiosk_test_util cs_pipeline cs_printer_link cs_printer_sim)
add_dependencies(kiosk_marlin_test creatureshop-filament-preview)
# The print side over the stub printer of tests/doubles.
cs_add_test(kiosk_printer_service_test SOURCES printer_service_test.cpp
            LIBS cs_kiosk cs_ipp_test_printer)
# The camera still of scripts/kiosk-demo.sh.
add_executable(kiosk-demo-photo kiosk_demo_photo.cpp)
target_link_libraries(kiosk-demo-photo PRIVATE cs_kiosk_photo_util cs_warnings)
