// A machine without an EGL driver: glvnd is pointed at a vendor file that does not exist before
// anything touches EGL (this binary runs alone, so no other test has loaded a driver yet).
#include "pipeline/export/mesh_renderer.h"
#include "render/disc_voting_egl.h"
#include "render/egl_context.h"
#include "render/gles_mesh_renderer.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace {

const bool kNoVendor =
    setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1) == 0;

TEST(EglUnavailable, ContextCreationFailsWithAMessage) {
  ASSERT_TRUE(kNoVendor);
  auto context = cs::render::EglContext::create();
  ASSERT_FALSE(context);
  EXPECT_NE(context.error().message.find("no GLES 3 context"), std::string::npos)
      << context.error().message;
  // Every platform was tried and says why it failed.
  for (const char* name : {"surfaceless:", "device:", "gbm:"}) {
    EXPECT_NE(context.error().message.find(name), std::string::npos) << context.error().message;
  }
}

TEST(EglUnavailable, MeshRendererFactoryReturnsNullAndTheReason) {
  ASSERT_TRUE(kNoVendor);
  cs::render::register_mesh_renderers();
  cs::PipelineExpected<std::unique_ptr<cs::MeshRenderer>> created = cs::create_mesh_renderer("egl");
  ASSERT_FALSE(created.has_value());
  EXPECT_EQ(created.error().code, cs::PipelineErrc::kUnavailable);
  EXPECT_NE(created.error().message.find("no GLES 3 context"), std::string::npos)
      << created.error().message;
}

// The build then votes on the CPU and says why (cli/build_command.cpp).
TEST(EglUnavailable, DiscVoterCreationReturnsNullAndTheReason) {
  ASSERT_TRUE(kNoVendor);
  auto voter = cs::render::EglDiscVoter::create();
  ASSERT_FALSE(voter);
  EXPECT_EQ(voter.error().code, cs::PipelineErrc::kUnavailable);
  EXPECT_NE(voter.error().message.find("egl voting: no GLES 3 context"), std::string::npos)
      << voter.error().message;
}

}  // namespace
