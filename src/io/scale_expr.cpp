#include "motortune/io/scale_expr.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string_view>
#include <system_error>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"

namespace motortune::io {
namespace {

// Nesting limit: a scale is a handful of tokens; a deeper text is a mistake (or a fuzzer) and must not
// exhaust the stack.
constexpr int kMaxDepth = 64;

class Parser {
 public:
  Parser(const std::string& text, const std::string& option) : text_(text), option_(option) {}

  double parse() {
    skip_blanks();
    if (pos_ >= text_.size()) fail("empty expression, expected a number such as 2*pi/400");
    const double value = expression(0);
    skip_blanks();
    if (pos_ < text_.size()) fail("unexpected '" + std::string(1, text_[pos_]) + "'");
    return value;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidArgument(option_ + ": '" + quote_for_message(text_) + "': " + what + " at position " +
                          std::to_string(pos_ + 1) + " (use numbers, pi, + - * / and parentheses)");
  }

  void skip_blanks() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  }

  bool accept(char c) {
    skip_blanks();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }

  double expression(int depth) {
    double value = term(depth);
    while (true) {
      if (accept('+')) value += term(depth);
      else if (accept('-')) value -= term(depth);
      else return value;
    }
  }

  double term(int depth) {
    double value = unary(depth);
    while (true) {
      if (accept('*')) value *= unary(depth);
      else if (accept('/')) value /= unary(depth);
      else return value;
    }
  }

  double unary(int depth) {
    if (depth > kMaxDepth) fail("nested too deeply");
    if (accept('-')) return -unary(depth + 1);
    if (accept('+')) return unary(depth + 1);
    return primary(depth);
  }

  double primary(int depth) {
    skip_blanks();
    if (pos_ >= text_.size()) fail("expected a number, pi or '(' but the text ends");
    const char c = text_[pos_];
    if (c == '(') {
      ++pos_;
      const double value = expression(depth + 1);
      if (!accept(')')) {
        skip_blanks();
        fail(pos_ < text_.size() ? "expected ')' but found '" + std::string(1, text_[pos_]) + "'"
                                 : "missing ')'");
      }
      return value;
    }
    if (std::isalpha(static_cast<unsigned char>(c))) {
      std::size_t end = pos_;
      while (end < text_.size() && std::isalnum(static_cast<unsigned char>(text_[end]))) ++end;
      std::string name = text_.substr(pos_, end - pos_);
      for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (name != "pi") fail("unknown name '" + quote_for_message(text_.substr(pos_, end - pos_), 20) + "'");
      pos_ = end;
      return std::numbers::pi;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      double value = 0.0;
      const char* first = text_.data() + pos_;
      const char* last = text_.data() + text_.size();
      const auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::general);
      if (ec == std::errc::invalid_argument || ptr == first) fail("malformed number");
      if (ec == std::errc::result_out_of_range) {
        // Overflow is an error; underflow to a subnormal or zero is what strtod gives.
        const double back = std::strtod(std::string(first, ptr).c_str(), nullptr);
        if (!std::isfinite(back)) fail("number out of range");
        value = back;
      }
      pos_ = static_cast<std::size_t>(ptr - text_.data());
      if (pos_ < text_.size() && std::isalpha(static_cast<unsigned char>(text_[pos_])))
        fail("a number followed by a name (write 2*pi, not 2pi)");
      return value;
    }
    fail("expected a number, pi or '(' but found '" + quote_for_message(std::string(1, c)) + "'");
  }

  const std::string& text_;
  const std::string& option_;
  std::size_t pos_ = 0;
};

}  // namespace

double evaluate_expression(const std::string& text, const std::string& option) {
  const double value = Parser(text, option).parse();
  if (!std::isfinite(value))
    throw InvalidArgument(option + ": '" + quote_for_message(text) + "' is not finite (a division by zero?)");
  return value;
}

double parse_scale_expression(const std::string& text, const std::string& option) {
  const double value = evaluate_expression(text, option);
  if (value == 0.0) throw InvalidArgument(option + ": '" + quote_for_message(text) + "' is zero; a scale must be non-zero");
  return value;
}

}  // namespace motortune::io
