// The LI-COR .data reader on arbitrary text: it parses or throws its own
// ImportError (never another exception, never a crash), and what it parses
// is rectangular: one time and one value per row in every column.
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "robot/gas/licor_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using we::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto series = we::gas::parse_licor_data(in, "fuzz.data");
    for (const auto& [name, values] : series.numeric)
      check(values.size() == series.t_unix_s.size(), "a column longer or shorter than the times");
  } catch (const we::gas::ImportError&) {
    // The documented refusal.
  }
  return 0;
}
