#include "pipeline/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

namespace cs {

std::filesystem::path temporary_path_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                           "-" + std::to_string(counter++);
  return target.parent_path() / name;
}

PipelineExpected<void> commit_temporary(const std::filesystem::path& temporary,
                                        const std::filesystem::path& target) {
  const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return pipeline_error(PipelineErrc::kIo, temporary.string() + ": " + std::strerror(errno));
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced) {
    std::error_code ignore;
    std::filesystem::remove(temporary, ignore);
    return pipeline_error(PipelineErrc::kIo, target.string() + ": could not flush to disk");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    return pipeline_error(PipelineErrc::kIo, target.string() + ": " + ec.message());
  }
  return {};
}

PipelineExpected<void> write_file_atomically(const std::filesystem::path& target,
                                             std::string_view content) {
  const std::filesystem::path tmp = temporary_path_for(target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    return pipeline_error(PipelineErrc::kIo, target.string() + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return pipeline_error(PipelineErrc::kIo, target.string() + ": " + why);
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    return pipeline_error(PipelineErrc::kIo, target.string() + ": " + std::strerror(errno));
  }
  return commit_temporary(tmp, target);
}

}  // namespace cs
