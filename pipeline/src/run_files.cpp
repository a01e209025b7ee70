#include "evbatch/pipeline/run_files.h"

#include <filesystem>
#include <stdexcept>

#include "evbatch/pipeline/content_hash.h"
#include "evbatch/pipeline/file_util.h"

namespace evbatch::pipeline {
using nlohmann::json;

json read_json_file(const std::string& path, std::uint64_t max_bytes) {
  const std::string text = read_file(path, max_bytes);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": invalid JSON: " + e.what());
  }
}

std::string pair_file_bytes(const eval::PairFile& file) {
  json j = eval::to_json(file);
  j["checksum"] = content_hash_hex(j.dump(1));
  return j.dump(1) + "\n";
}

void write_pair_file(const std::string& path, const eval::PairFile& file) {
  write_file_atomic(path, pair_file_bytes(file));
}

eval::PairFile read_pair_file(const std::string& path) {
  return eval::pair_file_from_json(read_json_file(path), path);
}

std::optional<eval::PairFile> read_pair_file_if_current(const std::string& path,
                                                        const std::string& fingerprint) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return std::nullopt;
  try {
    json j = read_json_file(path);
    if (!j.is_object() || j.value("fingerprint", "") != fingerprint) return std::nullopt;
    const std::string checksum = j.value("checksum", "");
    j.erase("checksum");
    if (checksum != content_hash_hex(j.dump(1))) return std::nullopt;  // edited: recompute
    return eval::pair_file_from_json(j, path);
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable or partial: recompute
  }
}

void write_models_file(const std::string& path, const std::vector<eval::ModelRecord>& records) {
  write_file_atomic(path, eval::models_file_text(records));
}

std::vector<eval::ModelRecord> read_models_file(const std::string& path) {
  return eval::models_file_from_json(read_json_file(path), path);
}

}  // namespace evbatch::pipeline
