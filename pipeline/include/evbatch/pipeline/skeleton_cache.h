#pragma once
// Content-addressed on-disk cache of extracted skeletons (or any payload), safe for several
// processes sharing one directory. Entries live at <dir>/<first 2 key hex>/<key>.skel and are
// replaced atomically (write temp file, fsync, rename), so readers see a whole old or a whole new
// entry, never a mix. Each entry starts with one header line
//   EVBSKEL <format version> <key> <payload bytes> <XXH3-128 of payload, 32 hex>\n
// followed by the payload; load() verifies all of it (an entry under another key's name too) and
// reports damage instead of returning it.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace evbatch::pipeline {

// Version of the entry container (the header line above). Bump when the header changes.
inline constexpr int kSkeletonCacheFormatVersion = 2;
// No skeleton entry is larger: bigger files are reported as damaged without being read.
inline constexpr std::uint64_t kMaxSkeletonCacheEntryBytes = std::uint64_t{256} << 20;

// Cache key for a skeleton: XXH3-128 over the mesh content hash, the canonical extraction
// parameters and the payload format version, each length-prefixed so distinct inputs never
// concatenate to the same bytes. `canonical_params_json` must be canonical (e.g.
// nlohmann::json::dump() of an object: keys sorted, shortest round-trip doubles).
[[nodiscard]] std::string make_cache_key(std::string_view mesh_bytes_hash,
                                         std::string_view canonical_params_json,
                                         int format_version);

struct SkeletonCacheOptions {
  // fsync the temp file before the rename and the shard directory after it, so an entry
  // survives a crash or power loss whole. Off only for throwaway caches.
  bool sync_to_disk = true;
  // sweep_temporaries() removes temp files older than this (a writer that died mid-store).
  std::chrono::seconds stale_temporary_age{3600};
  // Read what is there and never write (a cache on a read-only file system); store() does
  // nothing and the folder is not created.
  bool read_only = false;
};

class SkeletonCache {
 public:
  struct LoadResult {
    enum Status { kHit, kMiss, kCorrupt };
    Status status = kMiss;
    std::string payload;  // set only for kHit
    std::string problem;  // set only for kCorrupt: names the entry file and what is wrong
  };

  struct SweepResult {
    int temporaries_removed = 0;  // stale temp files deleted
    int temporaries_kept = 0;     // temp files younger than the age limit (writes in flight)
  };

  // Creates `directory` (and parents) when missing; throws std::runtime_error naming it on failure.
  explicit SkeletonCache(std::string directory, SkeletonCacheOptions options = {});

  [[nodiscard]] const std::string& directory() const { return directory_; }
  // <dir>/<key[0:2]>/<key>.skel. Throws std::invalid_argument unless `key` is 32 lowercase hex
  // (keeps arbitrary strings from escaping the cache directory).
  [[nodiscard]] std::string entry_path(const std::string& key) const;

  // kMiss when no entry exists; kCorrupt (with `problem`) when the entry is unreadable or fails a
  // check (bad header, unknown format version, truncated, trailing bytes, checksum mismatch).
  // The caller recomputes and store()s over a corrupt entry. Thread- and process-safe.
  [[nodiscard]] LoadResult load(const std::string& key) const;

  // Atomically creates or replaces the entry for `key`. Throws std::system_error (the errno, and a
  // message naming the file) on I/O failure: the temp file is removed, an existing entry is left
  // untouched.
  void store(const std::string& key, std::string_view payload) const;

  // Deletes temp files left behind by writers that died, older than
  // options.stale_temporary_age. Never touches entries.
  SweepResult sweep_temporaries() const;

 private:
  std::string directory_;
  SkeletonCacheOptions options_;
};

}  // namespace evbatch::pipeline
