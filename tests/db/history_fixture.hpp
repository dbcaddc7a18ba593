#pragma once

// A database with two runs of one closure each, written through the real
// RecordWriter: the history and export tests read it back.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <tuple>

#include "db/dataset_export.hpp"
#include "db/migrations.hpp"
#include "db/record_writer.hpp"
#include "db/site_repository.hpp"
#include "tests/test_paths.hpp"

namespace we::db::fixtures {

inline site::Site two_ring_site() {
  site::Site s;
  s.name = "bog";
  s.datum = {56.0, 10.0, 5.0};
  s.rings = {{"A", {10.0, 0.0}, 0.05, 0.2, 0.0}, {"B", {0.0, 20.0}, 0.05, 0.2, 0.0}};
  s.start_pose = {0.0, 0.0, 0.0};
  return s;
}

inline runtime::VisitRecord visit(const std::string& run, const std::string& ring,
                                  const char* status, bool final) {
  runtime::VisitRecord v;
  v.run_key = run;
  v.visit_key = run + "-" + ring;
  v.site = "bog";
  v.ring = ring;
  v.status = status;
  v.final = final;
  v.tcp_error_m = 0.004;
  v.message = final ? "done, \"sealed\", chamber up" : "";  // a comma and quotes to escape
  v.chamber_area_m2 = 0.0318;
  v.chamber_volume_m3 = 0.004244;
  v.chamber_pressure_pa = 101325.0;
  v.chamber_temperature_k = 288.15;
  return v;
}

/// Two runs: run-1 samples ring A, run-2 ring B; each closure has 300 s of
/// LI-7810 samples (CO2, CH4, H2O) at 1 Hz and LI-7820 samples (N2O) offset
/// by 0.5 s, and LM and HM fluxes for three gases fitted over [20, 300] s.
struct HistoryFixture {
  HistoryFixture() {
    path = dir.path() / "d.db";
    {
      Database db(path);
      migrate(db);
      SiteRepository(db).upsert(two_ring_site());
    }
    RecordWriter w(path, {});
    for (const auto& [run, ring, slope] :
         {std::tuple{"run-1", "A", 0.05}, std::tuple{"run-2", "B", 0.08}}) {
      w.offer(runtime::RunRecord{run, "bog", "", "running", "", false});
      w.offer(visit(run, ring, "sampling", false));
      for (int i = 0; i < 300; ++i) {
        runtime::GasSampleRecord g;
        g.visit_key = std::string(run) + "-" + ring;
        g.analyzer = "LI-7810";
        g.t_s = i;
        g.co2_ppm = 420.0 + slope * i;
        g.ch4_ppb = 2000.0 + 0.1 * i;
        g.h2o_ppm = 12000.0;
        g.cell_pressure_pa = 99000.0;
        g.cell_temperature_k = 328.15;
        w.offer(g);
        g.analyzer = "LI-7820";
        g.t_s = i + 0.5;
        g.co2_ppm = g.ch4_ppb = std::nan("");
        g.n2o_ppb = 330.0 + 0.001 * i;
        w.offer(g);
      }
      for (const char* gas : {"co2", "ch4", "n2o"}) {
        for (const char* model : {"lm", "hm"}) {
          runtime::FluxRecord f{std::string(run) + "-" + ring,
                                gas,
                                model,
                                std::string(model) == "lm" ? slope * 10 : slope * 11,
                                std::string(gas) == "co2" ? "umol m-2 s-1" : "nmol m-2 s-1",
                                0.99,
                                0.5,
                                std::string(model) == "lm" ? 1e-9 : std::nan(""),
                                0.02,
                                1.1,
                                0.004,
                                281,
                                std::string(model) == "lm",
                                ""};
          f.se = 0.01;
          f.aicc = std::string(model) == "lm" ? -100.0 : -110.0;
          f.window_start_s = 20.0;
          f.window_end_s = 300.0;
          w.offer(f);
        }
      }
      w.offer(runtime::EventRecord{{1.0, runtime::EventLevel::kInfo, "sampling", "closure done"}});
      w.offer(visit(run, ring, "done", true));
      w.offer(
          runtime::RunRecord{run, "bog", "", "completed", "done, \"sealed\", chamber up", true});
    }
    EXPECT_TRUE(w.flush());
    EXPECT_EQ(w.stats().dropped(), 0u);
  }

  std::string run(ExportFormat format, const ExportFilter& f = {},
                  ExportSummary* summary = nullptr) {
    Database db(path, 5000, Database::Mode::kReadOnly);
    std::ostringstream out;
    const auto s = export_dataset(db, format, f, out);
    if (summary) *summary = s;
    return out.str();
  }

  std::int64_t run_id(const std::string& key) {
    Database db(path);
    auto st = db.prepare("SELECT id FROM runs WHERE run_key = ?1");
    st.bind(1, key);
    st.step();
    return st.column_int(0);
  }

  we::test::TempDir dir;
  std::filesystem::path path;
};

}  // namespace we::db::fixtures
