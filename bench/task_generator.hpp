// Writes large valid task files for benchmarks and robustness tests: many parts, operators,
// tasks with BN-chosen methods, and networks with tables. Deterministic for a given size.
#pragma once

#include <algorithm>
#include <random>
#include <string>
#include <vector>

namespace coplan::bench {

// One generated unit is about 1.3 kB; units are appended until `bytes` is reached.
inline std::string generate_task_file(std::size_t bytes) {
  std::string out =
      "/// Generated domain for front-end benchmarks.\n"
      "domain generated;\n\nimport \"std/baxter\";\nimport \"std/human\";\n\n";
  out.reserve(bytes + 2048);
  for (std::size_t i = 0; out.size() < bytes; ++i) {
    std::string n = std::to_string(i);
    out += "object P" + n + "a, P" + n + "b : Part;\n";
    out += "/// Unit " + n + " is finished for this part.\npredicate done" + n + "(p: Part);\n\n";
    out += "operator op" + n + "(a: Arm, p: Part) by a {\n";
    out += "  pre loose(p) and hand_empty(a) and not done" + n + "(p);\n";
    out +=
        "  effect {\n    done" + n + "(p);\n    when held(p) {\n      not held(p);\n    }\n  }\n";
    out += "  duration 2;\n}\n\n";
    out += "task t" + n + "(p: Part)\n  choose N" + n + ".Y given X = x1;\n\n";
    out += "method m" + n + "a for t" + n + "(p) case y0 {\n  vars a: Arm;\n  pre not done" + n +
           "(p);\n  do {\n    op" + n + "(a, p);\n  }\n}\n\n";
    out += "method m" + n + "b for t" + n +
           "(p) case y1 {\n  vars a: Arm, b: Arm;\n  do {\n    parallel {\n      op" + n +
           "(a, p);\n      op" + n + "(b, p);\n    }\n  }\n}\n\n";
    out += "bn N" + n + " {\n  node X { x0, x1, x2 };\n  node Y { y0, y1 } given X;\n";
    out += "  cpt X probabilities { 0.2, 0.3, 0.5; }\n";
    out += "  cpt Y counts {\n    x0: 1, 2;\n    x1: 3, 4;\n    x2: 5, 6;\n  }\n}\n\n";
  }
  return out;
}

// A blocks-world problem for domains/blocks: n blocks in random towers, a random goal
// arrangement, deterministic for a given n. `blocks_task` is the domain file to import.
inline std::string generate_blocks_problem(int n, const std::string& blocks_task) {
  std::mt19937 rng(12345u + static_cast<unsigned>(n));
  auto towers = [&](std::vector<int>& below) {
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
    std::shuffle(order.begin(), order.end(), rng);
    below.assign(static_cast<std::size_t>(n), -1);
    for (std::size_t i = 1; i < order.size(); ++i) {
      if (rng() % 3 != 0) below[static_cast<std::size_t>(order[i])] = order[i - 1];
    }
  };
  std::vector<int> pos, goal;
  towers(pos);
  towers(goal);
  std::vector<int> done(static_cast<std::size_t>(n), -1);  // -1 unknown
  auto is_done = [&](auto&& self, int b) -> bool {
    auto u = static_cast<std::size_t>(b);
    if (done[u] < 0) {
      done[u] = pos[u] == goal[u] && (pos[u] < 0 || self(self, pos[u])) ? 1 : 0;
    }
    return done[u] == 1;
  };
  auto name = [](int b) { return b < 0 ? std::string("table") : "b" + std::to_string(b); };
  std::vector<bool> covered(static_cast<std::size_t>(n), false);
  for (int b = 0; b < n; ++b) {
    if (pos[static_cast<std::size_t>(b)] >= 0)
      covered[static_cast<std::size_t>(pos[static_cast<std::size_t>(b)])] = true;
  }
  std::string s = "import \"" + blocks_task +
                  "\";\nproblem random_blocks for blocks {\n  agent hand : Gripper;\n";
  for (int b = 0; b < n; ++b) s += "  object " + name(b) + " : Block;\n";
  s += "  init {\n";
  for (int b = 0; b < n; ++b) {
    auto u = static_cast<std::size_t>(b);
    s += "    pos(" + name(b) + ") = " + name(pos[u]) + ";\n    goal(" + name(b) +
         ") = " + name(goal[u]) + ";\n";
    if (!covered[u]) s += "    clear(" + name(b) + ");\n";
    if (is_done(is_done, b)) s += "    done(" + name(b) + ");\n";
  }
  return s + "  }\n  tasks {\n    stack_all();\n  }\n}\n";
}

}  // namespace coplan::bench
