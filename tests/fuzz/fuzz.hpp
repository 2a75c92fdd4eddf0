// Shared pieces of the fuzz targets (tests/fuzz/README.md). Each target defines
// LLVMFuzzerTestOneInput; it is linked with libFuzzer (tools/fuzz, clang) or with the standalone
// driver (driver.cpp) that the test suite runs. A property that does not hold calls fuzz_fail,
// which prints the reason and aborts, so both libFuzzer and the driver report the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace coplan::fuzz {

[[noreturn]] void fail(std::string_view property, std::string_view detail);

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace coplan::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
