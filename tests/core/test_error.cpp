// echo_input and parse_number: what error messages quote, and how numbers
// are read everywhere (against std::strtod and hand-written expectations).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"

namespace dynkern {
namespace {

const std::string kEllipsis = "\xE2\x80\xA6";

TEST(EchoInput, ShortTextUnchanged) { EXPECT_EQ(echo_input("abc 1.5"), "abc 1.5"); }

TEST(EchoInput, LongTextCutAt80CharactersWithEllipsis) {
  EXPECT_EQ(echo_input(std::string(80, 'x')), std::string(80, 'x'));
  EXPECT_EQ(echo_input(std::string(81, 'x')), std::string(80, 'x') + kEllipsis);
  EXPECT_EQ(echo_input(std::string(10'000'000, 'y')), std::string(kMaxEchoedChars, 'y') + kEllipsis);
}

TEST(EchoInput, ControlCharactersAndNulEscaped) {
  EXPECT_EQ(echo_input(std::string("1\0a\n\t\x1b", 6)), "1\\0a\\n\\t\\x1b");
}

TEST(EchoInput, Utf8SequencesCountOnceAndAreNeverCut) {
  std::string text;
  for (int i = 0; i < 100; ++i) text += "\xC3\xA9";  // é, two bytes
  EXPECT_EQ(echo_input(text), text.substr(0, 160) + kEllipsis);
}

TEST(ParseNumber, AgreesWithStrtodOnValidNumbers) {
  for (const char* s : {"0", "-0", "1.5", "+2", "1e-310", "4.9e-324", "1.7976931348623157e308", "-3e2", "nan", "inf"}) {
    double v = 7.0;
    ASSERT_EQ(parse_number(s, v), NumberParse::Ok) << s;
    const double want = std::strtod(s[0] == '+' ? s + 1 : s, nullptr);
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(v));
    } else {
      EXPECT_EQ(v, want) << s;
    }
  }
}

TEST(ParseNumber, UnderflowOverflowAndGarbage) {
  double v = 7.0;
  EXPECT_EQ(parse_number("1e-400", v), NumberParse::Underflow);
  EXPECT_EQ(parse_number("-1e-400", v), NumberParse::Underflow);
  EXPECT_EQ(parse_number("1e400", v), NumberParse::Overflow);
  EXPECT_EQ(parse_number("-2e308", v), NumberParse::Overflow);
  for (const char* s : {"", "+", "abc", "1.5x", " 1", "1 ", "0x10", "++1"}) {
    EXPECT_EQ(parse_number(s, v), NumberParse::NotANumber) << "'" << s << "'";
  }
  EXPECT_EQ(v, 7.0);  // untouched on failure
  EXPECT_EQ(number_error(NumberParse::Underflow, "1e-400"), "'1e-400' underflows (smaller in magnitude than 4.9e-324; write 0)");
  EXPECT_EQ(number_error(NumberParse::Overflow, "1e400"), "'1e400' overflows (larger in magnitude than 1.8e308)");
  EXPECT_EQ(number_error(NumberParse::NotANumber, std::string("a\0b", 3)), "not a number ('a\\0b')");
}

}  // namespace
}  // namespace dynkern
