#include "evbatch/eval/json_parse.h"

#include <cstddef>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

namespace evbatch::eval {
namespace {

using nlohmann::json;

// One reference token of a JSON pointer (RFC 6901): '~' is written "~0" and '/' "~1".
std::string pointer_token(const std::string& text) {
  std::string token;
  for (const char c : text) {
    if (c == '~') {
      token += "~0";
    } else if (c == '/') {
      token += "~1";
    } else {
      token += c;
    }
  }
  return token;
}

// SAX handler that builds the value the way nlohmann's own DOM parser does, on a stack of the
// open arrays and objects, and stops at the first key an open object already has.
class StrictDomBuilder {
 public:
  explicit StrictDomBuilder(const std::string& source) : source_(source) {}

  json take_result() { return std::move(root_); }

  bool null() { return add(json(nullptr)); }
  bool boolean(bool value) { return add(json(value)); }
  bool number_integer(json::number_integer_t value) { return add(json(value)); }
  bool number_unsigned(json::number_unsigned_t value) { return add(json(value)); }
  bool number_float(json::number_float_t value, const json::string_t& /*text*/) {
    return add(json(value));
  }
  bool string(json::string_t& value) { return add(json(std::move(value))); }
  bool binary(json::binary_t& value) { return add(json(std::move(value))); }

  bool start_object(std::size_t /*elements*/) { return open(json::object()); }
  bool start_array(std::size_t /*elements*/) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(json::string_t& key) {
    Open& object = open_.back();
    if (object.value->find(key) != object.value->end()) {
      throw JsonParseError(JsonParseError::Kind::kDuplicateKey, source_,
                           pointer_to_open() + "/" + pointer_token(key),
                           "duplicate key " + json(key).dump());
    }
    // The slot is created now, as in nlohmann's DOM parser; the next value fills it.
    object.slot = &(*object.value)[key];
    object.key = std::move(key);
    return true;
  }

  bool parse_error(std::size_t /*position*/, const std::string& /*last_token*/,
                   const json::exception& error) {
    // what() is "[json.exception.parse_error.101] parse error at line L, column C: ...", or for
    // a number too large for a double "[json.exception.out_of_range.406] number overflow ...".
    std::string detail = error.what();
    const auto prefix_end = detail.find("] ");
    if (detail.rfind("[json.exception.", 0) == 0 && prefix_end != std::string::npos) {
      detail = detail.substr(prefix_end + 2);
    }
    throw JsonParseError(JsonParseError::Kind::kMalformed, source_, "", detail);
  }

 private:
  // An array or object being filled; `slot` and `key` are an object's current member.
  struct Open {
    json* value = nullptr;
    json* slot = nullptr;
    std::string key;
  };

  // Puts `value` where the parser is: the document itself, the next array element or the
  // current object member. Returns where it went.
  json& place(json&& value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return root_;
    }
    Open& parent = open_.back();
    if (parent.value->is_array()) {
      parent.value->push_back(std::move(value));
      return parent.value->back();
    }
    *parent.slot = std::move(value);
    return *parent.slot;
  }

  bool add(json&& value) {
    place(std::move(value));
    return true;
  }

  // Elements are only ever added to the innermost open container, so the pointers on the stack
  // stay valid until their container closes.
  bool open(json&& empty_container) {
    open_.push_back(Open{&place(std::move(empty_container)), nullptr, {}});
    return true;
  }

  bool close() {
    open_.pop_back();
    return true;
  }

  // JSON pointer of the innermost open container: the member key or element index each
  // enclosing container is at.
  std::string pointer_to_open() const {
    std::string pointer;
    for (std::size_t i = 0; i + 1 < open_.size(); ++i) {
      const Open& container = open_[i];
      pointer += "/";
      pointer += container.value->is_array() ? std::to_string(container.value->size() - 1)
                                             : pointer_token(container.key);
    }
    return pointer;
  }

  const std::string& source_;
  json root_;
  std::vector<Open> open_;
};

}  // namespace

std::string json_error_message(const std::string& source, const std::string& path,
                               const std::string& problem) {
  std::string text = source + ": ";
  if (!path.empty()) text += path + ": ";
  return text + problem;
}

JsonParseError::JsonParseError(Kind kind, const std::string& source, const std::string& path,
                               const std::string& message)
    : std::runtime_error(json_error_message(source, path, message)),
      kind_(kind),
      source_(source),
      path_(path),
      message_(message) {}

json parse_json_strict(std::string_view text, const std::string& source) {
  StrictDomBuilder builder(source);
  // strict: only whitespace may follow the value; comments are not JSON. Both as in json::parse.
  json::sax_parse(text.data(), text.data() + text.size(), &builder, json::input_format_t::json,
                  /*strict=*/true, /*ignore_comments=*/false);
  return builder.take_result();
}

}  // namespace evbatch::eval
