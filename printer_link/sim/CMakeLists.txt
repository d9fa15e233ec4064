# cs_printer_sim: the protocol fakes that --simulate, the demo and the tests run (the fake USB
# backend and the Marlin simulator), kept out of the production libraries.
add_library(cs_printer_sim STATIC
  fake_usb_backend.cpp
  marlin_simulator.cpp
  simulated_backends.cpp)
target_link_libraries(cs_printer_sim PUBLIC cs_printer_link PRIVATE cs_warnings)
