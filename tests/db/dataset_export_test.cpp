#include "db/dataset_export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "db/site_repository.hpp"
#include "tests/db/history_fixture.hpp"

namespace we::db {
namespace {

using Row = std::map<std::string, std::string>;

/// RFC 4180 reader (quoted fields, doubled quotes, commas and newlines inside
/// quotes), independent of the writer's code.
std::vector<Row> parse_csv(const std::string& text,
                           std::vector<std::string>* header_out = nullptr) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
    } else if (c == '\n') {
      fields.push_back(std::move(field));
      field.clear();
      records.push_back(std::move(fields));
      fields.clear();
    } else {
      field += c;
    }
  }
  EXPECT_TRUE(field.empty() && fields.empty()) << "the file does not end with a newline";
  EXPECT_FALSE(records.empty()) << "no header";
  std::vector<Row> rows;
  if (records.empty()) return rows;
  const auto& header = records.front();
  if (header_out) *header_out = header;
  for (std::size_t r = 1; r < records.size(); ++r) {
    EXPECT_EQ(records[r].size(), header.size()) << "row " << r;
    Row row;
    for (std::size_t k = 0; k < header.size() && k < records[r].size(); ++k)
      row[header[k]] = records[r][k];
    rows.push_back(std::move(row));
  }
  return rows;
}

using fixtures::two_ring_site;
using Fixture = fixtures::HistoryFixture;

double num(const Row& r, const std::string& key) {
  const auto it = r.find(key);
  if (it == r.end() || it->second.empty()) return std::nan("");
  return std::stod(it->second);
}

TEST(DatasetExport, SamplesCsvHasGofluxColumnsAndEveryStoredSample) {
  Fixture fx;
  std::vector<std::string> header;
  ExportSummary summary;
  const auto rows = parse_csv(fx.run(ExportFormat::kSamplesCsv, {}, &summary), &header);
  ASSERT_EQ(rows.size(), 1200u);
  EXPECT_EQ(summary.rows, 1200u);
  EXPECT_EQ(summary.visits, 2u);
  for (const char* column : {"UniqueID", "POSIX.time", "Etime", "flag", "CO2dry_ppm", "CH4dry_ppb",
                             "N2Odry_ppb", "H2O_ppm", "CO2_prec", "Pcham", "Tcham", "Area", "Vtot",
                             "time_utc", "lat", "lon", "run", "ring"})
    EXPECT_NE(std::find(header.begin(), header.end(), column), header.end()) << column;
  std::map<std::string, int> per_id;
  std::map<std::string, double> first_flagged_etime;
  for (const auto& r : rows) {
    ++per_id[r.at("UniqueID")];
    EXPECT_EQ(r.at("UniqueID"), r.at("visit") + "_" + r.at("analyzer"));
    EXPECT_NEAR(num(r, "Area"), 318.0, 1e-9);     // cm2
    EXPECT_NEAR(num(r, "Vtot"), 4.244, 1e-9);     // L
    EXPECT_NEAR(num(r, "Pcham"), 101.325, 1e-9);  // kPa
    EXPECT_NEAR(num(r, "Tcham"), 15.0, 1e-9);     // degC
    EXPECT_NEAR(num(r, "cell_temperature_C"), 55.0, 1e-9);
    const double t = num(r, "closure_t_s");
    EXPECT_EQ(r.at("flag"), t >= 20.0 && t <= 300.0 ? "1" : "0") << t;
    if (r.at("flag") == "1" && !first_flagged_etime.count(r.at("UniqueID")))
      first_flagged_etime[r.at("UniqueID")] = num(r, "Etime");
    if (r.at("analyzer") == "LI-7810") {
      const double slope = r.at("ring") == "A" ? 0.05 : 0.08;
      EXPECT_DOUBLE_EQ(num(r, "CO2dry_ppm"), 420.0 + slope * t);
      EXPECT_TRUE(r.at("N2Odry_ppb").empty());
    } else {
      EXPECT_TRUE(r.at("CO2dry_ppm").empty());
      EXPECT_NEAR(num(r, "N2Odry_ppb"), 330.0 + 0.001 * (t - 0.5), 1e-9);
    }
    // The ISO time and POSIX.time are the same instant.
    EXPECT_EQ(r.at("time_utc").size(), 24u) << r.at("time_utc");
    EXPECT_EQ(r.at("time_utc").back(), 'Z');
  }
  EXPECT_EQ(per_id.size(), 4u);  // two closures x two analyzers
  for (const auto& [id, n] : per_id) EXPECT_EQ(n, 300) << id;
  // goFlux stops unless the first flagged row of each UniqueID has Etime 0.
  ASSERT_EQ(first_flagged_etime.size(), 4u);
  for (const auto& [id, e] : first_flagged_etime) EXPECT_EQ(e, 0.0) << id;
}

TEST(DatasetExport, FiltersSelectByRingRunAndTime) {
  Fixture fx;
  ExportFilter ring_a;
  ring_a.ring = "A";
  for (const auto& r : parse_csv(fx.run(ExportFormat::kSamplesCsv, ring_a)))
    EXPECT_EQ(r.at("ring"), "A");
  EXPECT_EQ(parse_csv(fx.run(ExportFormat::kSamplesCsv, ring_a)).size(), 600u);
  ExportFilter run2;
  run2.run = fx.run_id("run-2");
  const auto rows = parse_csv(fx.run(ExportFormat::kFluxesCsv, run2));
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) EXPECT_EQ(r.at("ring"), "B");
  // Every sample was recorded within the last minute: a window in the
  // future selects none, a window around now all of them.
  const double now = static_cast<double>(std::time(nullptr));
  ExportFilter future;
  future.from_unix_s = now + 3600;
  ExportSummary s;
  const auto text = fx.run(ExportFormat::kSamplesCsv, future, &s);
  EXPECT_EQ(s.rows, 0u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);  // the header alone
  ExportFilter around;
  around.from_unix_s = now - 3600;
  around.to_unix_s = now + 3600;
  EXPECT_EQ(parse_csv(fx.run(ExportFormat::kSamplesCsv, around)).size(), 1200u);
}

TEST(DatasetExport, FluxTablePairsBothModelsWithEveryDiagnostic) {
  Fixture fx;
  std::vector<std::string> header;
  const auto rows = parse_csv(fx.run(ExportFormat::kFluxesCsv), &header);
  ASSERT_EQ(rows.size(), 6u);  // two closures x three gases
  for (const char* column :
       {"LM.flux", "LM.SE", "LM.r2", "LM.p.val", "LM.RMSE", "LM.AICc", "HM.flux", "HM.SE",
        "HM.AICc", "MDF", "g.fact", "k.max_per_s", "best.model", "best.flux", "flags", "nb.obs",
        "window_start_s", "window_end_s", "flux_units"})
    EXPECT_NE(std::find(header.begin(), header.end(), column), header.end()) << column;
  for (const auto& r : rows) {
    const double slope = r.at("ring") == "A" ? 0.05 : 0.08;
    EXPECT_DOUBLE_EQ(num(r, "LM.flux"), slope * 10);
    EXPECT_DOUBLE_EQ(num(r, "HM.flux"), slope * 11);
    EXPECT_EQ(r.at("best.model"), "LM");
    EXPECT_DOUBLE_EQ(num(r, "best.flux"), slope * 10);
    EXPECT_DOUBLE_EQ(num(r, "LM.AICc"), -100.0);
    EXPECT_DOUBLE_EQ(num(r, "HM.AICc"), -110.0);
    EXPECT_EQ(num(r, "nb.obs"), 281);
    EXPECT_EQ(r.at("flux_units"), r.at("gas") == "co2" ? "umol m-2 s-1" : "nmol m-2 s-1");
    EXPECT_EQ(r.at("status"), "done");
    EXPECT_NEAR(num(r, "Area_cm2"), 318.0, 1e-9);
  }
}

TEST(DatasetExport, GeoJsonPointsAreLonLatWithLatestFluxesAndVisitCounts) {
  Fixture fx;
  const auto doc = nlohmann::json::parse(fx.run(ExportFormat::kGeoJson));
  EXPECT_EQ(doc["type"], "FeatureCollection");
  ASSERT_EQ(doc["features"].size(), 2u);
  for (const auto& f : doc["features"]) {
    EXPECT_EQ(f["geometry"]["type"], "Point");
    const double lon = f["geometry"]["coordinates"][0];
    const double lat = f["geometry"]["coordinates"][1];
    // The datum is 56 N, 10 E: longitude first (RFC 7946), not latitude.
    EXPECT_NEAR(lon, 10.0, 0.001);
    EXPECT_NEAR(lat, 56.0, 0.001);
    const auto& p = f["properties"];
    EXPECT_EQ(p["visits"], 1);
    const double slope = p["ring"] == "A" ? 0.05 : 0.08;
    EXPECT_DOUBLE_EQ(p["fluxes"]["co2"]["flux"].get<double>(), slope * 10);
    EXPECT_EQ(p["fluxes"]["co2"]["model"], "lm");
    // Ring A is 10 m east of the datum, ring B 20 m north.
    if (p["ring"] == "A") {
      EXPECT_GT(lon, 10.0);
    } else {
      EXPECT_GT(lat, 56.0);
    }
  }
}

TEST(DatasetExport, RunJsonHoldsVisitsFluxesSamplesAndEvents) {
  Fixture fx;
  ExportFilter run1;
  run1.run = fx.run_id("run-1");
  const auto doc = nlohmann::json::parse(fx.run(ExportFormat::kRunJson, run1));
  ASSERT_EQ(doc["runs"].size(), 1u);
  const auto& r = doc["runs"][0];
  EXPECT_EQ(r["run_key"], "run-1");
  EXPECT_EQ(r["status"], "completed");
  ASSERT_EQ(r["visits"].size(), 1u);
  const auto& v = r["visits"][0];
  EXPECT_EQ(v["ring"], "A");
  EXPECT_EQ(v["message"], "done, \"sealed\", chamber up");
  EXPECT_EQ(v["fluxes"].size(), 6u);
  EXPECT_EQ(v["samples"].size(), 600u);
  EXPECT_TRUE(v["samples"][0]["n2o_ppb"].is_null() || v["samples"][0]["co2_ppm"].is_null());
  EXPECT_GE(r["events"].size(), 1u);
  const auto all = nlohmann::json::parse(fx.run(ExportFormat::kRunJson));
  EXPECT_EQ(all["runs"].size(), 2u);
}

TEST(DatasetExport, ASelectionOfWhatIsNotThereIsAClearError) {
  Fixture fx;
  auto message = [&](const ExportFilter& f) {
    try {
      fx.run(ExportFormat::kSamplesCsv, f);
    } catch (const ExportError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  ExportFilter f;
  f.ring = "Z";
  EXPECT_NE(message(f).find("no ring named 'Z'"), std::string::npos) << message(f);
  f = {};
  f.site = "fen";
  EXPECT_NE(message(f).find("no site named 'fen'"), std::string::npos) << message(f);
  f = {};
  f.run = 999;
  EXPECT_NE(message(f).find("no run with id 999"), std::string::npos) << message(f);
  // A second site with a ring A makes "A" ambiguous without --site.
  {
    Database db(fx.path);
    auto other = two_ring_site();
    other.name = "fen";
    SiteRepository(db).upsert(other);
  }
  f = {};
  f.ring = "A";
  EXPECT_NE(message(f).find("several sites (bog, fen)"), std::string::npos) << message(f);
  f.site = "bog";
  EXPECT_EQ(message(f), "(no error)");
}

TEST(DatasetExport, RefusesAFileThatIsNotOurs) {
  test::TempDir dir;
  {
    Database db(dir.path() / "x.db");
    db.exec("CREATE TABLE things (a)");
  }
  Database db(dir.path() / "x.db");
  std::ostringstream out;
  EXPECT_THROW(export_dataset(db, ExportFormat::kSamplesCsv, {}, out), DbError);
  EXPECT_TRUE(out.str().empty());
}

TEST(DatasetExport, IsoTimesAreReadWithTheirOffsets) {
  test::TempDir dir;
  Database db(dir.path() / "t.db");
  EXPECT_EQ(parse_iso_utc(db, "1970-01-02T00:00:00Z"), 86400.0);
  EXPECT_EQ(parse_iso_utc(db, "1970-01-02T02:00:00+02:00"), 86400.0);
  EXPECT_EQ(parse_iso_utc(db, "1970-01-02"), 86400.0);
  EXPECT_FALSE(parse_iso_utc(db, "2459000.5"));  // a Julian day number is not a date
  EXPECT_FALSE(parse_iso_utc(db, "2026-13-45"));
  EXPECT_FALSE(parse_iso_utc(db, "yesterday"));
  EXPECT_EQ(parse_export_format("fluxes-csv"), ExportFormat::kFluxesCsv);
  EXPECT_FALSE(parse_export_format("xlsx"));
}

}  // namespace
}  // namespace we::db
