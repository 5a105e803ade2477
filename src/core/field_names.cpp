// rename_fields (keypose/field_names.h): the library's messages with a front-end's names.

#include "keypose/field_names.h"

#include <cctype>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace keypose {

std::string rename_fields(std::string_view message, std::span<const FieldName> names) {
  const auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; };
  // True when a name goes on at `at`: a word character, or a '.' with one after it ("a.b").
  const auto continues = [&](std::size_t at) {
    if (at >= message.size()) return false;
    return word(message[at]) || (message[at] == '.' && at + 1 < message.size() && word(message[at + 1]));
  };
  std::string out;
  out.reserve(message.size());
  std::size_t i = 0;
  while (i < message.size()) {
    const FieldName* match = nullptr;
    if (i == 0 || !continues(i - 1)) {
      for (const FieldName& n : names) {
        if (!n.field.empty() && message.substr(i).starts_with(n.field) && !continues(i + n.field.size())) {
          match = &n;
          break;
        }
      }
    }
    if (match != nullptr) {
      out += match->name;
      i += match->field.size();
    } else {
      out += message[i++];
    }
  }
  return out;
}

}  // namespace keypose
