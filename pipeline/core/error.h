// How the pipeline returns failures to the components that call it (cli/, firmware_host/,
// touch_ui/, render/): the project's cs::Expected with a cs::Error<PipelineErrc>, a code plus a
// message for people (common/expected.h). Header-only, so that pipeline/io can use it.
#pragma once

#include "common/expected.h"

#include <string>
#include <utility>

namespace cs {

enum class PipelineErrc {
  kIo,            // a file cannot be read or written
  kFormat,        // it is read but is not what it must be (not a PNG or JPEG, a bad OBJ record)
  kUnavailable,   // no renderer of that name, or its backend (EGL device, GLES 3) cannot start
  kInvalidInput,  // an argument cannot be used: a mesh, camera, painting, size out of range
  kRender,        // a renderer failed while drawing (context, framebuffer, read-back, GL errors)
};

using PipelineError = cs::Error<PipelineErrc>;
template <class T>
using PipelineExpected = cs::Expected<T, PipelineError>;

// `return pipeline_error(code, message);` from a function returning any PipelineExpected<T>.
inline cs::Unexpected<PipelineError> pipeline_error(PipelineErrc code, std::string message) {
  return cs::Unexpected(PipelineError{code, std::move(message)});
}

}  // namespace cs
