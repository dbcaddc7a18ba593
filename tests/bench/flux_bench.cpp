// Google Benchmark: both flux models (LM and the LI-COR exponential fit with
// goFlux diagnostics) on a 300-sample closure. Target: at most 1 ms.
// Run: build/bench/flux_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "robot/gas/flux.hpp"

namespace {

we::gas::Closure closure_300() {
  we::gas::Closure c;
  c.gas = we::gas::Gas::kCh4;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.6);
  for (int i = 0; i < 300; ++i) {
    c.t_s.push_back(i);
    c.conc.push_back(2100.0 + (2000.0 - 2100.0) * std::exp(-0.004 * i) + noise(rng));
    c.h2o_ppm.push_back(12000.0);
  }
  return c;
}

void BM_FluxBothModels300(benchmark::State& state) {
  const auto c = closure_300();
  we::gas::FluxParams p;
  p.dead_band_s = 0.0;
  for (auto _ : state) {
    auto r = we::gas::compute_flux(c, p);
    benchmark::DoNotOptimize(r.best_flux);
  }
}
BENCHMARK(BM_FluxBothModels300)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
