#include "dynkern/core/error.hpp"

#include <charconv>
#include <cmath>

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
