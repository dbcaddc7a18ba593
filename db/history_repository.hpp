#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/database.hpp"

namespace we::db {

/// A selection of history; an empty field selects everything. Times are Unix
/// [s]: a run or visit belongs to [from, to) when it started in it, a sample
/// or an event when it was recorded in it. Pages are keyset-paginated on the
/// rows' ids: `after_id` 0 starts at the beginning, a page's `next_after`
/// continues it (stable while rows are added, unlike OFFSET).
struct HistoryQuery {
  std::string site;
  std::string ring;
  std::optional<std::int64_t> run;
  std::optional<double> from_unix_s;
  std::optional<double> to_unix_s;
  std::int64_t after_id = 0;
  int limit = 100;  ///< rows per page, 1 to kMaxPage

  static constexpr int kMaxPage = 1000;
};

template <class Row>
struct Page {
  std::vector<Row> rows;
  std::optional<std::int64_t> next_after;  ///< empty on the last page
};

struct RunRow {
  std::int64_t id = 0;
  std::string run_key;
  std::optional<std::int64_t> mission_id;
  std::string status;
  std::string started_utc;
  std::string ended_utc;  ///< "" while running
  std::string message;
  std::int64_t visits = 0;
};

struct VisitRow {
  std::int64_t id = 0;
  std::string key;  ///< visit_key, or "visit-<id>" for rows written without one
  std::int64_t run_id = 0;
  std::string ring;
  std::string site;
  std::string started_utc;
  std::string ended_utc;
  std::string status;
  std::string message;
  std::optional<double> area_m2, volume_m3, pressure_pa, temperature_k;  ///< the chamber
  std::optional<double> lat_deg, lon_deg;                                ///< the ring
  std::optional<double> tcp_error_m;
  std::optional<double> window_start_s, window_end_s;  ///< of its fluxes, since touch-down [s]
  std::optional<std::int64_t> attempt;                 ///< navigations to the ring in its run
  std::string targeting;                 ///< registered, centroid_fallback, taught_position; ""
  std::optional<double> staging_time_s;  ///< start to the staging pose [s]
  std::optional<bool> sealed;            ///< the lift reported the chamber on the collar
};

struct FluxRow {
  std::int64_t id = 0;
  std::int64_t visit_id = 0;
  std::string gas, model, units, flags;
  std::optional<double> flux, r2, rmse, p_value, mdf, g_factor, kappa_max, se, aicc;
  std::optional<double> window_start_s, window_end_s;
  std::int64_t n = 0;
  bool best = false;
};

struct GasSampleRow {
  std::int64_t id = 0;
  std::int64_t visit_id = 0;
  std::string analyzer;
  double t_s = 0.0;  ///< since touch-down [s]
  double wall_utc_s = 0.0;
  std::optional<double> co2_ppm, ch4_ppb, n2o_ppb, h2o_ppm, cell_pressure_pa, cell_temperature_k;
  std::int64_t diag = 0;
};

struct PoseRow {
  std::int64_t id = 0;
  double t_s = 0.0;  ///< loop clock [s]
  double wall_utc_s = 0.0;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;  ///< p_map_base
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  double vx_mps = 0.0, wz_rps = 0.0;
  std::string source;
};

struct EventRow {
  std::int64_t id = 0;  ///< also the event's sequence number for `since`
  double t_s = 0.0;
  double wall_utc_s = 0.0;
  std::string level, kind, message;
};

/// Reads runs, visits, fluxes, gas samples and events back (the writing is
/// the RecordWriter's). Prepared statements; typed rows; every list is
/// keyset-paginated. Throws DbError on a database failure and
/// std::invalid_argument on a limit outside [1, kMaxPage].
class HistoryRepository {
 public:
  explicit HistoryRepository(Database& db) : db_(db) {}

  Page<RunRow> runs(const HistoryQuery& q);
  std::optional<RunRow> run(std::int64_t id);
  /// Every visit the query selects (its limit and cursor apply too).
  Page<VisitRow> visits(const HistoryQuery& q);
  /// All visits the query selects, in id order, without paging (exports).
  std::vector<VisitRow> all_visits(const HistoryQuery& q);
  std::vector<FluxRow> fluxes_of(std::int64_t visit_id);
  Page<FluxRow> fluxes(const HistoryQuery& q);
  Page<GasSampleRow> gas_samples(const HistoryQuery& q);
  /// Poses recorded in the query's time range (site, ring and run do not
  /// apply: the trail is the robot's, not a visit's).
  Page<PoseRow> poses(const HistoryQuery& q);
  /// Events with id > since, oldest first.
  Page<EventRow> events(std::int64_t since, int limit, const HistoryQuery& time = {});

 private:
  Page<VisitRow> visit_page(const HistoryQuery& q, bool paged);
  Database& db_;
};

}  // namespace we::db
