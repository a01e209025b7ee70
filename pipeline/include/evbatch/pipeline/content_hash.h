#pragma once
// Content hashes (XXH3, 128 bit) for cache keys and entry checksums. Hex form: 32 lowercase hex
// digits, high 64 bits first (the canonical big-endian form `xxhsum -H2` prints).

#include <cstddef>
#include <memory>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace evbatch::pipeline {

// Number of hex digits in a content hash.
inline constexpr std::size_t kContentHashHexLength = 32;

// XXH3-128 of `bytes` as 32 lowercase hex digits.
[[nodiscard]] std::string content_hash_hex(std::string_view bytes);

// XXH3-64 of `bytes`: a small hash to combine (e.g. summed over a set's members).
[[nodiscard]] std::uint64_t content_hash64(std::string_view bytes);

// True when `text` has the shape of a content hash (32 lowercase hex digits).
[[nodiscard]] bool is_content_hash_hex(std::string_view text);

// Streaming XXH3-128: update() any number of times, then hex(). Hashing a sequence of chunks
// gives the same value as content_hash_hex() of their concatenation. Move-only.
class ContentHasher {
 public:
  ContentHasher();
  ~ContentHasher();
  ContentHasher(ContentHasher&&) noexcept;
  ContentHasher& operator=(ContentHasher&&) noexcept;
  ContentHasher(const ContentHasher&) = delete;
  ContentHasher& operator=(const ContentHasher&) = delete;

  ContentHasher& update(std::string_view bytes);
  // Feeds the whole file; throws std::runtime_error naming `path` and the problem when it cannot
  // be opened or read, is not a regular file (a FIFO or a device is refused without blocking), or
  // holds more than `max_bytes`. `*size` receives the bytes fed.
  ContentHasher& update_file(const std::string& path,
                             std::uint64_t max_bytes = std::numeric_limits<std::uint64_t>::max(),
                             std::uint64_t* size = nullptr);
  // Digest of everything fed so far; the hasher stays usable.
  [[nodiscard]] std::string hex() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace evbatch::pipeline
