# GPU work behind the interfaces that pipeline/ declares: an offscreen GLES 3 context on EGL
# (surfaceless, device or GBM platform), the helpers on it, and the "egl" MeshRenderer and the "egl"
# DiscVoter (inpainting's voting).
# Only this target links EGL, GLES and gbm.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GLESV2 REQUIRED IMPORTED_TARGET glesv2)
pkg_check_modules(GBM REQUIRED IMPORTED_TARGET gbm)

add_library(cs_render STATIC
  disc_voting_egl.cpp
  disc_voting_egl_face_map.cpp
  disc_voting_egl_tile_cache.cpp
  egl_context.cpp
  gl_resources.cpp
  gles_mesh_renderer.cpp)
target_include_directories(cs_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cs_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cs_render
  PUBLIC cs_common cs_pipeline ${OpenCV_LIBS} PkgConfig::EGL PkgConfig::GLESV2
  PRIVATE PkgConfig::GBM cs_warnings)
