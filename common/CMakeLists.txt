# Header-only pieces every component shares: the one error type (expected.h).
add_library(cs_common INTERFACE)
target_include_directories(cs_common INTERFACE ${PROJECT_SOURCE_DIR})
