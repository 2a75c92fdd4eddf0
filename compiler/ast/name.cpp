#include <mutex>
#include <unordered_set>

#include "compiler/ast/ast.hpp"

namespace coplan::ast {

namespace {

// The texts of names made in code (tests, tools): few, and kept for the process so that names
// stay plain views.
std::string_view keep(std::string_view text) {
  static std::mutex mutex;
  static auto* kept = new std::unordered_set<std::string>;  // never destroyed: read at exit
  std::lock_guard<std::mutex> lock(mutex);
  return *kept->emplace(text).first;
}

}  // namespace

Name::Name(std::string_view t, SourceRange r) : text(NameText(keep(t))), range(r) {}

std::string operator+(const std::string& a, NameText b) {
  std::string out;
  out.reserve(a.size() + b.size());
  out += a;
  out += b;
  return out;
}
std::string operator+(std::string&& a, NameText b) {
  a += b;
  return std::move(a);
}
std::string operator+(const char* a, NameText b) {
  return std::string(a) + b;
}
std::string operator+(char a, NameText b) {
  return std::string(1, a) + b;
}
std::string operator+(NameText a, const std::string& b) {
  return a.str() + b;
}
std::string operator+(NameText a, const char* b) {
  return a.str() + b;
}
std::string operator+(NameText a, char b) {
  return a.str() + b;
}
std::string operator+(NameText a, NameText b) {
  return a.str() + b;
}

}  // namespace coplan::ast
