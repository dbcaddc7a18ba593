#include "cli/flux_command.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/licor_json.hpp"
#include "robot/gas/closure_csv.hpp"
#include "robot/gas/flux.hpp"
#include "robot/gas/licor_file.hpp"

namespace we::server {

using nlohmann::json;

namespace {

struct Job {
  gas::Closure closure;
  gas::FluxParams params;
  std::optional<LicorFooterFlux> licor;
  std::vector<std::string> notes;
};

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::vector<std::string> split(const std::string& line, char sep) {
  return gas::split_fields(line, sep);
}

double to_number(const std::string& text, const std::string& where) {
  return gas::parse_number(text, where);
}

gas::Chamber chamber_from_flags(const FluxCli& cli, std::vector<std::string>& notes,
                                const std::string& file) {
  if (!cli.area_cm2 || !cli.volume_l) {
    throw gas::ImportError(
        file + ": the chamber is unknown: give --area-cm2 and --volume-l (or an --aux file)");
  }
  gas::Chamber c;
  c.area_m2 = *cli.area_cm2 * 1e-4;
  c.volume_m3 = *cli.volume_l * 1e-3;
  if (cli.pressure_kpa) {
    c.pressure_pa = *cli.pressure_kpa * 1e3;
  } else {
    notes.push_back("chamber pressure not given: 101.325 kPa assumed");
  }
  if (cli.temperature_c) {
    c.temperature_k = *cli.temperature_c + 273.15;
  } else {
    c.temperature_k = 288.15;
    notes.push_back("chamber temperature not given: 15 C assumed");
  }
  return c;
}

}  // namespace

std::vector<AuxRow> read_aux(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw gas::ImportError(file + ": cannot open the file");
  std::string line;
  if (!std::getline(in, line)) throw gas::ImportError(file + ":1: empty file");
  const char sep = line.find('\t') != std::string::npos ? '\t' : ',';
  const auto header = split(line, sep);
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      std::string h = header[i];
      while (!h.empty() && h.back() == '\r') h.pop_back();
      if (h == name) return static_cast<int>(i);
    }
    throw gas::ImportError(file + ":1: missing column '" + name +
                           "' (need UniqueID, start.time, Area, Vtot, Tcham, Pcham)");
  };
  const int c_id = col("UniqueID"), c_start = col("start.time"), c_area = col("Area"),
            c_vtot = col("Vtot"), c_t = col("Tcham"), c_p = col("Pcham");
  std::vector<AuxRow> rows;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty() || line == "\r") continue;
    const auto f = split(line, sep);
    const std::string where = file + ":" + std::to_string(line_no);
    if (f.size() < header.size())
      throw gas::ImportError(where + ": expected " + std::to_string(header.size()) + " fields");
    AuxRow r;
    r.id = f[static_cast<std::size_t>(c_id)];
    const auto start = gas::parse_iso8601_utc(f[static_cast<std::size_t>(c_start)]);
    if (!start)
      throw gas::ImportError(where + ": field start.time: expected 'YYYY-MM-DD hh:mm:ss' (got '" +
                             f[static_cast<std::size_t>(c_start)] + "')");
    r.start_unix_s = *start;
    r.chamber.area_m2 =
        to_number(f[static_cast<std::size_t>(c_area)], where + ": field Area") * 1e-4;
    r.chamber.volume_m3 =
        to_number(f[static_cast<std::size_t>(c_vtot)], where + ": field Vtot") * 1e-3;
    r.chamber.temperature_k =
        to_number(f[static_cast<std::size_t>(c_t)], where + ": field Tcham") + 273.15;
    r.chamber.pressure_pa =
        to_number(f[static_cast<std::size_t>(c_p)], where + ": field Pcham") * 1e3;
    rows.push_back(r);
  }
  return rows;
}

namespace {

gas::FluxParams params_from(const FluxCli& cli) {
  gas::FluxParams p;
  if (cli.dead_band_s) p.dead_band_s = *cli.dead_band_s;
  if (cli.crop_end_s) p.crop_end_s = *cli.crop_end_s;
  p.cap_kappa = !cli.no_kappa_cap;
  p.steps.remove_rises = !cli.keep_steps;
  p.dry_correction = cli.wet;
  p.hm_method = gas::hm_method_from_string(cli.hm).value_or(gas::HmMethod::kGoflux);
  return p;
}

// The choices given as words, checked before any file is read.
void check_choices(const FluxCli& cli) {
  if (!gas::hm_method_from_string(cli.hm))
    throw gas::ImportError("--hm: expected goflux or licor (got '" + cli.hm + "')");
  if (cli.clock != "whole-second" && cli.clock != "exact")
    throw gas::ImportError("--clock: expected whole-second or exact (got '" + cli.clock + "')");
  if (cli.volume != "total" && cli.volume != "goflux")
    throw gas::ImportError("--volume: expected total or goflux (got '" + cli.volume + "')");
}

void add_data_file(const FluxCli& cli, const std::string& file, std::vector<Job>& jobs) {
  const auto series = gas::read_licor_data(file);
  std::vector<AuxRow> closures;
  std::vector<std::string> notes;  // defaults assumed for a chamber given by flags
  if (!cli.aux.empty()) {
    closures = read_aux(cli.aux);
  } else if (!cli.start_iso.empty()) {
    const auto start = gas::parse_iso8601_utc(cli.start_iso);
    if (!start)
      throw gas::ImportError(
          "--start: expected an ISO-8601 time such as 2022-12-05T08:39:31Z (got '" + cli.start_iso +
          "')");
    closures.push_back({std::filesystem::path(file).stem().string(), *start,
                        chamber_from_flags(cli, notes, file)});
  } else {
    throw gas::ImportError(file +
                           ": say where the closure is: --start ISO --duration S, or --aux FILE");
  }
  if (!(cli.duration_s > 0.0))
    throw gas::ImportError("--duration: the closure length in seconds is needed for .data files");
  const auto clock =
      cli.clock == "exact" ? gas::SampleClock::kExact : gas::SampleClock::kWholeSecond;
  for (const auto& c : closures) {
    for (const auto g : series.gases()) {
      Job job;
      job.closure = gas::closure_from_series(series, g, c.start_unix_s, cli.duration_s, c.chamber,
                                             c.id, clock);
      if (job.closure.t_s.empty()) continue;  // this aux row is not in this file
      job.params = params_from(cli);
      job.notes = notes;
      jobs.push_back(std::move(job));
    }
  }
  if (jobs.empty()) throw gas::ImportError(file + ": no samples inside the given closure times");
}

void add_json_file(const FluxCli& cli, const std::string& file, std::vector<Job>& jobs) {
  const auto volume =
      cli.volume == "goflux" ? SmartChamberVolume::kGoflux : SmartChamberVolume::kTotalVolume;
  for (const auto& rep : read_smart_chamber_json(file, volume)) {
    for (const auto& c : rep.closures) {
      Job job;
      job.closure = c;
      job.params = params_from(cli);
      if (!cli.dead_band_s) job.params.dead_band_s = rep.dead_band_s;
      for (const auto& f : rep.footer) {
        if (f.gas == gas::to_string(c.gas)) job.licor = f;
      }
      jobs.push_back(std::move(job));
    }
  }
}

void add_csv_file(const FluxCli& cli, const std::string& file, std::vector<Job>& jobs) {
  const auto g = gas::gas_from_string(cli.gas);
  if (!g)
    throw gas::ImportError(file + ": CSV input needs --gas co2|ch4|n2o (got '" + cli.gas + "')");
  double scale = 1.0;
  if (cli.units == "ppm") {
    scale = gas::concentration_units(*g) == "ppm" ? 1.0 : 1000.0;
  } else if (cli.units == "ppb") {
    scale = gas::concentration_units(*g) == "ppb" ? 1.0 : 0.001;
  } else {
    throw gas::ImportError(file + ": CSV input needs --units ppm|ppb (got '" + cli.units + "')");
  }
  std::ifstream in(file);
  if (!in) throw gas::ImportError(file + ": cannot open the file");
  Job job;
  job.closure = gas::read_closure_csv(in, file, *g, scale);
  job.closure.id = std::filesystem::path(file).stem().string();
  job.closure.chamber = chamber_from_flags(cli, job.notes, file);
  job.params = params_from(cli);
  jobs.push_back(std::move(job));
}

json hm_json(const gas::ExponentialFit& hm) {
  return {{"method", gas::to_string(hm.method)},
          {"ok", hm.ok},
          {"dcdt0_per_s", num(hm.dcdt0_per_s)},
          {"kappa_per_s", num(hm.kappa_per_s)},
          {"c0", num(hm.c0)},
          {"cs", num(hm.cs)},
          {"t0_s", num(hm.t0_s)},
          {"c0_samples", hm.c0_samples},
          {"r2", num(hm.r2)},
          {"r2_adj", num(hm.r2_adj)},
          {"rmse", num(hm.rmse)},
          {"mae", num(hm.mae)},
          {"se", num(hm.se)},
          {"aicc", num(hm.aicc)},
          {"rss", num(hm.rss)},
          {"flux", num(hm.flux)}};
}

json to_json(const Job& job, const gas::FluxResult& r) {
  json j{{"id", r.id},
         {"gas", gas::to_string(r.gas)},
         {"n", r.n},
         {"window_s", {r.window_start_s, r.window_end_s}},
         {"flux_term_mol_m2", r.flux_term},
         {"temperature_k", r.temperature_k},
         {"step_flux", num(r.step_flux)},
         {"lm",
          {{"dcdt_per_s", num(r.lm.dcdt_per_s)},
           {"intercept", num(r.lm.intercept)},
           {"r2", num(r.lm.r2)},
           {"r2_adj", num(r.lm.r2_adj)},
           {"mae", num(r.lm.mae)},
           {"rmse", num(r.lm.rmse)},
           {"se", num(r.lm.se)},
           {"p", num(r.lm.p_value)},
           {"aicc", num(r.lm.aicc)},
           {"rss", num(r.lm.rss)},
           {"flux", num(r.lm.flux)}}},
         {"hm", hm_json(r.hm)},
         {"hm_goflux", hm_json(r.hm_goflux)},
         {"hm_licor", hm_json(r.hm_licor)},
         {"flux_units", gas::flux_units(r.gas)},
         {"mdf", num(r.mdf)},
         {"g_factor", num(r.g_factor)},
         {"kappa_max", num(r.kappa_max)},
         {"best", r.best},
         {"best_flux", num(r.best_flux)},
         {"flags", r.flags},
         {"goflux",
          {{"hm_score", r.goflux.hm_score},
           {"lm_score", r.goflux.lm_score},
           {"hm_diagnose", r.goflux.hm_diagnose},
           {"lm_diagnose", r.goflux.lm_diagnose},
           {"quality_check", r.goflux.quality_check},
           {"mdf_lim", num(r.goflux.mdf_lim)}}}};
  if (!job.notes.empty()) j["notes"] = job.notes;
  if (job.licor) {
    j["licor"] = {{"F_o", job.licor->f_o},
                  {"C_o", job.licor->c_o},
                  {"C_x", job.licor->c_x},
                  {"a", job.licor->a},
                  {"t_o", job.licor->t_o},
                  {"hm_licor_vs_footer", num(r.hm_licor.flux / job.licor->f_o - 1.0)}};
  }
  j["steps"] = json::array();
  for (const auto& st : r.steps)
    j["steps"].push_back({{"t_s", st.t_s},
                          {"size", st.size},
                          {"z", st.z},
                          {"from_s", st.from_s},
                          {"to_s", st.to_s},
                          {"removed", st.removed}});
  return j;
}

}  // namespace

int run_flux(const FluxCli& cli) {
  std::vector<Job> jobs;
  try {
    if (cli.files.empty()) throw gas::ImportError("give at least one FILE (.data, .json or .csv)");
    check_choices(cli);
    for (const auto& file : cli.files) {
      const auto ext = std::filesystem::path(file).extension().string();
      if (ext == ".json") {
        add_json_file(cli, file, jobs);
      } else if (ext == ".csv") {
        add_csv_file(cli, file, jobs);
      } else {
        add_data_file(cli, file, jobs);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer flux: " << e.what() << "\n";
    return 2;
  }
  json out{{"closures", json::array()}};
  std::vector<std::pair<const Job*, gas::FluxResult>> results;
  for (const auto& job : jobs) {
    try {
      results.emplace_back(&job, gas::compute_flux(job.closure, job.params));
    } catch (const std::invalid_argument& e) {
      std::cerr << "wetexplorer flux: " << e.what() << "\n";
      return 2;
    }
  }
  if (cli.json) {
    for (const auto& [job, r] : results) out["closures"].push_back(to_json(*job, r));
    std::cout << out.dump(2) << std::endl;
  } else if (cli.csv) {
    std::cout << "id,gas,n,lm_flux,lm_r2,lm_r2_adj,lm_p,hm_method,hm_flux,hm_kappa_per_s,hm_r2,"
                 "hm_r2_adj,hm_goflux_flux,hm_licor_flux,flux_units,mdf,g_factor,kappa_max,best,"
                 "best_flux,quality_check,flags\n";
    for (const auto& [job, r] : results) {
      std::string flags;
      for (const auto& f : r.flags) flags += (flags.empty() ? "" : "; ") + f;
      std::printf(
          "%s,%s,%d,%.6g,%.4f,%.4f,%.4g,%s,%.6g,%.6g,%.4f,%.4f,%.6g,%.6g,%s,%.6g,%.4g,%.6g,%s,%.6g,"
          "\"%s\",\"%s\"\n",
          r.id.c_str(), std::string(gas::to_string(r.gas)).c_str(), r.n, r.lm.flux, r.lm.r2,
          r.lm.r2_adj, r.lm.p_value, std::string(gas::to_string(r.hm.method)).c_str(), r.hm.flux,
          r.hm.kappa_per_s, r.hm.r2, r.hm.r2_adj, r.hm_goflux.flux, r.hm_licor.flux,
          std::string(gas::flux_units(r.gas)).c_str(), r.mdf, r.g_factor, r.kappa_max,
          r.best.c_str(), r.best_flux, r.goflux.quality_check.c_str(), flags.c_str());
    }
  } else {
    for (const auto& [job, r] : results) {
      std::printf(
          "%s %s (n %d, window %.0f-%.0f s): LM %.6g, HM %.6g (%s; goflux %.6g, licor %.6g) %s, "
          "best %s; MDF %.3g, g %.3g, kappa %.4g/%.4g 1/s\n",
          r.id.c_str(), std::string(gas::to_string(r.gas)).c_str(), r.n, r.window_start_s,
          r.window_end_s, r.lm.flux, r.hm.flux, std::string(gas::to_string(r.hm.method)).c_str(),
          r.hm_goflux.flux, r.hm_licor.flux, std::string(gas::flux_units(r.gas)).c_str(),
          r.best.c_str(), r.mdf, r.g_factor, r.hm.kappa_per_s, r.kappa_max);
      for (const auto& f : r.flags) std::printf("    flag: %s\n", f.c_str());
      if (job->licor) {
        std::printf("    LI-COR footer F_o %.6g (HM, licor, differs by %+.2f %%)\n",
                    job->licor->f_o, 100.0 * (r.hm_licor.flux / job->licor->f_o - 1.0));
      }
    }
  }
  return 0;
}

}  // namespace we::server
