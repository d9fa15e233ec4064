if(NOT TARGET cs_camera)
  return()
endif()
cs_add_test(cs_camera_test SOURCES camera_test.cpp LIBS cs_camera)
