#include "evbatch/pipeline/skeleton_cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "evbatch/pipeline/content_hash.h"
#include "evbatch/pipeline/read_regular_file.h"

namespace evbatch::pipeline {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kMagic = "EVBSKEL";
constexpr std::string_view kEntrySuffix = ".skel";
// Temp files start with a dot so listings of entries skip them and sweeps can find them.
constexpr std::string_view kTemporaryPrefix = ".tmp.";
// A valid header is ~60 bytes; anything without a newline this early is not ours.
constexpr std::size_t kMaxHeaderBytes = 128;

std::string os_error(int error_number) { return std::strerror(error_number); }

[[noreturn]] void throw_io(int error_number, const std::string& message) {
  throw std::system_error(error_number, std::generic_category(), message);
}

bool parse_decimal(std::string_view text, std::uint64_t* value) {
  if (text.empty() || (text.size() > 1 && text[0] == '0')) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

// Splits on single spaces; returns false unless there are exactly `count` non-empty fields.
bool split_fields(std::string_view line, std::string_view* fields, std::size_t count) {
  std::size_t n = 0;
  std::size_t start = 0;
  for (;;) {
    const std::size_t space = line.find(' ', start);
    const std::string_view field = line.substr(
        start, space == std::string_view::npos ? std::string_view::npos : space - start);
    if (field.empty() || n == count) return false;
    fields[n++] = field;
    if (space == std::string_view::npos) break;
    start = space + 1;
  }
  return n == count;
}

std::string unique_temporary_name(const std::string& key) {
  static std::atomic<std::uint64_t> counter{0};
  std::random_device entropy;
  const std::uint64_t random = (std::uint64_t{entropy()} << 32) ^ entropy();
  const std::size_t thread_hash = std::hash<std::thread::id>{}(std::this_thread::get_id());
  char suffix[96];
  std::snprintf(suffix, sizeof(suffix), ".%ld.%zx.%llu.%016llx", static_cast<long>(::getpid()),
                thread_hash, static_cast<unsigned long long>(counter.fetch_add(1)),
                static_cast<unsigned long long>(random));
  return std::string(kTemporaryPrefix) + key + suffix;
}

void write_all(int fd, std::string_view bytes, const std::string& path) {
  while (!bytes.empty()) {
    const ssize_t wrote = ::write(fd, bytes.data(), bytes.size());
    if (wrote < 0) {
      if (errno == EINTR) continue;
      throw_io(errno, "cannot write cache temp file '" + path + "'");
    }
    bytes.remove_prefix(static_cast<std::size_t>(wrote));
  }
}

void sync_directory(const std::string& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  // Best effort: the entry is already in place; a failed directory sync only weakens durability
  // across power loss, which the next load's checks would catch anyway.
  (void)::fsync(fd);
  ::close(fd);
}

bool is_shard_name(const std::string& name) {
  const auto is_hex = [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); };
  return name.size() == 2 && is_hex(name[0]) && is_hex(name[1]);
}

}  // namespace

std::string make_cache_key(std::string_view mesh_bytes_hash, std::string_view canonical_params_json,
                           int format_version) {
  ContentHasher hasher;
  hasher.update("evbatch-skeleton-cache-key\n");
  const std::string version = std::to_string(format_version);
  for (const std::string_view field :
       {mesh_bytes_hash, canonical_params_json, std::string_view(version)}) {
    hasher.update(std::to_string(field.size())).update(":").update(field).update("\n");
  }
  return hasher.hex();
}

SkeletonCache::SkeletonCache(std::string directory, SkeletonCacheOptions options)
    : directory_(std::move(directory)), options_(options) {
  if (directory_.empty()) throw std::invalid_argument("skeleton cache directory is empty");
  std::error_code error;
  if (!options_.read_only) fs::create_directories(directory_, error);
  if (error || !fs::is_directory(directory_)) {
    throw std::runtime_error("cannot create skeleton cache directory '" + directory_ +
                             "': " + (error ? error.message() : "not a directory"));
  }
}

std::string SkeletonCache::entry_path(const std::string& key) const {
  if (!is_content_hash_hex(key)) {
    throw std::invalid_argument("skeleton cache key '" + key +
                                "' is not a 32-digit lowercase hex content hash");
  }
  return directory_ + "/" + key.substr(0, 2) + "/" + key + std::string(kEntrySuffix);
}

SkeletonCache::LoadResult SkeletonCache::load(const std::string& key) const {
  const std::string path = entry_path(key);
  LoadResult result;
  auto corrupt = [&](const std::string& problem) {
    result.status = LoadResult::kCorrupt;
    result.problem = "cache entry '" + path + "': " + problem;
    return result;
  };

  std::string contents;
  const RegularFileRead read = read_regular_file(
      path, kMaxSkeletonCacheEntryBytes, [&](std::string_view bytes) { contents.append(bytes); });
  if (read.status == RegularFileRead::kOpenFailed && read.error == ENOENT) {
    result.status = LoadResult::kMiss;
    return result;
  }
  switch (read.status) {
    case RegularFileRead::kOk:
      break;
    case RegularFileRead::kNotRegular:
      return corrupt("not a regular file");
    case RegularFileRead::kTooLarge:
      return corrupt("entry is " + std::to_string(read.size) + " bytes, more than any skeleton (" +
                     std::to_string(kMaxSkeletonCacheEntryBytes) + " at most); not read");
    case RegularFileRead::kGrew:
      return corrupt("grew past " + std::to_string(kMaxSkeletonCacheEntryBytes) +
                     " bytes while being read");
    case RegularFileRead::kOpenFailed:
    case RegularFileRead::kReadFailed:
      return corrupt("cannot read: " + os_error(read.error));
  }
  if (contents.empty()) return corrupt("bad header: file is empty");
  const std::size_t newline = contents.find('\n');
  if (newline == std::string::npos || newline > kMaxHeaderBytes) {
    return corrupt("bad header: no header line in the first " + std::to_string(kMaxHeaderBytes) +
                   " bytes");
  }
  const std::string_view header(contents.data(), newline);
  std::string_view fields[5];
  if (header.substr(0, kMagic.size() + 3) == std::string(kMagic) + " 1 ") {
    result.status = LoadResult::kMiss;  // an older evbatch's entry: replaced without a warning
    return result;
  }
  if (!split_fields(header, fields, 5)) {
    return corrupt("bad header: expected '" + std::string(kMagic) +
                   " <version> <key> <size> <checksum>'");
  }
  if (fields[0] != kMagic) return corrupt("bad header: magic is not " + std::string(kMagic));
  std::uint64_t version = 0;
  if (!parse_decimal(fields[1], &version)) {
    return corrupt("bad header: format version '" + std::string(fields[1]) + "' is not a number");
  }
  if (version != static_cast<std::uint64_t>(kSkeletonCacheFormatVersion)) {
    return corrupt("unknown format version " + std::to_string(version) + " (this build reads " +
                   std::to_string(kSkeletonCacheFormatVersion) + ")");
  }
  // The entry names the key it was stored under: an entry copied or renamed onto another key's
  // path is somebody else's skeleton, however intact its bytes.
  if (fields[2] != key) {
    return corrupt("belongs to key " + std::string(fields[2]) + ", not " + key +
                   " (copied or renamed from another entry)");
  }
  std::uint64_t expected_size = 0;
  if (!parse_decimal(fields[3], &expected_size)) {
    return corrupt("bad header: payload size '" + std::string(fields[3]) + "' is not a number");
  }
  if (!is_content_hash_hex(fields[4])) {
    return corrupt("bad header: checksum '" + std::string(fields[4]) + "' is not 32 hex digits");
  }
  const std::uint64_t actual_size = contents.size() - newline - 1;
  if (actual_size < expected_size) {
    return corrupt("truncated: expected " + std::to_string(expected_size) + " payload bytes, got " +
                   std::to_string(actual_size));
  }
  if (actual_size > expected_size) {
    return corrupt("trailing data: expected " + std::to_string(expected_size) +
                   " payload bytes, got " + std::to_string(actual_size));
  }
  const std::string_view payload(contents.data() + newline + 1, actual_size);
  const std::string actual_checksum = content_hash_hex(payload);
  if (actual_checksum != fields[4]) {
    return corrupt("checksum mismatch: header says " + std::string(fields[4]) +
                   ", payload hashes to " + actual_checksum);
  }
  result.status = LoadResult::kHit;
  result.payload.assign(payload);
  return result;
}

void SkeletonCache::store(const std::string& key, std::string_view payload) const {
  if (options_.read_only) return;
  const std::string path = entry_path(key);
  const std::string shard = directory_ + "/" + key.substr(0, 2);
  std::error_code mkdir_error;
  fs::create_directories(shard, mkdir_error);
  if (mkdir_error) {
    throw_io(mkdir_error.value(), "cannot create cache shard directory '" + shard + "'");
  }

  const std::string temporary = shard + "/" + unique_temporary_name(key);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw_io(errno, "cannot create cache temp file '" + temporary + "'");
  }
  bool fd_open = true;  // so the error path never closes a descriptor number twice
  try {
    const std::string header =
        std::string(kMagic) + " " + std::to_string(kSkeletonCacheFormatVersion) + " " + key + " " +
        std::to_string(payload.size()) + " " + content_hash_hex(payload) + "\n";
    write_all(fd, header, temporary);
    write_all(fd, payload, temporary);
    if (options_.sync_to_disk && ::fsync(fd) != 0) {
      throw_io(errno, "cannot fsync cache temp file '" + temporary + "'");
    }
    fd_open = false;
    if (::close(fd) != 0) {
      throw_io(errno, "cannot close cache temp file '" + temporary + "'");
    }
  } catch (...) {
    if (fd_open) ::close(fd);
    ::unlink(temporary.c_str());
    throw;
  }
  // rename() atomically replaces any existing entry: concurrent readers keep the old inode.
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw_io(error, "cannot move cache temp file '" + temporary + "' to '" + path + "'");
  }
  if (options_.sync_to_disk) sync_directory(shard);
}

SkeletonCache::SweepResult SkeletonCache::sweep_temporaries() const {
  SweepResult result;
  const auto now = fs::file_time_type::clock::now();
  std::error_code error;
  for (const fs::directory_entry& shard : fs::directory_iterator(directory_, error)) {
    if (!shard.is_directory(error) || !is_shard_name(shard.path().filename().string())) continue;
    std::error_code shard_error;
    for (const fs::directory_entry& file : fs::directory_iterator(shard.path(), shard_error)) {
      const std::string name = file.path().filename().string();
      if (name.compare(0, kTemporaryPrefix.size(), kTemporaryPrefix) != 0) continue;
      std::error_code file_error;
      const auto modified = fs::last_write_time(file.path(), file_error);
      if (file_error) continue;  // vanished: its writer renamed it meanwhile
      if (now - modified > options_.stale_temporary_age) {
        if (fs::remove(file.path(), file_error)) ++result.temporaries_removed;
      } else {
        ++result.temporaries_kept;
      }
    }
  }
  return result;
}

}  // namespace evbatch::pipeline
