// A closure as CSV text through the reader and the whole flux analysis
// (both models, the goFlux rules, the step search and its removal): the
// reader parses or throws its own ImportError; the analysis of what it
// parsed never throws (the chamber and parameters are valid), its steps
// are in time order with well-formed spans, only rises are removed, and it
// never uses more observations than the closure has.
#include <cmath>
#include <sstream>
#include <string>

#include "robot/gas/closure_csv.hpp"
#include "robot/gas/flux.hpp"
#include "robot/gas/licor_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using we::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte picks the gas and the dead band; the rest is the file.
  const auto gas = static_cast<we::gas::Gas>(data[0] % 3);
  std::istringstream in(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  we::gas::Closure closure;
  try {
    closure = we::gas::read_closure_csv(in, "fuzz.csv", gas, 1.0);
  } catch (const we::gas::ImportError&) {
    return 0;  // the documented refusal
  }
  check(closure.h2o_ppm.empty() || closure.h2o_ppm.size() == closure.t_s.size(),
        "an H2O column of another length than the times");
  we::gas::FluxParams params;
  params.dead_band_s = static_cast<double>(data[0] / 3 % 30);
  const auto r = we::gas::compute_flux(closure, params);
  check(r.n >= 0 && static_cast<std::size_t>(r.n) <= closure.t_s.size(),
        "more observations than samples");
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const auto& s = r.steps[i];
    check(!(s.to_s < s.from_s), "a step whose span ends before it starts");
    check(!s.removed || s.size > 0.0, "a fall taken out of the fits");
    if (i > 0) check(!(s.t_s < r.steps[i - 1].t_s), "steps out of time order");
  }
  check(r.steps.empty() || r.flags.size() >= r.steps.size(), "a step without its flag");
  return 0;
}
