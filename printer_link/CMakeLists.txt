# printer_link: USB transport (libusb), IPP-over-USB bridge, IPP driver, job queue, Marlin
# streaming. The simulation (fake USB backend, Marlin simulator) is cs_printer_sim, in sim/.
find_package(PkgConfig REQUIRED)
find_package(Cups REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_package(SQLite3 REQUIRED)

add_library(cs_printer_link STATIC
  usb_backend.cpp
  libusb_backend.cpp
  usb_http_bridge.cpp
  ipp_driver.cpp
  job_queue.cpp
  print_spooler.cpp
  marlin_protocol.cpp
  marlin_streamer.cpp
  cdc_acm_port.cpp
  filament_driver.cpp)
target_include_directories(cs_printer_link PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cs_printer_link PUBLIC cs_common Cups::Cups Threads::Threads
                      PRIVATE PkgConfig::LIBUSB SQLite::SQLite3 cs_warnings)
# The slicer profile the pipeline worker uses for filament printers (print.slicer_profile).
install(FILES profiles/creatureshop_marlin_mmu5.ini DESTINATION share/creatureshop/profiles)

add_subdirectory(sim)
