// libFuzzer target for the .veg reader (see fuzz_targets.hpp and run_fuzzers.sh).
#include "fuzz_targets.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bbfem::fuzz::run_veg(data, size);
  return 0;
}
