#include "evbatch/eval/method.h"

#include <algorithm>

namespace evbatch::eval {

std::optional<Method> method_from_name(std::string_view text) {
  for (const Method m : kAllMethods) {
    if (text == name(m)) return m;
  }
  return std::nullopt;
}

std::string method_title(std::string_view method_name) {
  if (const std::optional<Method> m = method_from_name(method_name)) return title(*m);
  std::string text(method_name);
  std::replace(text.begin(), text.end(), '_', ' ');
  return text;
}

std::string method_names() {
  std::string out;
  for (const Method m : kAllMethods) out += (out.empty() ? "" : ", ") + std::string(name(m));
  return out;
}

}  // namespace evbatch::eval
