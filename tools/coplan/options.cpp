#include "tools/coplan/options.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace coplan::cli {

bool OptionParser::flag(const std::string& name) {
  known_.push_back(name);
  for (auto it = args_.begin(); it != args_.end(); ++it) {
    if (*it == name) {
      args_.erase(it);
      return true;
    }
    if (*it == "--") break;
  }
  return false;
}

std::optional<std::string> OptionParser::value(const std::string& name) {
  known_.push_back(name);
  for (auto it = args_.begin(); it != args_.end(); ++it) {
    if (*it == "--") break;
    if (it->rfind(name + "=", 0) == 0) {
      std::string v = it->substr(name.size() + 1);
      args_.erase(it);
      return v;
    }
    if (*it == name) {
      if (it + 1 == args_.end()) {
        error_ = "option " + name + " needs a value";
        args_.erase(it);
        return std::nullopt;
      }
      std::string v = *(it + 1);
      args_.erase(it, it + 2);
      return v;
    }
  }
  return std::nullopt;
}

std::vector<std::string> OptionParser::positional() {
  std::vector<std::string> out;
  bool rest = false;
  for (const auto& a : args_) {
    if (!rest && a == "--") {
      rest = true;
    } else if (!rest && a.size() > 1 && a[0] == '-') {
      if (error_.empty()) {
        error_ = "unknown option '" + a + "'";
        std::string typed = a.substr(0, a.find('='));
        std::vector<std::string_view> names(known_.begin(), known_.end());
        if (auto s = closest_match(typed, names); !s.empty()) {
          error_ += "; did you mean `" + std::string(s) + "`?";
        }
      }
    } else {
      out.push_back(a);
    }
  }
  return out;
}

namespace {

std::string format_limit(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

}  // namespace

bool parse_number_in_range(const std::string& option, const std::string& text, double lo, double hi,
                           const std::string& unit, double& out, std::string& error) {
  auto fail = [&] {
    error = option + " takes " + unit + " from " + format_limit(lo) + " to " + format_limit(hi) +
            ", got '" + text + "'";
    return false;
  };
  // strtod alone would take "inf", "nan", hexadecimal and leading blanks.
  if (text.empty() || text.find_first_not_of("0123456789.eE+-") != std::string::npos) return fail();
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || !(v >= lo && v <= hi))
    return fail();
  out = v;
  return true;
}

bool parse_time_limit(const std::optional<std::string>& text, double& out, std::string& error) {
  if (!text) return true;
  return parse_number_in_range("--time-limit", *text, kMinTimeLimit, kMaxTimeLimit, "seconds", out,
                               error);
}

bool parse_positive_whole(const std::string& text, long long& out) {
  try {
    std::size_t used = 0;
    out = std::stoll(text, &used);
    return used == text.size() && out > 0;
  } catch (...) {
    return false;
  }
}

bool parse_whole_in_range(const std::string& option, const std::string& text, std::uint64_t lo,
                          std::uint64_t hi, std::uint64_t& out, std::string& error) {
  std::uint64_t v = 0;
  bool ok = !text.empty() && text.size() <= 20 &&
            text.find_first_not_of("0123456789") == std::string::npos;
  for (char c : ok ? text : std::string()) {
    ok = !__builtin_mul_overflow(v, 10, &v) &&
         !__builtin_add_overflow(v, std::uint64_t(c - '0'), &v);
    if (!ok) break;
  }
  if (!ok || v < lo || v > hi) {
    error = option + " takes a whole number from " + std::to_string(lo) + " to " +
            std::to_string(hi) + ", got '" + text + "'";
    return false;
  }
  out = v;
  return true;
}

std::vector<std::string> mark_stdin(Args args) {
  std::vector<std::string> out;
  for (const auto& a : args) out.push_back(a == "-" ? std::string(kStdin) : a);
  return out;
}

std::string stdin_usage_error(const std::vector<std::string>& files,
                              const std::optional<std::string>& stdin_name) {
  std::size_t count = 0;
  for (const auto& f : files) count += f == kStdin;
  if (count > 1) return "standard input (-) is given more than once";
  if (stdin_name && count == 0) return "--stdin-filename names standard input, but no FILE is -";
  if (stdin_name && stdin_name->empty()) return "--stdin-filename is empty";
  return "";
}

std::optional<std::string> read_stdin(std::size_t limit, std::string& error) {
  std::string text;
  char buf[65536];
  for (;;) {
    std::size_t n = std::fread(buf, 1, sizeof buf, stdin);
    text.append(buf, n);
    if (text.size() > limit) {
      error = "standard input is larger than " + std::to_string(limit) + " bytes";
      return std::nullopt;
    }
    if (n < sizeof buf) break;
  }
  if (std::ferror(stdin)) {
    error = "cannot read standard input";
    return std::nullopt;
  }
  return text;
}

}  // namespace coplan::cli
