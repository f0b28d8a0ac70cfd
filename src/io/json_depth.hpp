#pragma once
// Nesting depth of JSON text (private to the library): the JSON readers
// refuse text nested deeper than kMaxJsonDepth before nlohmann's recursive
// parts (dump, the destructor) could exhaust the stack on it.

#include <algorithm>
#include <string_view>

namespace dynkern::detail {

/// The deepest nesting of arrays and objects in `text`, counting brackets
/// outside strings. O(size), no allocation.
inline int json_depth(std::string_view text) {
  int depth = 0;
  int max_depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      max_depth = std::max(max_depth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return max_depth;
}

}  // namespace dynkern::detail
