// Terminal rules the grammar builds on, written by hand where PEGTL's own would be slow: PEGTL's
// `string` compares through a call to memcmp, which costs more than the whole test of a short
// keyword. Each rule analyses as the PEGTL rule it replaces, so `analyze<grammar>()` sees no
// difference.
#pragma once

#include <tao/pegtl.hpp>

namespace coplan::grammar {

// The bytes Cs..., compared one by one in line.
template <char... Cs>
struct chars {
  using rule_t = tao::pegtl::internal::string<Cs...>;
  using subs_t = tao::pegtl::empty_list;
  static_assert(((Cs != '\n' && Cs != '\r') && ...), "a keyword cannot span lines");

  template <int Eol>
  static constexpr bool can_match_eol = false;

  template <typename Input>
  [[nodiscard]] static bool match(Input& in) noexcept {
    constexpr std::size_t n = sizeof...(Cs);
    if (in.size(n) < n) return false;
    const char* p = in.current();
    std::size_t i = 0;
    if (!((p[i++] == Cs) && ...)) return false;
    in.bump_in_this_line(n);
    return true;
  }
};

// The same for the text of a TAO_PEGTL_STRING.
template <typename Text>
struct inline_text;
template <char... Cs>
struct inline_text<tao::pegtl::ascii::string<Cs...>> : chars<Cs...> {};

}  // namespace coplan::grammar
