#include "evbatch/pipeline/read_regular_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <vector>

namespace evbatch::pipeline {

RegularFileRead read_regular_file(const std::string& path, std::uint64_t max_bytes,
                                  const std::function<void(std::string_view)>& sink) {
  RegularFileRead result;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    result.status = RegularFileRead::kOpenFailed;
    result.error = errno;
    return result;
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    result.status = RegularFileRead::kOpenFailed;
    result.error = errno;
  } else if (!S_ISREG(info.st_mode)) {
    result.status = RegularFileRead::kNotRegular;
    result.folder = S_ISDIR(info.st_mode);
  } else if (static_cast<std::uint64_t>(info.st_size) > max_bytes) {
    result.status = RegularFileRead::kTooLarge;
    result.size = static_cast<std::uint64_t>(info.st_size);
  }
  if (result.status != RegularFileRead::kOk) {
    ::close(fd);
    return result;
  }
  std::vector<char> buffer(1 << 20);
  for (;;) {
    const ssize_t got = ::read(fd, buffer.data(), buffer.size());
    if (got < 0) {
      if (errno == EINTR) continue;
      result.status = RegularFileRead::kReadFailed;
      result.error = errno;
      break;
    }
    if (got == 0) break;
    if (result.size + static_cast<std::uint64_t>(got) > max_bytes) {
      result.status = RegularFileRead::kGrew;
      break;
    }
    result.size += static_cast<std::uint64_t>(got);
    sink(std::string_view(buffer.data(), static_cast<std::size_t>(got)));
  }
  ::close(fd);
  return result;
}

}  // namespace evbatch::pipeline
