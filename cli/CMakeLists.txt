add_executable(creatureshop main.cpp build_command.cpp capture_command.cpp suggest_command.cpp)
target_link_libraries(creatureshop PRIVATE cs_pipeline cs_render cs_capture
                      nlohmann_json::nlohmann_json cs_warnings)
