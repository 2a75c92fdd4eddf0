// Error messages of the HDDL grammar, one per rule that a `must<>` may fail on. The parser
// appends the character it found. Rules without an entry report "syntax error".
#pragma once

#include "grammar/hddl/grammar.hpp"

namespace coplan::hddl_grammar {

template <typename Rule>
inline constexpr const char* error_message = nullptr;

#define COPLAN_HDDL_ERROR(rule, text) \
  template <>                         \
  inline constexpr const char* error_message<rule> = text

COPLAN_HDDL_ERROR(end_of_text,
                  "unexpected character: HDDL text is made of parentheses, names such as "
                  "city-loc-1, variables such as ?v, keywords such as :action, and ';' comments");
#undef COPLAN_HDDL_ERROR

// The control class the parser runs the grammar with: errors carry the table's messages.
template <typename Rule>
struct control : pegtl::normal<Rule> {
  template <typename Input, typename... States>
  [[noreturn]] static void raise(const Input& in, States&&...) {
    if constexpr (error_message<Rule> != nullptr) {
      throw pegtl::parse_error(error_message<Rule>, in);
    } else {
      throw pegtl::parse_error("syntax error", in);
    }
  }
};

}  // namespace coplan::hddl_grammar
