find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
cs_add_test(pipeline_print_quantisation_test
            SOURCES filament_quantisation_test.cpp generated_toy.cpp
            LIBS cs_pipeline cs_render ${OpenCV_LIBS})
cs_add_test(pipeline_print_slicer_test
            SOURCES prusa_slicer_test.cpp generated_toy.cpp
            LIBS cs_pipeline cs_printer_sim cs_printer_link PkgConfig::LIBZIP ${OpenCV_LIBS})
cs_add_test(pipeline_print_soft_proof_test
            SOURCES soft_proof_test.cpp
            LIBS cs_pipeline ${OpenCV_LIBS})
foreach(t pipeline_print_quantisation_test pipeline_print_slicer_test
          pipeline_print_soft_proof_test)
  target_include_directories(${t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()

# Independent printability checks (issue #15): they read only the written 3MF and G-code (lib3mf,
# Eigen, OpenCV; no CGAL, no pipeline code), so they cannot agree with make_printable by
# construction. The library is shared with tests/cli/printable_toy_test.cpp.
pkg_check_modules(LIB3MF REQUIRED IMPORTED_TARGET lib3MF>=1.8)
add_library(cs_printable_checks STATIC printable_checks.cpp)
target_include_directories(cs_printable_checks PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_printable_checks SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_printable_checks PUBLIC Eigen3::Eigen PkgConfig::LIB3MF ${OpenCV_LIBS}
                      PRIVATE cs_warnings)
cs_add_test(pipeline_print_printable_checks_test
            SOURCES printable_checks_test.cpp
            LIBS cs_printable_checks)
cs_add_test(pipeline_print_make_printable_test
            SOURCES make_printable_test.cpp
            LIBS cs_pipeline cs_creature_ground_truth cs_export_test_mesh)
cs_add_test(pipeline_print_wall_thickness_test SOURCES wall_thickness_test.cpp LIBS cs_pipeline)
