find_package(PkgConfig REQUIRED)
add_library(cs_ipp_test_printer STATIC ipp_test_printer.cpp)
target_include_directories(cs_ipp_test_printer PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Cups REQUIRED)  # job_attributes_at_printer asks the peer over IPP
target_link_libraries(cs_ipp_test_printer PUBLIC Cups::Cups PRIVATE cs_warnings)

cs_add_test(printer_link_descriptor_test SOURCES usb_descriptor_test.cpp
            LIBS cs_printer_sim cs_printer_link cs_ipp_test_printer)
find_package(SQLite3 REQUIRED)
cs_add_test(printer_link_queue_test SOURCES job_queue_test.cpp
            LIBS cs_printer_link cs_ipp_test_printer SQLite::SQLite3)
cs_add_test(printer_link_spooler_test SOURCES print_spooler_test.cpp
            LIBS cs_printer_sim cs_printer_link cs_ipp_test_printer)
cs_add_test(printer_link_ipp_test SOURCES ipp_over_usb_test.cpp
            LIBS cs_printer_sim cs_printer_link cs_ipp_test_printer)

# The libusb code path under umockdev: the test binary runs under umockdev-wrapper, which
# preloads libumockdev-preload; one CTest entry runs all its cases.
find_program(UMOCKDEV_WRAPPER umockdev-wrapper)
pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
if(UMOCKDEV_WRAPPER AND UMOCKDEV_FOUND)
  add_executable(printer_link_libusb_umockdev_test libusb_umockdev_test.cpp)
  target_link_libraries(printer_link_libusb_umockdev_test PRIVATE cs_printer_sim cs_printer_link
                        PkgConfig::UMOCKDEV GTest::gtest GTest::gtest_main cs_warnings)
  add_test(NAME printer_link_libusb_umockdev
           COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:printer_link_libusb_umockdev_test>)
  set_tests_properties(printer_link_libusb_umockdev PROPERTIES TIMEOUT 120)
else()
  message(STATUS "printer_link: umockdev not found, libusb emulation test not built")
endif()

# Filament printers over USB serial (Marlin protocol, simulator, driver).
cs_add_test(printer_link_marlin_protocol_test SOURCES marlin_protocol_test.cpp
            LIBS cs_printer_sim cs_printer_link)
cs_add_test(printer_link_marlin_stream_test SOURCES marlin_stream_test.cpp
            LIBS cs_printer_sim cs_printer_link)
