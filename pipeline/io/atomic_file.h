// Writing outputs so that a folder never holds a half-written file: content goes to a
// temporary file in the same folder, is flushed to disk, and is renamed over the target.
#pragma once

#include "pipeline/core/error.h"

#include <filesystem>
#include <string_view>

namespace cs {

// On failure: kIo, with a message naming the file and the cause.
PipelineExpected<void> write_file_atomically(const std::filesystem::path& target,
                                             std::string_view content);

// A temporary path beside `target` (same folder, hidden, unique to this process).
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

// Renames `temporary` over `target`, flushing it first. On failure: kIo, naming the file.
PipelineExpected<void> commit_temporary(const std::filesystem::path& temporary,
                                        const std::filesystem::path& target);

}  // namespace cs
