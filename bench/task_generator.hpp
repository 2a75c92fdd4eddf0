// Writes large valid task files for benchmarks and robustness tests: many parts, operators,
// tasks with BN-chosen methods, and networks with tables. Deterministic for a given size.
#pragma once

#include <string>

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
    out += "  effect {\n    done" + n + "(p);\n    when held(p) {\n      not held(p);\n    }\n  }\n";
    out += "  duration 2;\n}\n\n";
    out += "task t" + n + "(p: Part)\n  choose N" + n + ".Y given X = x1;\n\n";
    out += "method m" + n + "a for t" + n + "(p) case y0 {\n  vars a: Arm;\n  pre not done" + n +
           "(p);\n  do {\n    op" + n + "(a, p);\n  }\n}\n\n";
    out += "method m" + n + "b for t" + n + "(p) case y1 {\n  vars a: Arm, b: Arm;\n  do {\n    parallel {\n      op" +
           n + "(a, p);\n      op" + n + "(b, p);\n    }\n  }\n}\n\n";
    out += "bn N" + n + " {\n  node X { x0, x1, x2 };\n  node Y { y0, y1 } given X;\n";
    out += "  cpt X probabilities { 0.2, 0.3, 0.5; }\n";
    out += "  cpt Y counts {\n    x0: 1, 2;\n    x1: 3, 4;\n    x2: 5, 6;\n  }\n}\n\n";
  }
  return out;
}

}  // namespace coplan::bench
