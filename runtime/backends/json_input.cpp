#include "runtime/backends/json_input.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstring>
#include <set>

#include "compiler/support/json_text.hpp"

namespace coplan::backends {

using nlohmann::json;

InputError::InputError(const std::string& where_, const std::string& what_)
    : std::runtime_error(where_.empty() ? what_ : where_ + ": " + what_),
      where(where_),
      what(what_) {}

TextPos text_position(std::string_view text, std::size_t offset) {
  TextPos p;
  offset = std::min(offset, text.size());
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.col = 1;
    } else {
      ++p.col;
    }
  }
  return p;
}

std::string member(const std::string& at, std::string_view key) {
  return at.empty() ? std::string(key) : at + "." + std::string(key);
}

std::string element(const std::string& at, std::size_t index) {
  return at + "[" + std::to_string(index) + "]";
}

namespace {

// Records where every value of a (valid) JSON text is. Runs after the JSON library accepted the
// text, so it only has to find token boundaries, not to diagnose.
class Locator {
 public:
  Locator(std::string_view text, std::map<std::string, std::size_t, std::less<>>& out)
      : t_(text), out_(out) {}

  void run() {
    skip();
    out_.emplace("", i_);
    (void)value("");
  }

 private:
  void skip() {
    while (i_ < t_.size()) {
      char c = t_[i_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
        ++i_;
      } else if (c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '/') {
        // As the JSON library reads it: a line comment ends at a line feed or a carriage return.
        while (i_ < t_.size() && t_[i_] != '\n' && t_[i_] != '\r') ++i_;
      } else if (c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '*') {
        std::size_t end = t_.find("*/", i_ + 2);
        i_ = end == std::string_view::npos ? t_.size() : end + 2;
      } else {
        return;
      }
    }
  }

  std::string string_token() {
    std::size_t start = i_++;
    while (i_ < t_.size() && t_[i_] != '"') i_ += t_[i_] == '\\' ? 2 : 1;
    ++i_;
    json s = json::parse(t_.substr(start, i_ - start), nullptr, false);
    return s.is_string() ? s.get<std::string>() : std::string();
  }

  // Reads one value; false when it could not move on (text the JSON library reads otherwise),
  // so that locating stops there instead of looping on the same byte.
  bool value(const std::string& path) {
    skip();
    if (i_ >= t_.size()) return true;
    const std::size_t start = i_;
    char c = t_[i_];
    if (c == '{') {
      ++i_;
      std::map<std::string, std::size_t> seen;
      for (;;) {
        skip();
        if (i_ >= t_.size() || t_[i_] == '}') break;
        if (t_[i_] == ',') {
          ++i_;
          continue;
        }
        std::size_t at = i_;
        std::string key = string_token();
        std::string p = member(path, key);
        if (auto [it, fresh] = seen.emplace(key, at); !fresh) {
          TextPos first = text_position(t_, it->second);
          InputError e(p, "the key '" + key + "' appears twice in this object (first at line " +
                              std::to_string(first.line) + ", column " + std::to_string(first.col) +
                              "); only one would be read: remove or rename one of them");
          e.offset = at;
          throw e;
        }
        out_.emplace(p, at);
        skip();
        if (i_ < t_.size() && t_[i_] == ':') ++i_;
        if (!value(p)) return false;
      }
      ++i_;
    } else if (c == '[') {
      ++i_;
      std::size_t n = 0;
      for (;;) {
        skip();
        if (i_ >= t_.size() || t_[i_] == ']') break;
        if (t_[i_] == ',') {
          ++i_;
          continue;
        }
        std::string p = element(path, n++);
        out_.emplace(p, i_);
        if (!value(p)) return false;
      }
      ++i_;
    } else if (c == '"') {
      string_token();
    } else {
      while (i_ < t_.size() &&
             std::string_view(",]} \t\r\n/").find(t_[i_]) == std::string_view::npos) {
        ++i_;
      }
    }
    return i_ > start;
  }

  std::string_view t_;
  std::size_t i_ = 0;
  std::map<std::string, std::size_t, std::less<>>& out_;
};

std::string syntax_message(const std::string& what) {
  // "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..."
  std::size_t colon = what.find(": ", what.find("column"));
  std::string m = colon == std::string::npos ? what : what.substr(colon + 2);
  return "not valid JSON: " + m;
}

std::size_t distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                  std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

const char* type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "a list";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "true/false";
    default:
      return "a number";
  }
}

std::string got(const json& j) {
  std::string text = j.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(", got ") + type_name(j) + (j.is_structured() ? "" : " " + text);
}

const json* find(const json& j, std::string_view key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(std::string(key));
  return it == j.end() ? nullptr : &*it;
}

}  // namespace

JsonInput::JsonInput(std::string_view text) : text_(text) {
  if (std::size_t nul = json_nul_offset(text_); nul != std::string_view::npos) {
    InputError err("", json_nul_message());
    err.offset = nul;
    throw err;
  }
  try {
    root_ = json::parse(text_, nullptr, true, true);
  } catch (const json::parse_error& e) {
    InputError err("", syntax_message(e.what()));
    err.offset = e.byte > 0 ? e.byte - 1 : 0;
    throw err;
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    std::string what = e.what();
    std::size_t close = what.find("] ");
    InputError err(
        "", "not valid JSON: " + (close == std::string::npos ? what : what.substr(close + 2)));
    // "number overflow parsing '1e999'": the number's place in the text.
    std::size_t q = what.find("parsing '");
    if (q != std::string::npos) {
      std::size_t end = what.find('\'', q + 9);
      std::size_t at = text_.find(what.substr(q + 9, end - q - 9));
      if (end != std::string::npos && at != std::string::npos) err.offset = at;
    }
    throw err;
  }
  Locator(text_, offsets_).run();
}

TextPos JsonInput::locate(std::string_view where) const {
  std::string w(where);
  for (;;) {
    if (auto it = offsets_.find(w); it != offsets_.end()) return text_position(text_, it->second);
    if (w.empty()) return {};
    std::size_t cut = w.find_last_of(".[");
    w = cut == std::string::npos ? std::string() : w.substr(0, cut);
  }
}

std::map<std::string, TextPos> JsonInput::positions() const {
  std::vector<std::pair<std::size_t, const std::string*>> by_offset;
  for (const auto& [where, offset] : offsets_) by_offset.emplace_back(offset, &where);
  std::sort(by_offset.begin(), by_offset.end());
  std::map<std::string, TextPos> out;
  TextPos p;
  std::size_t at = 0;
  for (const auto& [offset, where] : by_offset) {
    for (; at < offset && at < text_.size(); ++at) {
      if (text_[at] == '\n') {
        ++p.line;
        p.col = 1;
      } else {
        ++p.col;
      }
    }
    out.emplace(*where, p);
  }
  return out;
}

std::string closest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = SIZE_MAX;
  for (const std::string& c : candidates) {
    std::size_t d = distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  std::size_t limit = std::max<std::size_t>(1, word.size() / 3);
  return best_d <= limit && best_d > 0 ? best : std::string();
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  std::string c = closest(word, candidates);
  return c.empty() ? std::string() : "; did you mean '" + c + "'?";
}

void check_keys(const json& j, const std::string& at,
                std::initializer_list<std::string_view> known) {
  if (!j.is_object()) throw InputError(at, std::string("expected an object") + got(j));
  for (const auto& [key, value] : j.items()) {
    (void)value;
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::vector<std::string> names(known.begin(), known.end());
    std::string hint = did_you_mean(key, names);
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(member(at, key), "unknown key '" + key + "'" + hint +
                                          (hint.empty() ? " (known keys: " + list + ")" : ""));
  }
}

double finite_number(const json& j, std::string_view key, const std::string& at, double fallback) {
  const json* v = find(j, key);
  if (!v) return fallback;
  if (!v->is_number()) throw InputError(member(at, key), "expected a number" + got(*v));
  double d = v->get<double>();
  if (!std::isfinite(d)) throw InputError(member(at, key), "expected a finite number");
  return d;
}

double non_negative(const json& j, std::string_view key, const std::string& at, double fallback) {
  double d = finite_number(j, key, at, fallback);
  if (find(j, key) && d < 0) {
    throw InputError(member(at, key), "expected a number >= 0, got " + find(j, key)->dump());
  }
  return d;
}

double fraction(const json& j, std::string_view key, const std::string& at, double fallback) {
  double d = finite_number(j, key, at, fallback);
  if (find(j, key) && (d < 0 || d > 1)) {
    throw InputError(member(at, key), "expected a probability 0..1, got " + find(j, key)->dump());
  }
  return d;
}

std::string string_value(const json& j, std::string_view key, const std::string& at,
                         std::optional<std::string> fallback) {
  const json* v = find(j, key);
  if (!v) {
    if (fallback) return *fallback;
    throw InputError(at, "missing '" + std::string(key) + "'");
  }
  if (!v->is_string()) throw InputError(member(at, key), "expected a string" + got(*v));
  return v->get<std::string>();
}

bool bool_value(const json& j, std::string_view key, const std::string& at, bool fallback) {
  const json* v = find(j, key);
  if (!v) return fallback;
  if (!v->is_boolean()) throw InputError(member(at, key), "expected true or false" + got(*v));
  return v->get<bool>();
}

namespace {

int whole(const json& v, const std::string& at, int min) {
  constexpr std::int64_t kMax = 1'000'000;
  bool integral = v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                            std::floor(v.get<double>()) == v.get<double>());
  if (!integral) throw InputError(at, "expected a whole number" + got(v));
  double d = v.get<double>();
  if (d < min || d > kMax) {
    throw InputError(at, "expected a whole number from " + std::to_string(min) + " to " +
                             std::to_string(kMax) + ", got " + v.dump());
  }
  return static_cast<int>(d);
}

}  // namespace

int whole_number(const json& j, std::string_view key, const std::string& at, int min,
                 int fallback) {
  const json* v = find(j, key);
  return v ? whole(*v, member(at, key), min) : fallback;
}

const json& array_value(const json& j, std::string_view key, const std::string& at) {
  static const json empty = json::array();
  const json* v = find(j, key);
  if (!v) return empty;
  if (!v->is_array()) throw InputError(member(at, key), "expected a list" + got(*v));
  return *v;
}

std::vector<int> attempt_list(const json& j, std::string_view key, const std::string& at) {
  std::vector<int> out;
  const json& a = array_value(j, key, at);
  for (std::size_t i = 0; i < a.size(); ++i) {
    out.push_back(whole(a[i], element(member(at, key), i), 1));
  }
  return out;
}

std::string format_input_error(const std::string& file, std::string_view kind, TextPos pos,
                               const InputError& e) {
  std::string where = e.where.empty() ? std::string(kind) : e.where;
  if (file.empty()) return where + ": " + e.what;
  return file + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.col) +
         ": error: " + where + ": " + e.what;
}

bool read_json_input(std::string_view text, const std::string& file, std::string_view kind,
                     const std::function<void(const JsonInput&)>& read, std::string& error) {
  std::optional<JsonInput> input;
  try {
    input.emplace(text);
  } catch (const InputError& e) {
    error = format_input_error(file, kind, text_position(text, e.offset.value_or(0)), e);
    return false;
  }
  try {
    read(*input);
    return true;
  } catch (const InputError& e) {
    error = format_input_error(
        file, kind, e.offset ? text_position(text, *e.offset) : input->locate(e.where), e);
  } catch (const json::exception& e) {
    error = format_input_error(file, kind, {}, InputError("", e.what()));
  }
  return false;
}

}  // namespace coplan::backends
