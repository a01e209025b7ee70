#include "evbatch/pipeline/content_hash.h"

#include <xxhash.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "evbatch/pipeline/read_regular_file.h"

namespace evbatch::pipeline {
namespace {

std::string to_hex(XXH128_hash_t hash) {
  XXH128_canonical_t canonical;
  XXH128_canonicalFromHash(&canonical, hash);
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex(kContentHashHexLength, '0');
  for (std::size_t i = 0; i < sizeof(canonical.digest); ++i) {
    hex[2 * i] = kDigits[canonical.digest[i] >> 4];
    hex[2 * i + 1] = kDigits[canonical.digest[i] & 0x0f];
  }
  return hex;
}

}  // namespace

std::string content_hash_hex(std::string_view bytes) {
  return to_hex(XXH3_128bits(bytes.data(), bytes.size()));
}

std::uint64_t content_hash64(std::string_view bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

bool is_content_hash_hex(std::string_view text) {
  if (text.size() != kContentHashHexLength) return false;
  for (const char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

struct ContentHasher::State {
  State() : xxh(XXH3_createState()) {
    if (xxh == nullptr) throw std::bad_alloc();
    XXH3_128bits_reset(xxh);
  }
  ~State() { XXH3_freeState(xxh); }
  State(const State&) = delete;
  State& operator=(const State&) = delete;
  XXH3_state_t* xxh;
};

ContentHasher::ContentHasher() : state_(std::make_unique<State>()) {}
ContentHasher::~ContentHasher() = default;
ContentHasher::ContentHasher(ContentHasher&&) noexcept = default;
ContentHasher& ContentHasher::operator=(ContentHasher&&) noexcept = default;

ContentHasher& ContentHasher::update(std::string_view bytes) {
  XXH3_128bits_update(state_->xxh, bytes.data(), bytes.size());
  return *this;
}

ContentHasher& ContentHasher::update_file(const std::string& path, std::uint64_t max_bytes,
                                          std::uint64_t* size) {
  const RegularFileRead read =
      read_regular_file(path, max_bytes, [this](std::string_view bytes) { update(bytes); });
  switch (read.status) {
    case RegularFileRead::kOk:
      break;
    case RegularFileRead::kOpenFailed:
      throw std::runtime_error("cannot open '" + path + "' for hashing: " + std::strerror(read.error));
    case RegularFileRead::kNotRegular:
      throw std::runtime_error("'" + path + "' is not a regular file" +
                               (read.folder ? std::string(" (a folder)")
                                            : std::string(" (a FIFO, socket or device)")));
    case RegularFileRead::kTooLarge:
      throw std::runtime_error("'" + path + "' is too large: " + std::to_string(read.size) +
                               " bytes, more than the limit of " + std::to_string(max_bytes));
    case RegularFileRead::kGrew:
      throw std::runtime_error("'" + path + "' grew past the limit of " + std::to_string(max_bytes) +
                               " bytes while being hashed");
    case RegularFileRead::kReadFailed:
      throw std::runtime_error("cannot read '" + path + "' for hashing: " + std::strerror(read.error));
  }
  if (size != nullptr) *size = read.size;
  return *this;
}

std::string ContentHasher::hex() const { return to_hex(XXH3_128bits_digest(state_->xxh)); }

}  // namespace evbatch::pipeline
