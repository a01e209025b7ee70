#pragma once
// Reading and writing a run's files through their typed model (eval/run_files.h): the one place
// that turns those structs into bytes on disk and back. Writes are atomic (write_file_atomic);
// reads throw std::runtime_error naming the file and the problem.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "evbatch/eval/run_files.h"

namespace evbatch::pipeline {

// A JSON file of at most `max_bytes`; the error names the file (and says "invalid JSON").
[[nodiscard]] nlohmann::json read_json_file(const std::string& path,
                                            std::uint64_t max_bytes = std::uint64_t{1} << 30);

// pairs/<A>__<B>.json: the file's bytes, with a checksum over the rest of it, so that --resume
// and merge never reuse a pair file whose answer or counts were edited after it was written.
[[nodiscard]] std::string pair_file_bytes(const eval::PairFile& file);
void write_pair_file(const std::string& path, const eval::PairFile& file);
// Throws for an unreadable file or one that is not a pair file.
[[nodiscard]] eval::PairFile read_pair_file(const std::string& path);
// For --resume: the file when it exists, parses, carries `fingerprint` and its checksum matches;
// otherwise nullopt (the pair is computed again).
[[nodiscard]] std::optional<eval::PairFile> read_pair_file_if_current(const std::string& path,
                                                                      const std::string& fingerprint);

void write_models_file(const std::string& path, const std::vector<eval::ModelRecord>& records);
[[nodiscard]] std::vector<eval::ModelRecord> read_models_file(const std::string& path);

}  // namespace evbatch::pipeline
