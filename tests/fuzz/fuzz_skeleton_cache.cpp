// Fuzzes the skeleton cache's entry loader (evbatch::pipeline::SkeletonCache::load) and the first steps of
// what the pipeline does with a hit (take_payload in model_stage.cpp: parse the payload, check its
// format and version, read its "skeleton" with skeleton_from_json). Each input is used twice:
//   1. as the raw bytes of an entry file: load() must not throw, a corrupt entry must say why,
//      and a hit's payload must be exactly the bytes after the header line;
//   2. as a payload: store() it, load() it back (must be a hit with the same bytes), then read it
//      the pipeline's way (a thrown std::exception there is a rejection, fine).

#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

#include "evbatch/pipeline/extract_worker.h"
#include "evbatch/pipeline/skeleton_cache.h"
#include "evbatch/pipeline/skeleton_io.h"
#include "fuzz_support.h"

namespace {

using evbatch::pipeline::SkeletonCache;
using evbatch::fuzz::invariant_failed;

constexpr const char* kKey = evbatch::fuzz::kCacheKey;

// The pipeline's reading of a cache payload, up to the skeleton; throws on a malformed one.
void read_payload(const std::string& text, const std::string& source) {
  const nlohmann::json payload = nlohmann::json::parse(text);
  if (payload.value("format", "") != "evbatch.skeleton_extraction" ||
      payload.value("version", 0) != evbatch::pipeline::kExtractionPayloadVersion) {
    throw std::runtime_error(source + ": not an evbatch skeleton extraction payload");
  }
  (void)evbatch::pipeline::skeleton_from_json(payload.at("skeleton"), source);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const evbatch::fuzz::ScratchDir scratch("skeleton_cache");
  static const SkeletonCache cache(scratch.file("cache"), {.sync_to_disk = false});
  static const std::string entry = cache.entry_path(kKey);
  static const bool shard_made = [] {
    std::filesystem::create_directories(std::filesystem::path(entry).parent_path());
    return true;
  }();
  (void)shard_made;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);

  // 1. The input as an entry file.
  evbatch::fuzz::write_bytes(entry, data, size);
  SkeletonCache::LoadResult raw;
  try {
    raw = cache.load(kKey);
  } catch (const std::exception& e) {
    invariant_failed(std::string("load() threw instead of reporting a corrupt entry: ") + e.what());
  }
  if (raw.status == SkeletonCache::LoadResult::kCorrupt && raw.problem.empty()) {
    invariant_failed("corrupt entry without a problem");
  }
  if (raw.status == SkeletonCache::LoadResult::kHit) {
    const std::size_t newline = bytes.find('\n');
    if (newline == std::string_view::npos || raw.payload != bytes.substr(newline + 1)) {
      invariant_failed("hit payload is not the bytes after the header");
    }
    try {
      read_payload(raw.payload, entry);
    } catch (const std::exception&) {
    }
  }

  // 2. The input as a payload.
  cache.store(kKey, bytes);
  const SkeletonCache::LoadResult stored = cache.load(kKey);
  if (stored.status != SkeletonCache::LoadResult::kHit || stored.payload != bytes) {
    invariant_failed("stored payload not loaded back intact: " + stored.problem);
  }
  try {
    read_payload(stored.payload, entry);
  } catch (const std::exception&) {
  }
  return 0;
}
