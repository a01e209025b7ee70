#pragma once
// The one way the pipeline reads a file it did not just write (a mesh to hash, a config, a
// landmark file, a cache entry, a run file): only a regular file, opened without blocking (a FIFO
// never waits for a writer, a device is never read) and within a size limit checked before the
// first read, so a huge sparse file costs nothing. Callers turn the status into their messages.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace evbatch::pipeline {

struct RegularFileRead {
  enum Status {
    kOk,
    kOpenFailed,  // open() or fstat() failed: `error`
    kNotRegular,  // a folder (`folder`), FIFO, socket or device
    kTooLarge,    // `size` bytes, more than the limit (checked before reading)
    kGrew,        // it grew past the limit while being read
    kReadFailed,  // read() failed: `error`
  };
  Status status = kOk;
  int error = 0;           // errno for kOpenFailed and kReadFailed
  bool folder = false;     // kNotRegular: the path is a folder
  std::uint64_t size = 0;  // bytes: from fstat(), or read when kOk
};

// Feeds the file's bytes to `sink` in chunks. Thread-safe; no exceptions of its own.
[[nodiscard]] RegularFileRead read_regular_file(const std::string& path, std::uint64_t max_bytes,
                                                const std::function<void(std::string_view)>& sink);

}  // namespace evbatch::pipeline
