#pragma once
// Checks of JSON text before it is parsed (private to the library): the
// nesting depth — the JSON readers refuse text nested deeper than
// kMaxJsonDepth before nlohmann's recursive parts (dump, the destructor)
// could exhaust the stack on it — and numbers that underflow, which
// nlohmann would read as 0 while every other reader of dynkern refuses them.

#include <algorithm>
#include <string_view>

#include "dynkern/core/error.hpp"

namespace dynkern::detail {

/// Calls `visit(i)` for every index i of `text` outside JSON string
/// literals (their quotes and escapes skipped). `visit` returns the last
/// index it consumed (i, or more to skip a token; text.size() stops the
/// scan). O(size), no allocation.
template <class Visit>
void scan_outside_strings(std::string_view text, Visit&& visit) {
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
    } else {
      i = visit(i);
    }
  }
}

/// The deepest nesting of arrays and objects in `text`, counting brackets
/// outside strings. O(size), no allocation.
inline int json_depth(std::string_view text) {
  int depth = 0;
  int max_depth = 0;
  scan_outside_strings(text, [&](std::size_t i) {
    const char c = text[i];
    if (c == '[' || c == '{') {
      max_depth = std::max(max_depth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
    return i;
  });
  return max_depth;
}

/// The first number outside strings that underflows a double (1e-400), or
/// an empty view. O(size).
inline std::string_view json_underflow(std::string_view text) {
  std::string_view found;
  scan_outside_strings(text, [&](std::size_t i) {
    const char c = text[i];
    if (c != '-' && (c < '0' || c > '9')) return i;
    std::size_t end = i;
    bool exponent = false;
    while (end < text.size() && std::string_view("0123456789+-.eE").find(text[end]) != std::string_view::npos) {
      exponent = exponent || text[end] == 'e' || text[end] == 'E';
      ++end;
    }
    const std::string_view number = text.substr(i, end - i);
    double value = 0.0;
    if (exponent && parse_number(number, value) == NumberParse::Underflow) {
      found = number;
      return text.size();
    }
    return end - 1;
  });
  return found;
}

}  // namespace dynkern::detail
