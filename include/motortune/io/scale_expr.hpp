// motortune I/O — arithmetic for the command line's scale options (--time-scale, --input-scale,
// --output-scale): `2*pi/400` (encoder counts → rad), `1e-6` (µs → s), `12/255` (8-bit PWM → V).
//
// Grammar (spaces and tabs allowed between tokens):
//   expr   := term (('+' | '-') term)*
//   term   := unary (('*' | '/') unary)*
//   unary  := ('-' | '+') unary | primary
//   primary:= NUMBER | 'pi' | '(' expr ')'
// NUMBER is a C-locale decimal (`400`, `.5`, `1e-6`, `2.5E3`); `pi` is π (case-insensitive). Usual
// precedence, left-associative; evaluated in double precision. Nothing else is accepted (no other
// names, no '^', no implicit multiplication such as `2pi`).
//
// Errors: InvalidArgument "OPTION: 'TEXT': WHAT at position P" (P 1-based, a character of TEXT), for a
// syntax error, and "OPTION: 'TEXT' is not finite" / "... is zero" when the value cannot be a scale.
// Thread safety: pure functions.
#pragma once

#include <string>

namespace motortune::io {

/// The value of `text` (grammar above). `option` names the option in messages ("--output-scale").
/// Throws InvalidArgument on a syntax error or a non-finite result (1/0).
double evaluate_expression(const std::string& text, const std::string& option);

/// evaluate_expression, and the value must be finite and non-zero (a scale factor).
double parse_scale_expression(const std::string& text, const std::string& option);

}  // namespace motortune::io
