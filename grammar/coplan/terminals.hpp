// Terminal rules the grammar builds on, written by hand where PEGTL's combinators cost more than
// the text they test: PEGTL's `string` compares through a call to memcmp, and white space and
// names are matched one character class at a time. Each rule analyses as the PEGTL rule it
// stands for (its `rule_t`), so `analyze<grammar>()` checks the same grammar, and it matches
// the same text.
#pragma once

#include <array>
#include <tao/pegtl.hpp>

namespace coplan::grammar {

namespace terminal {

// Bytes of ASCII names after the first: letters, digits and '_'.
inline constexpr auto kNameByte = [] {
  std::array<bool, 256> t{};
  for (int c = 'a'; c <= 'z'; ++c) t[c] = t[c - 'a' + 'A'] = true;
  for (int c = '0'; c <= '9'; ++c) t[c] = true;
  t['_'] = true;
  return t;
}();

// PEGTL's `space`: ' ', '\t', '\n', '\v', '\f', '\r'.
inline constexpr auto kSpace = [] {
  std::array<bool, 256> t{};
  for (char c : {' ', '\t', '\n', '\v', '\f', '\r'}) t[static_cast<unsigned char>(c)] = true;
  return t;
}();

inline bool is_name_byte(char c) {
  return kNameByte[static_cast<unsigned char>(c)];
}
inline bool is_ascii(char c) {
  return static_cast<unsigned char>(c) < 0x80;
}

}  // namespace terminal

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

// A hand-written rule that stands for `Generic`: `analyze<grammar>()` sees `Generic`.
template <typename Generic>
struct analysed_as {
  using rule_t = typename Generic::rule_t;
  using subs_t = typename Generic::subs_t;
};

// White space, `//` comments to the end of the line and `/* */` comments, as `Generic` says;
// an unterminated block comment fails `CommentEnd` (with its error message) right after `/*`.
template <typename CommentEnd, typename Generic>
struct fast_skip : analysed_as<Generic> {
  template <tao::pegtl::apply_mode A, tao::pegtl::rewind_mode M,
            template <typename...> class Action, template <typename...> class Control,
            typename Input, typename... States>
  [[nodiscard]] static bool match(Input& in, States&&... st) {
    const char* p = in.current();
    const char* const end = in.end();
    for (;;) {
      while (p < end && terminal::kSpace[static_cast<unsigned char>(*p)]) ++p;
      if (end - p < 2 || p[0] != '/') break;
      if (p[1] == '/') {
        while (p < end && *p != '\n') ++p;
        if (p < end) ++p;
      } else if (p[1] == '*') {
        const char* close = nullptr;
        for (const char* q = p + 2; q + 1 < end; ++q) {
          if (q[0] == '*' && q[1] == '/') {
            close = q + 2;
            break;
          }
        }
        if (!close) {
          in.bump(static_cast<std::size_t>(p + 2 - in.current()));
          Control<CommentEnd>::raise(static_cast<const Input&>(in), st...);
        }
        p = close;
      } else {
        break;
      }
    }
    in.bump(static_cast<std::size_t>(p - in.current()));
    return true;
  }
};

// A name that is not one of the `Reserved` words: ASCII names are scanned by table, names with
// other characters are left to `Generic`, which says what a name is.
template <typename Reserved, typename Generic>
struct fast_identifier : analysed_as<Generic> {
  template <tao::pegtl::apply_mode A, tao::pegtl::rewind_mode M,
            template <typename...> class Action, template <typename...> class Control,
            typename Input, typename... States>
  [[nodiscard]] static bool match(Input& in, States&&... st) {
    const char* const p = in.current();
    const char* const end = in.end();
    if (p == end) return false;
    if (!terminal::is_ascii(*p)) {
      return tao::pegtl::match<Generic, A, M, Action, Control>(in, st...);
    }
    if (!terminal::is_name_byte(*p) || (*p >= '0' && *p <= '9')) return false;
    const char* q = p + 1;
    while (q < end && terminal::is_name_byte(*q)) ++q;
    if (q < end && !terminal::is_ascii(*q)) {
      return tao::pegtl::match<Generic, A, M, Action, Control>(in, st...);
    }
    if (!tao::pegtl::match<tao::pegtl::not_at<Reserved>, tao::pegtl::apply_mode::nothing,
                           tao::pegtl::rewind_mode::dontcare, tao::pegtl::nothing,
                           tao::pegtl::normal>(in)) {
      return false;
    }
    in.bump_in_this_line(static_cast<std::size_t>(q - p));
    return true;
  }
};

}  // namespace coplan::grammar
