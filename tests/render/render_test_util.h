// Shared by the render tests: one context per test binary and a tiny full-screen program.
#pragma once

#include "render/egl_context.h"
#include "render/gl_resources.h"

#include <gtest/gtest.h>

#include <memory>

namespace cs::render::testing {

// The process's context (created on first use, on the calling thread); fails the test when EGL
// cannot give one (the CI runner has Mesa's llvmpipe, so it always should).
inline EglContext* shared_context() {
  static Expected<std::unique_ptr<EglContext>> context = EglContext::create();
  if (!context) {
    ADD_FAILURE() << "no EGL context: " << context.error().message;
    return nullptr;
  }
  if (Status s = (*context)->make_current(); !s) {
    ADD_FAILURE() << s.error().message;
    return nullptr;
  }
  return context->get();
}

}  // namespace cs::render::testing
