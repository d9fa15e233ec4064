# The session contract between the kiosk daemon (firmware_host/) and any screen (touch_ui/, the
# replayed touch script): the state machine, the SessionUi interface, the session view and the
# touch script. Both sides link this; it links neither.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)

add_library(cs_session STATIC session_state.cpp session_ui.cpp touch_script.cpp)
target_include_directories(cs_session PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_session SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_session PUBLIC cs_annotations cs_printer_link ${OpenCV_LIBS}
                      Threads::Threads PRIVATE cs_warnings)
