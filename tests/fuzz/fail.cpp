#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/fuzz.hpp"

namespace coplan::fuzz {

void fail(std::string_view property, std::string_view detail) {
  std::fprintf(stderr, "fuzz: property violated: %.*s\n%.*s\n", static_cast<int>(property.size()),
               property.data(), static_cast<int>(detail.size()), detail.data());
  std::abort();
}

}  // namespace coplan::fuzz
