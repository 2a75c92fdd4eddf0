#include "runtime/report/html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "compiler/ir/plan_graph_dot.hpp"
#include "compiler/support/file_io.hpp"
#include "runtime/report/graph_render.hpp"

namespace coplan::report {

namespace {

using nlohmann::json;

// The timeline's geometry, in SVG user units (pixels at 100 %).
constexpr double kLabelWidth = 170;
constexpr double kPlotWidth = 1000;
constexpr double kAxisHeight = 28;
constexpr double kLaneHeight = 30;
constexpr double kBarHeight = 18;
constexpr double kRunHeaderHeight = 22;
constexpr int kKindColours = 12;

std::string esc(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Seconds as the trace writes them: up to microseconds, no trailing zeros.
std::string secs(double v) {
  std::string s = fixed(v, 6);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string px(double v) {
  return fixed(v, 2);
}

std::string percent(double f) {
  return fixed(f * 100, 1) + " %";
}

// The operator's name: "get" of "get(left_arm, CF)".
std::string op_name(const std::string& label) {
  return label.substr(0, label.find('('));
}

// JSON for a <script type="application/json">: "</" cannot end the element early.
std::string script_json(const json& j) {
  std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

// One row of the timeline: a lane of a run.
struct Row {
  std::size_t run, lane;
  double y;
};

class Timeline {
 public:
  Timeline(const std::vector<Run>& runs, const ReportOptions& options)
      : runs_(runs), options_(options) {
    for (const Run& r : runs) {
      end_ = std::max(end_, r.summary.makespan);
      for (const Attempt& a : r.attempts) end_ = std::max(end_, a.end);
      for (const Mark& m : r.marks) end_ = std::max(end_, m.t);
    }
    if (end_ <= 0) end_ = 1;
    double y = kAxisHeight;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      run_top_.push_back(y);
      if (runs.size() > 1) y += kRunHeaderHeight;
      for (std::size_t l = 0; l < runs[r].lanes.size(); ++l) {
        rows_.push_back({r, l, y});
        y += kLaneHeight;
      }
      run_bottom_.push_back(y);
    }
    height_ = y + 8;
    for (const Run& r : runs) {
      for (const Attempt& a : r.attempts) kinds_.insert(op_name(a.label));
    }
  }

  std::string svg() {
    std::string out;
    out.reserve(1 << 16);
    out += "<svg id=\"gantt\" class=\"gantt\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
           px(kLabelWidth + kPlotWidth + 10) + "\" height=\"" + px(height_) + "\" viewBox=\"0 0 " +
           px(kLabelWidth + kPlotWidth + 10) + " " + px(height_) + "\" data-x0=\"" +
           px(kLabelWidth) + "\" data-width=\"" + px(kPlotWidth) + "\" data-end=\"" + secs(end_) +
           "\" role=\"img\" aria-label=\"timeline of the run\">\n";
    out += "<defs><clipPath id=\"plot-clip\"><rect x=\"" + px(kLabelWidth) + "\" y=\"0\" width=\"" +
           px(kPlotWidth) + "\" height=\"" + px(height_) + "\"/></clipPath></defs>\n";
    lanes(out);
    out += "<g id=\"static\" clip-path=\"url(#plot-clip)\">\n";
    axis(out, 0, end_);
    for (std::size_t i = 0; i < rows_.size(); ++i) idle(out, i);
    const bool detail = attempt_rows() <= options_.detail_limit;
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (detail) {
        bars(out, i);
      } else {
        coarse(out, i);
      }
    }
    marks(out, detail);
    out += "</g>\n<g id=\"dynamic\" clip-path=\"url(#plot-clip)\"></g>\n</svg>\n";
    return out;
  }

  // What the script draws from when zoomed in.
  json data() const {
    json rows = json::array(), bars = json::array(), marks = json::array(), idle = json::array();
    for (const Row& r : rows_) rows.push_back(r.y);
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      const Run& run = runs_[rows_[i].run];
      for (const Attempt& a : run.attempts) {
        if (std::find(a.lanes.begin(), a.lanes.end(), static_cast<int>(rows_[i].lane)) ==
            a.lanes.end()) {
          continue;
        }
        bars.push_back({i, a.start, a.end, bar_class(a), bar_title(run, a)});
      }
      for (const auto& [s, e] : idle_stretches(i)) idle.push_back({i, s, e});
    }
    for (std::size_t r = 0; r < runs_.size(); ++r) {
      for (const Mark& m : runs_[r].marks) {
        int row =
            m.lane < 0 ? -static_cast<int>(r) - 1 : row_of(r, static_cast<std::size_t>(m.lane));
        marks.push_back({row, m.t, to_string(m.kind), mark_title(m)});
      }
    }
    json spans = json::array();
    for (std::size_t r = 0; r < runs_.size(); ++r) {
      spans.push_back({run_top_[r] + (runs_.size() > 1 ? kRunHeaderHeight : 0), run_bottom_[r]});
    }
    return {{"end", end_},
            {"x0", kLabelWidth},
            {"width", kPlotWidth},
            {"axis", kAxisHeight},
            {"lane", kLaneHeight},
            {"bar", kBarHeight},
            {"limit", options_.detail_limit},
            {"rows", rows},
            {"runs", spans},
            {"bars", bars},
            {"marks", marks},
            {"idle", idle}};
  }

  std::string legend() const {
    std::string out = "<ul class=\"legend\">";
    int k = 0;
    for (const std::string& name : kinds_) {
      out += "<li><span class=\"swatch k" + std::to_string(k++ % kKindColours) + "\"></span>" +
             esc(name) + "</li>";
    }
    out +=
        "<li><span class=\"swatch failed\"></span>failed attempt</li>"
        "<li><span class=\"swatch cancelled\"></span>cancelled</li>"
        "<li><span class=\"swatch retracted\"></span>retracted</li>"
        "<li><span class=\"swatch idle\"></span>person idle</li>"
        "<li><svg width=\"14\" height=\"14\" viewBox=\"-7 -7 14 14\"><path class=\"mark failure\" "
        "d=\"" +
        std::string(symbol(MarkKind::failure)) +
        "\"/></svg>failure</li>"
        "<li><svg width=\"14\" height=\"14\" viewBox=\"-7 -7 14 14\"><path class=\"mark timeout\" "
        "d=\"" +
        symbol(MarkKind::timeout) +
        "\"/></svg>timeout</li>"
        "<li><svg width=\"14\" height=\"14\" viewBox=\"-7 -7 14 14\"><path class=\"mark "
        "retraction\" d=\"" +
        symbol(MarkKind::retraction) +
        "\"/></svg>retraction</li>"
        "<li><svg width=\"14\" height=\"14\" viewBox=\"-7 -7 14 14\"><path class=\"mark "
        "error-button\" d=\"" +
        symbol(MarkKind::error_button) +
        "\"/></svg>error button</li>"
        "<li><svg width=\"14\" height=\"14\" viewBox=\"-7 -7 14 14\"><path class=\"mark ask\" "
        "d=\"" +
        symbol(MarkKind::ask) +
        "\"/></svg>ask</li>"
        "<li><svg width=\"14\" height=\"14\" viewBox=\"-7 -7 14 14\"><path class=\"mark answer\" "
        "d=\"" +
        symbol(MarkKind::answer) +
        "\"/></svg>answer</li>"
        "<li><svg width=\"14\" height=\"14\" viewBox=\"-7 -7 14 14\"><path class=\"mark force\" "
        "d=\"" +
        symbol(MarkKind::force) +
        "\"/></svg>force</li>"
        "<li><span class=\"swatch replan\"></span>re-plan</li></ul>\n";
    return out;
  }

  static const char* symbol(MarkKind k) {
    switch (k) {
      case MarkKind::failure:
        return "M-5,-5L5,5M5,-5L-5,5";
      case MarkKind::timeout:
        return "M-5,-5L5,5M5,-5L-5,5M-6,-6L6,-6";
      case MarkKind::retraction:
        return "M0,-6L6,0L0,6L-6,0Z";
      case MarkKind::error_button:
        return "M0,-6L6,5L-6,5Z";
      case MarkKind::ask:
        return "M-5,0A5,5 0 1,0 5,0A5,5 0 1,0 -5,0Z";
      case MarkKind::answer:
        return "M-5,0A5,5 0 1,0 5,0A5,5 0 1,0 -5,0ZM-2,0L0,2L3,-3";
      case MarkKind::force:
        return "M-6,0L6,0M2,-4L6,0L2,4";
      default:
        return "M0,-6L0,6";
    }
  }

 private:
  double x(double t) const { return kLabelWidth + t / end_ * kPlotWidth; }

  int row_of(std::size_t run, std::size_t lane) const {
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (rows_[i].run == run && rows_[i].lane == lane) return static_cast<int>(i);
    }
    return -1;
  }

  std::size_t attempt_rows() const {
    std::size_t n = 0;
    for (const Run& r : runs_) {
      for (const Attempt& a : r.attempts) n += a.lanes.size();
    }
    return n;
  }

  std::string bar_class(const Attempt& a) const {
    auto it = kinds_.find(op_name(a.label));
    std::string c = "bar k" + std::to_string(std::distance(kinds_.begin(), it) % kKindColours) +
                    " " + to_string(a.outcome);
    if (a.retracted) c += " retracted";
    return c;
  }

  std::string bar_title(const Run& run, const Attempt& a) const {
    std::string agents;
    for (int l : a.lanes) {
      agents += (agents.empty() ? "" : ", ") + run.lanes[static_cast<std::size_t>(l)].agent;
    }
    std::string t = a.label + " (operator " + std::to_string(a.op) + "), attempt " +
                    std::to_string(a.attempt) + "\nby " + agents;
    if (!a.variant.empty()) t += ", variant " + a.variant;
    t += "\n" + secs(a.start) + " s to " + secs(a.end) + " s (" + secs(a.end - a.start) + " s)\n" +
         to_string(a.outcome);
    if (!a.reason.empty()) t += ": " + a.reason;
    if (a.retracted) t += ", later retracted";
    t += "\ntrace " + run.file + " line " + std::to_string(a.line);
    if (a.end_line) t += " to " + std::to_string(a.end_line);
    return t;
  }

  std::string mark_title(const Mark& m) const {
    return m.text + "\nat " + secs(m.t) + " s, trace line " + std::to_string(m.line);
  }

  void lanes(std::string& out) const {
    for (std::size_t r = 0; r < runs_.size(); ++r) {
      if (runs_.size() > 1) {
        out += "<text class=\"run-title\" x=\"4\" y=\"" + px(run_top_[r] + 15) + "\">" +
               esc(std::string(1, static_cast<char>('A' + r)) + ": " + runs_[r].file) + "</text>\n";
      }
    }
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      const Row& row = rows_[i];
      const Lane& lane = runs_[row.run].lanes[row.lane];
      std::string name = lane.agent + (lane.kind.empty() ? "" : " (" + lane.kind + ")");
      out += "<g class=\"lane" + std::string(lane.human ? " human" : "") + "\" data-agent=\"" +
             esc(lane.agent) + "\" data-run=\"" + std::to_string(row.run) + "\" data-row=\"" +
             std::to_string(i) + "\"><rect class=\"lane-bg" + (i % 2 ? " odd" : "") +
             "\" x=\"0\" y=\"" + px(row.y) + "\" width=\"" + px(kLabelWidth + kPlotWidth) +
             "\" height=\"" + px(kLaneHeight) + "\"/><text class=\"lane-label\" x=\"6\" y=\"" +
             px(row.y + kLaneHeight / 2 + 4) + "\">" + esc(name) + "</text></g>\n";
    }
  }

  void axis(std::string& out, double t0, double t1) const {
    const double span = t1 - t0;
    const double raw = span / 10;
    const double mag = std::pow(10, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
      if (mag * m >= raw) {
        step = mag * m;
        break;
      }
    }
    out += "<g class=\"axis\">";
    for (double t = std::ceil(t0 / step) * step; t <= t1 + step * 1e-9; t += step) {
      const double xt = kLabelWidth + (t - t0) / span * kPlotWidth;
      out += "<line x1=\"" + px(xt) + "\" x2=\"" + px(xt) + "\" y1=\"" + px(kAxisHeight - 6) +
             "\" y2=\"" + px(height_) + "\"/><text x=\"" + px(xt + 2) + "\" y=\"" +
             px(kAxisHeight - 10) + "\">" + secs(t) + " s</text>";
    }
    out += "</g>\n";
  }

  std::vector<std::pair<double, double>> idle_stretches(std::size_t i) const {
    const Run& run = runs_[rows_[i].run];
    const Lane& lane = run.lanes[rows_[i].lane];
    std::vector<std::pair<double, double>> out;
    if (!lane.human) return out;
    auto busy = lane.busy;
    std::sort(busy.begin(), busy.end());
    double at = 0;
    for (const auto& [s, e] : busy) {
      if (s > at) out.emplace_back(at, s);
      at = std::max(at, e);
    }
    if (run.summary.makespan > at) out.emplace_back(at, run.summary.makespan);
    return out;
  }

  void idle(std::string& out, std::size_t i) const {
    for (const auto& [s, e] : idle_stretches(i)) {
      out += "<rect class=\"idle\" x=\"" + px(x(s)) + "\" y=\"" + px(rows_[i].y + 2) +
             "\" width=\"" + px(x(e) - x(s)) + "\" height=\"" + px(kLaneHeight - 4) + "\"><title>" +
             esc(runs_[rows_[i].run].lanes[rows_[i].lane].agent) + " idle " + secs(e - s) + " s (" +
             secs(s) + " s to " + secs(e) + " s)</title></rect>\n";
    }
  }

  void bars(std::string& out, std::size_t i) const {
    const Run& run = runs_[rows_[i].run];
    const int lane = static_cast<int>(rows_[i].lane);
    for (std::size_t k = 0; k < run.attempts.size(); ++k) {
      const Attempt& a = run.attempts[k];
      if (std::find(a.lanes.begin(), a.lanes.end(), lane) == a.lanes.end()) continue;
      const double w = std::max(1.0, x(a.end) - x(a.start));
      out += "<rect class=\"" + bar_class(a) + "\" x=\"" + px(x(a.start)) + "\" y=\"" +
             px(rows_[i].y + (kLaneHeight - kBarHeight) / 2) + "\" width=\"" + px(w) +
             "\" height=\"" + px(kBarHeight) + "\" data-agent=\"" +
             esc(run.lanes[rows_[i].lane].agent) + "\" data-op=\"" + std::to_string(a.op) +
             "\" data-attempt=\"" + std::to_string(a.attempt) + "\" data-start=\"" + secs(a.start) +
             "\" data-end=\"" + secs(a.end) + "\" data-line=\"" + std::to_string(a.line) +
             "\"><title>" + esc(bar_title(run, a)) + "</title></rect>\n";
    }
  }

  // The busy stretches of a lane at the resolution of the full-zoom drawing: attempts closer
  // than a pixel are one rect.
  void coarse(std::string& out, std::size_t i) const {
    const Run& run = runs_[rows_[i].run];
    const int lane = static_cast<int>(rows_[i].lane);
    std::vector<std::pair<double, double>> spans;
    for (const Attempt& a : run.attempts) {
      if (std::find(a.lanes.begin(), a.lanes.end(), lane) != a.lanes.end()) {
        spans.emplace_back(a.start, a.end);
      }
    }
    std::sort(spans.begin(), spans.end());
    const double pixel = end_ / kPlotWidth;
    for (std::size_t k = 0; k < spans.size();) {
      double s = spans[k].first, e = spans[k].second;
      std::size_t n = 0;
      while (k < spans.size() && spans[k].first <= e + pixel) {
        e = std::max(e, spans[k].second);
        ++k, ++n;
      }
      out += "<rect class=\"coarse\" x=\"" + px(x(s)) + "\" y=\"" +
             px(rows_[i].y + (kLaneHeight - kBarHeight) / 2) + "\" width=\"" +
             px(std::max(1.0, x(e) - x(s))) + "\" height=\"" + px(kBarHeight) + "\"><title>" +
             std::to_string(n) + " attempts, " + secs(s) + " s to " + secs(e) +
             " s (zoom in for each)</title></rect>\n";
    }
  }

  void marks(std::string& out, bool detail) const {
    std::set<std::tuple<int, int, long>> drawn;  // coarse: one mark per row, kind and pixel
    for (std::size_t r = 0; r < runs_.size(); ++r) {
      for (const Mark& m : runs_[r].marks) {
        const double xm = x(m.t);
        if (m.lane < 0) {
          if (!detail &&
              !drawn.insert({-static_cast<int>(r) - 1, static_cast<int>(m.kind), std::lround(xm)})
                   .second) {
            continue;
          }
          out += "<line class=\"mark " + std::string(to_string(m.kind)) + "\" x1=\"" + px(xm) +
                 "\" x2=\"" + px(xm) + "\" y1=\"" +
                 px(run_top_[r] + (runs_.size() > 1 ? kRunHeaderHeight : 0)) + "\" y2=\"" +
                 px(run_bottom_[r]) + "\" data-t=\"" + secs(m.t) + "\" data-line=\"" +
                 std::to_string(m.line) + "\"><title>" + esc(mark_title(m)) + "</title></line>\n";
          continue;
        }
        const int row = row_of(r, static_cast<std::size_t>(m.lane));
        if (row < 0) continue;
        if (!detail && !drawn.insert({row, static_cast<int>(m.kind), std::lround(xm)}).second) {
          continue;
        }
        out += "<path class=\"mark " + std::string(to_string(m.kind)) + "\" d=\"" + symbol(m.kind) +
               "\" transform=\"translate(" + px(xm) + "," +
               px(rows_[static_cast<std::size_t>(row)].y + kLaneHeight / 2) + ")\" data-row=\"" +
               std::to_string(row) + "\" data-t=\"" + secs(m.t) + "\" data-line=\"" +
               std::to_string(m.line) + "\"><title>" + esc(mark_title(m)) + "</title></path>\n";
      }
    }
  }

  const std::vector<Run>& runs_;
  const ReportOptions& options_;
  double end_ = 0, height_ = 0;
  std::vector<Row> rows_;
  std::vector<double> run_top_, run_bottom_;
  std::set<std::string> kinds_;
};

// ---- the page's other sections ---------------------------------------------------------------

std::string utilisation_bar(double f) {
  return "<span class=\"util\"><span style=\"width:" + fixed(std::clamp(f, 0.0, 1.0) * 100, 1) +
         "%\"></span></span> " + percent(f);
}

std::string summary_table(const std::vector<Run>& runs) {
  std::string out = "<table class=\"summary\"><thead><tr><th></th>";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    out += "<th>" + esc(runs.size() > 1 ? std::string(1, static_cast<char>('A' + r)) + ": " : "") +
           esc(runs[r].file) + "</th>";
  }
  if (runs.size() == 2) out += "<th>B − A</th>";
  out += "</tr></thead><tbody>\n";
  auto row = [&](const std::string& name, const std::string& id, auto value, auto show) {
    out += "<tr data-figure=\"" + id + "\"><th>" + esc(name) + "</th>";
    for (const Run& r : runs) out += "<td>" + show(value(r)) + "</td>";
    if (runs.size() == 2) {
      const double d = static_cast<double>(value(runs[1])) - static_cast<double>(value(runs[0]));
      out += "<td class=\"diff\">" + std::string(d > 0 ? "+" : "") +
             show(value(runs[1]) - value(runs[0])) + "</td>";
    }
    out += "</tr>\n";
  };
  auto text_row = [&](const std::string& name, auto value) {
    out += "<tr><th>" + esc(name) + "</th>";
    for (const Run& r : runs) out += "<td>" + esc(value(r)) + "</td>";
    if (runs.size() == 2) out += "<td></td>";
    out += "</tr>\n";
  };
  auto seconds = [](double v) { return secs(v) + " s"; };
  auto count = [](long long v) { return std::to_string(v); };
  text_row("status", [](const Run& r) { return r.summary.status; });
  text_row("backend, seed, clock", [](const Run& r) {
    return r.backend + ", seed " + std::to_string(r.seed) + ", " + r.clock + " clock";
  });
  row(
      "makespan", "makespan", [](const Run& r) { return r.summary.makespan; }, seconds);
  std::vector<std::string> agents;
  for (const Run& r : runs) {
    for (const Lane& l : r.lanes) {
      if (std::find(agents.begin(), agents.end(), l.agent) == agents.end()) {
        agents.push_back(l.agent);
      }
    }
  }
  for (const std::string& a : agents) {
    out += "<tr data-figure=\"utilisation\" data-agent=\"" + esc(a) + "\"><th>utilisation of " +
           esc(a) + "</th>";
    for (const Run& r : runs) {
      auto it = r.summary.utilisation.find(a);
      out +=
          "<td>" + (it == r.summary.utilisation.end() ? "" : utilisation_bar(it->second)) + "</td>";
    }
    if (runs.size() == 2) out += "<td></td>";
    out += "</tr>\n";
  }
  row(
      "operators done", "operators_done", [](const Run& r) { return r.summary.operators_done; },
      count);
  row(
      "attempts", "attempts", [](const Run& r) { return r.summary.attempts; }, count);
  row(
      "failures", "failures", [](const Run& r) { return r.summary.failures; }, count);
  row(
      "retractions", "retractions", [](const Run& r) { return r.summary.retractions; }, count);
  row(
      "re-plans", "replans", [](const Run& r) { return r.summary.replans; }, count);
  row(
      "person idle", "human_idle", [](const Run& r) { return r.summary.human_idle; }, seconds);
  return out + "</tbody></table>\n";
}

std::string given_text(const std::map<std::string, std::string>& given) {
  std::string out;
  for (const auto& [k, v] : given) out += (out.empty() ? "" : ", ") + k + "=" + v;
  return out.empty() ? "—" : out;
}

std::string distribution(const std::map<std::string, double>& p, const std::string& chosen) {
  std::string out = "<ul class=\"dist\">";
  for (const auto& [value, prob] : p) {
    out += "<li" + std::string(value == chosen ? " class=\"chosen\"" : "") +
           "><span class=\"pbar\" "
           "style=\"width:" +
           fixed(std::clamp(prob, 0.0, 1.0) * 120, 1) + "px\"></span>" + esc(value) + " " +
           fixed(prob, 3) + "</li>";
  }
  return out + "</ul>";
}

// "3: get(left_arm, LL)"
std::string action_call(const ir::PlanNode& n) {
  ir::PlanNode plain = n;
  plain.variant.reset();
  return ir::dot_node_label(plain);
}

std::string choices_section(const Run& run) {
  if (!run.plan) return "";
  const ir::PlanGraph& g = *run.plan;
  std::string out;
  std::string rows;
  for (const ir::PlanNode& n : g.nodes) {
    if (!n.variant) continue;
    rows += "<tr class=\"variant\" data-op=\"" + std::to_string(n.id) + "\"><td>" +
            esc(action_call(n)) + "</td><td>" + esc(n.variant->network + "." + n.variant->node) +
            "</td><td>" + esc(given_text(n.variant->given)) + "</td><td>" + esc(n.variant->value) +
            "</td><td>" + distribution(n.variant->posterior, n.variant->value) + "</td></tr>\n";
  }
  for (const ir::AskPoint& a : g.ask_points) {
    rows += "<tr class=\"ask\"><td>ask point: " + esc(a.task) + "</td><td>" +
            esc(a.network + "." + a.node) + "</td><td>" + esc(given_text(a.given)) + "</td><td>" +
            esc(a.chosen) + " (below " + fixed(a.threshold, 2) + ")</td><td>" +
            distribution(a.candidates, a.chosen) + "</td></tr>\n";
  }
  for (const ir::TaskEntry& t : g.tree) {
    if (t.choice_network.empty()) continue;
    rows += "<tr class=\"choose\"><td>choose: " + esc(t.task) + " → method " + esc(t.method) +
            "</td><td>" + esc(t.choice_network + "." + t.choice_node) + "</td><td>" +
            esc(given_text(t.choice_given)) + "</td><td>" + esc(t.choice_value) +
            "</td><td>(the most probable outcome; the plan keeps no other)</td></tr>\n";
  }
  for (const Answer& a : run.answers) {
    rows += "<tr class=\"answer\"><td>answer at " + esc(a.task) + "</td><td>" +
            esc(a.network.empty() ? "" : a.network + "." + a.node) + "</td><td></td><td>" +
            esc(a.value) +
            (a.as_planned ? " (as planned)" : " (planned " + a.chosen + ": re-plans)") +
            "</td><td>trace line " + std::to_string(a.line) + "</td></tr>\n";
  }
  if (rows.empty()) return "<p>The plan made no choice by a network.</p>\n";
  return "<table class=\"choices\"><thead><tr><th>decision</th><th>network.node</th>"
         "<th>evidence</th><th>chosen</th><th>posterior</th></tr></thead><tbody>\n" +
         rows + "</tbody></table>\n";
}

std::string learning_section(const Run& run) {
  if (run.models_dir.empty() && run.updates.empty() && run.feedback.empty()) return "";
  std::string out =
      "<h3>What the run learned" +
      std::string(run.models_dir.empty() ? " (kept in memory: no --models)"
                                         : " (saved under " + esc(run.models_dir) + ")") +
      "</h3>\n";
  if (run.updates.empty() && run.feedback.empty()) {
    return out + "<p>No model changed.</p>\n";
  }
  // One row per table row changed, with how often and from what.
  std::map<std::tuple<std::string, std::string, int, std::string, std::string>,
           std::pair<int, const ModelUpdate*>>
      rows;
  for (const ModelUpdate& u : run.updates) {
    auto& r = rows[{u.network, u.node, u.row, u.from, u.value}];
    if (r.first++ == 0) r.second = &u;
  }
  out +=
      "<table class=\"learning\"><thead><tr><th>network.node</th><th>row</th><th>from</th>"
      "<th>value counted</th><th>times</th><th>saved</th></tr></thead><tbody>\n";
  for (const auto& [key, r] : rows) {
    const ModelUpdate& u = *r.second;
    out += "<tr><td>" + esc(u.network + "." + u.node) + "</td><td>" + std::to_string(u.row) +
           "</td><td>" + esc(u.from) + "</td><td>" + esc(u.value) + "</td><td>" +
           std::to_string(r.first) + "</td><td>" +
           (u.error.empty() ? (u.saved ? "yes" : "no") : "error: " + esc(u.error)) + "</td></tr>\n";
  }
  for (const Feedback& f : run.feedback) {
    out += "<tr class=\"feedback\"><td>" + esc(f.network + "." + f.node) + "</td><td>" +
           esc(f.given) + "</td><td>preference feedback</td><td>" + esc(f.preferred) +
           "</td><td>1</td><td>line " + std::to_string(f.line) + "</td></tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string plan_graph_section(const Run& run, const ReportOptions& options) {
  if (!options.plan_graph || !run.plan) return "";
  if (run.plan->nodes.size() > options.max_drawn_actions) {
    return "<p class=\"meta\">The plan has " + std::to_string(run.plan->nodes.size()) +
           " actions, more than the report draws (" + std::to_string(options.max_drawn_actions) +
           "); <code>coplan graph PLAN.json -o plan.svg</code> draws it.</p>\n";
  }
  std::string error;
  auto svg = render_dot(ir::to_dot(*run.plan), "svg", error);
  if (!svg) return "<p class=\"error\">The plan graph could not be drawn: " + esc(error) + "</p>";
  return "<div class=\"plan-graph\">" + svg_element(*svg) + "</div>\n";
}

constexpr std::string_view kStyle = R"css(
body{font:14px/1.4 "DejaVu Sans",Helvetica,Arial,sans-serif;margin:16px 24px;color:#1d2733}
h1{font-size:20px;margin:0 0 4px}h2{font-size:16px;margin:24px 0 8px;border-bottom:1px solid #d5dbe2}
h3{font-size:14px}.meta{color:#5b6775;margin:0}
table{border-collapse:collapse}th,td{padding:2px 8px;border-bottom:1px solid #e6eaef;text-align:left;vertical-align:top}
td.diff{font-weight:bold}.util{display:inline-block;width:80px;height:8px;background:#e6eaef}
.util span{display:block;height:8px;background:#4e79a7}.dist{list-style:none;margin:0;padding:0}
.dist li.chosen{font-weight:bold}.pbar{display:inline-block;height:8px;background:#9ab3cf;margin-right:6px}
.dist li.chosen .pbar{background:#2e5c8a}.controls button{margin-right:4px}
#timeline-box{border:1px solid #d5dbe2}.gantt{display:block;width:100%;height:auto}
.gantt text{font-size:11px;fill:#1d2733}.lane-bg{fill:#fff}.lane-bg.odd{fill:#f5f7fa}
.lane.human .lane-label{font-weight:bold}.axis line{stroke:#e0e4ea}.axis text{fill:#5b6775}
.idle{fill:#f6d8a8;opacity:.55}.bar{stroke:#24313f;stroke-width:.5}.coarse{fill:#7f8c9a}
.bar.failed{stroke:#c62828;stroke-width:2;fill-opacity:.55}.bar.cancelled{fill-opacity:.35;stroke-dasharray:3 2}
.bar.unfinished{fill-opacity:.35}.bar.retracted{stroke:#7b1fa2;stroke-width:2;stroke-dasharray:4 2}
.mark{fill:none;stroke-width:2}.mark.failure{stroke:#c62828}.mark.timeout{stroke:#ef6c00}
.mark.retraction{fill:#7b1fa2;stroke:#4a148c;stroke-width:1}.mark.error-button{fill:#d32f2f;stroke:#000;stroke-width:.5}
.mark.ask{fill:#ffd54f;stroke:#8d6e00;stroke-width:1}.mark.answer{fill:#aed581;stroke:#33691e;stroke-width:1}
.mark.force{stroke:#37474f}line.mark.replan{stroke:#1565c0;stroke-dasharray:5 3}
line.mark.backend-lost,line.mark.plan-failed{stroke:#c62828;stroke-dasharray:2 2}
.legend{list-style:none;padding:0;display:flex;flex-wrap:wrap;gap:4px 14px;font-size:12px}
.legend svg{vertical-align:middle;margin-right:3px}
.swatch{display:inline-block;width:14px;height:10px;margin-right:4px;vertical-align:middle;border:1px solid #24313f}
.swatch.failed{border:2px solid #c62828}.swatch.cancelled{border-style:dashed;opacity:.5}
.swatch.retracted{border:2px dashed #7b1fa2}.swatch.idle{background:#f6d8a8;border-color:#f6d8a8}
.swatch.replan{border:0;border-left:2px dashed #1565c0;width:2px}
#details{min-height:3.2em;white-space:pre-wrap;font:12px monospace;background:#f5f7fa;padding:6px;margin-top:6px}
.plan-graph{overflow:auto;border:1px solid #d5dbe2;max-height:720px}.plan-graph svg{width:100%;height:auto}
.runs{display:flex;gap:24px;flex-wrap:wrap}.error{color:#c62828}
.k0{fill:#4e79a7;background:#4e79a7}.k1{fill:#f28e2b;background:#f28e2b}.k2{fill:#59a14f;background:#59a14f}
.k3{fill:#b6992d;background:#b6992d}.k4{fill:#499894;background:#499894}.k5{fill:#e15759;background:#e15759}
.k6{fill:#79706e;background:#79706e}.k7{fill:#d37295;background:#d37295}.k8{fill:#b07aa1;background:#b07aa1}
.k9{fill:#9d7660;background:#9d7660}.k10{fill:#86bcb6;background:#86bcb6}.k11{fill:#8cd17d;background:#8cd17d}
)css";

// Zoom (buttons, the wheel), pan (drag) and hover details. At full zoom the page shows the
// drawing made with it; zoomed in, the script draws from the data the visible attempts (or,
// when more than the limit are visible, each lane's busy stretches per pixel) and marks.
constexpr std::string_view kScript = R"js(
(function(){
'use strict';
const D=JSON.parse(document.getElementById('timeline-data').textContent);
const svg=document.getElementById('gantt'),st=document.getElementById('static'),dyn=document.getElementById('dynamic');
const details=document.getElementById('details'),NS='http://www.w3.org/2000/svg';
const SYM={};document.querySelectorAll('#symbols path').forEach(p=>{SYM[p.dataset.kind]=p.getAttribute('d');});
let t0=0,t1=D.end;
const X=t=>D.x0+(t-t0)/(t1-t0)*D.width;
function el(tag,attrs,title){const e=document.createElementNS(NS,tag);for(const k in attrs)e.setAttribute(k,attrs[k]);
 if(title){const ti=document.createElementNS(NS,'title');ti.textContent=title;e.appendChild(ti);}return e;}
function axis(){const span=t1-t0,raw=span/10,mag=Math.pow(10,Math.floor(Math.log10(raw)));let step=mag;
 for(const m of [1,2,5,10]){if(mag*m>=raw){step=mag*m;break;}}const g=el('g',{'class':'axis'});
 for(let t=Math.ceil(t0/step)*step;t<=t1+step*1e-9;t+=step){const x=X(t);
  g.appendChild(el('line',{x1:x,x2:x,y1:D.axis-6,y2:svg.getAttribute('height')}));
  const tx=el('text',{x:x+2,y:D.axis-10});tx.textContent=(+t.toFixed(6))+' s';g.appendChild(tx);}dyn.appendChild(g);}
function draw(){dyn.textContent='';const full=t0<=0&&t1>=D.end;st.style.display=full?'':'none';if(full)return;
 axis();const vis=t=>t>=t0&&t<=t1;
 for(const [r,s,e] of D.idle){if(e<t0||s>t1)continue;const a=X(Math.max(s,t0)),b=X(Math.min(e,t1));
  dyn.appendChild(el('rect',{'class':'idle',x:a,y:D.rows[r]+2,width:b-a,height:D.lane-4}));}
 const bars=D.bars.filter(b=>b[2]>=t0&&b[1]<=t1),y=r=>D.rows[r]+(D.lane-D.bar)/2;
 if(bars.length<=D.limit){for(const [r,s,e,c,title] of bars){const a=X(Math.max(s,t0)),b=X(Math.min(e,t1));
   dyn.appendChild(el('rect',{'class':c,x:a,y:y(r),width:Math.max(1,b-a),height:D.bar,'data-start':s,'data-end':e},title));}}
 else{const px=(t1-t0)/D.width,open={};for(const [r,s,e] of bars){const o=open[r];
   if(o&&s<=o[1]+px){o[1]=Math.max(o[1],e);o[2]++;continue;}if(o)flush(r,o);open[r]=[s,e,1];}
  for(const r in open)flush(+r,open[r]);}
 function flush(r,o){const a=X(Math.max(o[0],t0)),b=X(Math.min(o[1],t1));
  dyn.appendChild(el('rect',{'class':'coarse',x:a,y:y(r),width:Math.max(1,b-a),height:D.bar},o[2]+' attempts (zoom in for each)'));}
 const seen=new Set();for(const [r,t,k,title] of D.marks){if(!vis(t))continue;const x=X(t);
  if(bars.length>D.limit){const key=r+' '+k+' '+Math.round(x);if(seen.has(key))continue;seen.add(key);}
  if(r<0){const span=D.runs[-r-1];dyn.appendChild(el('line',{'class':'mark '+k,x1:x,x2:x,y1:span[0],y2:span[1]},title));}
  else dyn.appendChild(el('path',{'class':'mark '+k,d:SYM[k]||'M0,-6L0,6',transform:'translate('+x+','+(D.rows[r]+D.lane/2)+')'},title));}}
function zoom(f,at){const c=at===undefined?(t0+t1)/2:at;let w=Math.min(D.end,Math.max(D.end/1e6,(t1-t0)*f));
 t0=Math.max(0,c-(c-t0)*w/(t1-t0));t1=Math.min(D.end,t0+w);t0=Math.max(0,t1-w);draw();}
function timeAt(ev){const r=svg.getBoundingClientRect(),x=(ev.clientX-r.left)*svg.viewBox.baseVal.width/r.width;
 return t0+(x-D.x0)/D.width*(t1-t0);}
document.getElementById('zoom-in').onclick=()=>zoom(0.5);document.getElementById('zoom-out').onclick=()=>zoom(2);
document.getElementById('zoom-reset').onclick=()=>{t0=0;t1=D.end;draw();};
svg.addEventListener('wheel',ev=>{if(!ev.ctrlKey&&!ev.shiftKey)return;ev.preventDefault();zoom(ev.deltaY<0?0.8:1.25,timeAt(ev));},{passive:false});
let drag=null;svg.addEventListener('mousedown',ev=>{drag={x:ev.clientX,t0,t1};});
window.addEventListener('mouseup',()=>{drag=null;});
svg.addEventListener('mousemove',ev=>{if(drag){const r=svg.getBoundingClientRect();
  const dt=(ev.clientX-drag.x)*svg.viewBox.baseVal.width/r.width/D.width*(drag.t1-drag.t0);
  const w=drag.t1-drag.t0;t0=Math.min(Math.max(0,drag.t0-dt),D.end-w);t1=t0+w;if(w<D.end)draw();return;}
 const ti=ev.target.querySelector&&ev.target.querySelector('title');if(ti)details.textContent=ti.textContent;});
window.coplanTimeline={zoom:(a,b)=>{t0=a;t1=b;draw();},reset:()=>{t0=0;t1=D.end;draw();}};
})();
)js";

std::string symbols() {
  std::string out = "<svg id=\"symbols\" width=\"0\" height=\"0\" style=\"position:absolute\">";
  for (MarkKind k : {MarkKind::failure, MarkKind::timeout, MarkKind::retraction,
                     MarkKind::error_button, MarkKind::ask, MarkKind::answer, MarkKind::force}) {
    out +=
        "<path data-kind=\"" + std::string(to_string(k)) + "\" d=\"" + Timeline::symbol(k) + "\"/>";
  }
  return out + "</svg>\n";
}

}  // namespace

std::string html_report(const std::vector<Run>& runs, const ReportOptions& options) {
  Timeline timeline(runs, options);
  std::string title = runs.size() == 2 ? "Coplan runs compared" : "Coplan run report";
  std::string plan_name;
  if (!runs.empty() && runs[0].plan)
    plan_name = runs[0].plan->domain + " / " + runs[0].plan->problem;
  std::string out;
  out.reserve(1 << 20);
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         esc(title + (plan_name.empty() ? "" : ": " + plan_name)) +
         "</title>\n<meta name=\"viewport\" content=\"width=device-width\">\n<style>" +
         std::string(kStyle) + "</style>\n</head>\n<body>\n";
  out += "<h1>" + esc(title) + "</h1>\n";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    out += "<p class=\"meta\">" +
           esc((runs.size() > 1 ? std::string(1, static_cast<char>('A' + r)) + ": " : "") +
               runs[r].file + " — " +
               (runs[r].plan ? runs[r].plan->domain + " / " + runs[r].plan->problem : "") + ", " +
               runs[r].summary.status + ", " + std::to_string(runs[r].lines) + " trace lines") +
           "</p>\n";
  }
  if (runs.size() == 2) {
    const double d = runs[1].summary.makespan - runs[0].summary.makespan;
    out += "<p class=\"makespan-difference\" data-difference=\"" + secs(d) +
           "\"><strong>Makespan difference (B − A): " + (d > 0 ? "+" : "") + secs(d) +
           " s</strong> (" +
           (d > 0   ? "B is slower"
            : d < 0 ? "B is faster"
                    : "the same") +
           ")</p>\n";
  }
  out += "<h2>Summary</h2>\n" + summary_table(runs);
  out +=
      "<h2>Timeline</h2>\n<div class=\"controls\"><button id=\"zoom-in\" type=\"button\">zoom "
      "in</button><button id=\"zoom-out\" type=\"button\">zoom out</button><button "
      "id=\"zoom-reset\" type=\"button\">whole run</button> <small>Ctrl+wheel zooms at the "
      "pointer, dragging pans; hover for details.</small></div>\n";
  out += timeline.legend() + symbols();
  out += "<div id=\"timeline-box\">\n" + timeline.svg() +
         "</div>\n<div id=\"details\">Hover over "
         "an attempt or a mark for its details and its trace line.</div>\n";
  out += "<h2>Plan graph</h2>\n<div class=\"runs\">";
  for (const Run& r : runs) {
    out += "<div>" + (runs.size() > 1 ? "<h3>" + esc(r.file) + "</h3>" : std::string()) +
           plan_graph_section(r, options) + "</div>";
  }
  out += "</div>\n<h2>Choices and their posteriors</h2>\n<div class=\"runs\">";
  for (const Run& r : runs) {
    out += "<div>" + (runs.size() > 1 ? "<h3>" + esc(r.file) + "</h3>" : std::string()) +
           choices_section(r) + learning_section(r) + "</div>";
  }
  out += "</div>\n";
  std::string undrawn;
  for (const Run& r : runs) {
    for (const auto& [event, n] : r.undrawn) {
      undrawn += (undrawn.empty() ? "" : ", ") + event + " " + std::to_string(n);
    }
  }
  if (!undrawn.empty()) {
    out += "<p class=\"meta\">Trace lines not drawn (world state, agent and bookkeeping events): " +
           esc(undrawn) + ".</p>\n";
  }
  out += "<script type=\"application/json\" id=\"timeline-data\">" + script_json(timeline.data()) +
         "</script>\n<script>" + std::string(kScript) + "</script>\n</body>\n</html>\n";
  return out;
}

std::string write_report(const std::string& trace_text, const std::string& trace_name,
                         const std::string& path, const ReportOptions& options) {
  std::string error;
  auto run = read_run(trace_text, trace_name, error);
  if (!run) return error;
  return write_file_atomic(path, html_report({std::move(*run)}, options));
}

}  // namespace coplan::report
