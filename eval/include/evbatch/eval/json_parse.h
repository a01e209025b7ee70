#pragma once
// Strict JSON parsing: the value nlohmann::json::parse gives, except that an object naming a key
// twice is an error (nlohmann::json::parse keeps the last value without a word).

#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace evbatch::eval {

// "<source>: <path>: <problem>", or "<source>: <problem>" when path is empty: how every error of
// a JSON input names the file and the place.
[[nodiscard]] std::string json_error_message(const std::string& source, const std::string& path,
                                             const std::string& problem);

// A document that parse_json_strict rejects. what() is "<source>: <path>: <message>", or
// "<source>: <message>" when path is empty.
class JsonParseError : public std::runtime_error {
 public:
  enum class Kind {
    kMalformed,     // not JSON (or a number too large for a double), as nlohmann::json::parse
    kDuplicateKey,  // an object has a key twice
  };

  JsonParseError(Kind kind, const std::string& source, const std::string& path,
                 const std::string& message);
  [[nodiscard]] Kind kind() const { return kind_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  // RFC 6901 JSON pointer of the repeated key ("/models/3/id"; "/id" at the top level); empty
  // for malformed JSON.
  [[nodiscard]] const std::string& path() const { return path_; }
  // For malformed JSON, nlohmann's text without its "[json.exception...] " prefix ("parse error
  // at line 4, column 3: syntax error while parsing ..."); for a repeated key, "duplicate key
  // \"id\"" (the key as a JSON string).
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  Kind kind_;
  std::string source_;
  std::string path_;
  std::string message_;
};

// Parses `text` as nlohmann::json::parse(text) does (same values: integers, unsigned integers and
// doubles as nlohmann types them; no comments; nothing but whitespace after the value) and throws
// JsonParseError for malformed JSON or for a key that appears twice in one object. The same key
// in different objects is fine. `source` names the text in error messages (a file path).
[[nodiscard]] nlohmann::json parse_json_strict(std::string_view text, const std::string& source);

}  // namespace evbatch::eval
