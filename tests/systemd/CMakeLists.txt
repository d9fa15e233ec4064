cs_add_test(systemd_units_test SOURCES systemd_units_test.cpp)
if(TARGET creatureshop-kiosk)
  add_dependencies(systemd_units_test creatureshop-kiosk)
endif()
