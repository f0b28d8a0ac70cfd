#include "dynkern/core/error.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <system_error>

#include "dynkern/core/limits.hpp"

namespace dynkern {

void throw_invalid(std::string_view parameter, std::string_view expected, std::string_view got) {
  std::string message;
  message.reserve(parameter.size() + expected.size() + got.size() + 20);
  message.append(parameter).append(": expected ").append(expected).append(", got ").append(got);
  throw InvalidArgument(message);
}

std::string format_value(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "Inf" : "-Inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string echo_input(std::string_view text) {
  std::string out;
  std::size_t shown = 0;  // characters: a UTF-8 sequence counts once and is never cut
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    const bool continuation = (c & 0xC0) == 0x80;
    if (!continuation) {
      if (shown == kMaxEchoedChars) {
        out += "\xE2\x80\xA6";  // "…" in UTF-8
        break;
      }
      ++shown;
    }
    if (c == 0) {
      out += "\\0";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += ch;
    }
  }
  return out;
}

NumberParse parse_number(std::string_view text, double& value) {
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double v = 0.0;
  const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || r.ptr != digits.data() + digits.size()) return NumberParse::NotANumber;
  if (r.ec == std::errc::result_out_of_range) {
    // from_chars leaves v unchanged here; strtod tells the two directions apart.
    const double s = std::strtod(std::string(digits).c_str(), nullptr);
    return std::isinf(s) ? NumberParse::Overflow : NumberParse::Underflow;
  }
  if (r.ec != std::errc()) return NumberParse::NotANumber;
  value = v;
  return NumberParse::Ok;
}

std::string number_error(NumberParse outcome, std::string_view text) {
  const std::string quoted = "'" + echo_input(text) + "'";
  switch (outcome) {
    case NumberParse::Ok: return "a number";
    case NumberParse::NotANumber: return "not a number (" + quoted + ")";
    case NumberParse::Underflow: return quoted + " underflows (smaller in magnitude than 4.9e-324; write 0)";
    case NumberParse::Overflow: return quoted + " overflows (larger in magnitude than 1.8e308)";
  }
  return "not a number (" + quoted + ")";
}

const char* to_string(Status status) {
  switch (status) {
    case Status::Successful: return "successful";
    case Status::NotComputed: return "not computed";
    case Status::NotPositiveDefinite: return "not positive definite";
    case Status::NotConverging: return "not converging";
    case Status::NumericalIssue: return "numerical issue";
    case Status::InvalidInput: return "invalid input";
  }
  return "unknown status";
}

}  // namespace dynkern
