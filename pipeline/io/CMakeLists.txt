# Annotation loading has no heavy dependencies so that the fuzz build (clang) can take it alone.
# Boost.Geometry (header-only) backs the polygon predicates.
find_package(Boost 1.74 REQUIRED)
add_library(cs_annotations STATIC annotations.cpp annotations_parts.cpp annotations_writer.cpp
            ../core/polygon.cpp)
target_include_directories(cs_annotations PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cs_annotations PUBLIC Eigen3::Eigen
                      PRIVATE nlohmann_json::nlohmann_json Boost::headers cs_warnings)
