#pragma once
// Content hashes (XXH3, 128 bit) for cache keys and entry checksums. Hex form: 32 lowercase hex
// digits, high 64 bits first (the canonical big-endian form `xxhsum -H2` prints).

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace evbatch {

// Number of hex digits in a content hash.
inline constexpr std::size_t kContentHashHexLength = 32;

// XXH3-128 of `bytes` as 32 lowercase hex digits.
[[nodiscard]] std::string content_hash_hex(std::string_view bytes);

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
  // Feeds the whole file; throws std::runtime_error naming `path` and the OS error when it
  // cannot be opened or read.
  ContentHasher& update_file(const std::string& path);
  // Digest of everything fed so far; the hasher stays usable.
  [[nodiscard]] std::string hex() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace evbatch
