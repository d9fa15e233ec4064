find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
cs_add_test(pipeline_print_quantisation_test
            SOURCES filament_quantisation_test.cpp generated_toy.cpp
            LIBS cs_pipeline cs_render ${OpenCV_LIBS})
cs_add_test(pipeline_print_slicer_test
            SOURCES prusa_slicer_test.cpp generated_toy.cpp
            LIBS cs_pipeline cs_printer_link PkgConfig::LIBZIP ${OpenCV_LIBS})
foreach(t pipeline_print_quantisation_test pipeline_print_slicer_test)
  target_include_directories(${t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()
