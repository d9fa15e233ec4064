// How render/ (and the touch UI on it) returns failures: the project's cs::Expected with a
// cs::Error<RenderErrc>, a code plus a message for people (common/expected.h). No exception
// leaves the component.
#pragma once

#include "common/expected.h"

namespace cs::render {

enum class RenderErrc {
  kNoDevice,         // no EGL driver, display, device, DRM node, X display or input seat
  kContext,          // eglInitialize, a GLES 3 context or making it current failed
  kUnsupported,      // an extension, format, sample count or operation that is not offered
  kUnknownBackend,   // no display, input or EGL platform of that name
  kInvalidArgument,  // a bad size or an empty image
  kShader,           // a shader does not compile or a program does not link
  kResource,         // a texture, framebuffer or scan-out buffer could not be made
  kGl,               // glGetError reported errors
  kPresent,          // a frame could not be shown (swap, mode set, page flip, vblank)
  kIo,               // a file (font, mesh) could not be read
};

using Error = cs::Error<RenderErrc>;
template <class T>
using Expected = cs::Expected<T, Error>;
using Status = cs::Expected<void, Error>;  // success or an error, for operations without a result

}  // namespace cs::render
