#pragma once
// Small file helpers for the pipeline's outputs.

#include <string>
#include <string_view>

namespace evbatch::pipeline {

// Reads a whole file; throws std::runtime_error naming the file when it cannot.
[[nodiscard]] std::string read_file(const std::string& path);

// Writes via a unique temporary file in the same folder and rename(), so a reader (or a run
// killed half-way) never sees a partial file. Creates the folder when missing.
void write_file_atomic(const std::string& path, std::string_view content);

}  // namespace evbatch::pipeline
