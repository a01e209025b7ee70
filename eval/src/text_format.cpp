#include "evbatch/eval/text_format.h"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace evbatch::eval {

std::string format_fixed(double value, int decimals) {
  if (decimals < 0 || decimals > 17) {
    throw std::invalid_argument("format_fixed: decimals must be in [0, 17], got " +
                                std::to_string(decimals));
  }
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 512> buffer{};  // 309 integer digits + 17 decimals fit
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                          std::chars_format::fixed, decimals);
  if (error != std::errc()) throw std::runtime_error("format_fixed: to_chars failed");
  std::string text(buffer.data(), end);
  // "-0.000" and "0.000" are the same table entry.
  if (text.size() > 1 && text[0] == '-' && text.find_first_not_of("0.", 1) == std::string::npos) {
    text.erase(0, 1);
  }
  return text;
}

std::string format_ratio(const std::optional<double>& ratio, const std::string& undefined) {
  return ratio ? format_fixed(*ratio, 3) : undefined;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string markdown_cell(const std::string& text) {
  std::string cell;
  for (const char c : text) {
    if (c == '|') {
      cell += "\\|";
    } else if (c == '\n' || c == '\r') {
      cell += ' ';
    } else {
      cell += c;
    }
  }
  return cell;
}

}  // namespace evbatch::eval
