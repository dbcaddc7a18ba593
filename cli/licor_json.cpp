#include "cli/licor_json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "robot/gas/licor_file.hpp"

namespace we::server {

using nlohmann::json;

namespace {

double number_at(const json& obj, const std::string& key, const std::string& path,
                 const std::string& file) {
  if (!obj.is_object() || !obj.contains(key) || !obj[key].is_number()) {
    throw gas::ImportError(file + ": " + path + "." + key + ": expected a number");
  }
  return obj[key].get<double>();
}

}  // namespace

std::vector<SmartChamberRep> read_smart_chamber_json(const std::filesystem::path& path,
                                                     SmartChamberVolume volume) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw gas::ImportError(file + ": cannot open the file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw gas::ImportError(file + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("datasets") || !doc["datasets"].is_array()) {
    throw gas::ImportError(file + ": expected a Smart Chamber file with a 'datasets' list");
  }
  std::vector<SmartChamberRep> out;
  for (std::size_t d = 0; d < doc["datasets"].size(); ++d) {
    const auto& ds = doc["datasets"][d];
    if (!ds.is_object())
      throw gas::ImportError(file + ": datasets[" + std::to_string(d) + "]: expected an object");
    for (const auto& [collar, body] : ds.items()) {
      const std::string base = "datasets[" + std::to_string(d) + "]." + collar;
      if (!body.is_object() || !body.contains("reps") || !body["reps"].is_object()) {
        throw gas::ImportError(file + ": " + base + ".reps: expected an object");
      }
      for (const auto& [rep_name, rep] : body["reps"].items()) {
        const std::string rp = base + ".reps." + rep_name;
        if (!rep.contains("header") || !rep.contains("data") || !rep["data"].is_object()) {
          throw gas::ImportError(file + ": " + rp + ": needs 'header' and 'data'");
        }
        const auto& header = rep["header"];
        const auto& data = rep["data"];
        SmartChamberRep r;
        r.id = collar + "/" + rep_name;
        r.dead_band_s = number_at(header, "DeadBand", rp + ".header", file);
        r.start_unix_s = header.contains("gps_time") && header["gps_time"].is_number()
                             ? header["gps_time"].get<double>()
                             : 0.0;
        gas::Chamber chamber;
        chamber.area_m2 = number_at(header, "Area", rp + ".header", file) * 1e-4;  // cm2
        if (volume == SmartChamberVolume::kTotalVolume) {
          chamber.volume_m3 = number_at(header, "TotalVolume", rp + ".header", file) * 1e-6;  // cm3
        } else {
          constexpr double kSmartChamberVolumeCm3 = 4244.1;  // goFlux's default for ChamVolume 0
          const double cham = number_at(header, "ChamVolume", rp + ".header", file);
          const double offset_cm = number_at(header, "Offset", rp + ".header", file);
          chamber.volume_m3 =
              ((cham > 0.0 ? cham : kSmartChamberVolumeCm3) + chamber.area_m2 * 1e4 * offset_cm) *
              1e-6;
        }
        const auto& footer = rep.contains("footer") ? rep["footer"] : json::object();
        // Chamber P and T: LI-COR's footer values (at closure), else the first sample.
        auto first = [&](const char* key) {
          if (!data.contains(key) || !data[key].is_array() || data[key].empty() ||
              !data[key][0].is_number()) {
            throw gas::ImportError(file + ": " + rp + ".data." + key +
                                   ": expected a list of numbers");
          }
          return data[key][0].get<double>();
        };
        const double p_kpa = footer.contains("P_o") ? number_at(footer, "P_o", rp + ".footer", file)
                                                    : first("chamber_p");
        const double t_c = footer.contains("T_o") ? number_at(footer, "T_o", rp + ".footer", file)
                                                  : first("chamber_t");
        chamber.pressure_pa = p_kpa * 1e3;
        chamber.temperature_k = t_c + 273.15;
        auto series = [&](const char* key) {
          std::vector<double> v;
          if (!data.contains(key)) return v;
          if (!data[key].is_array())
            throw gas::ImportError(file + ": " + rp + ".data." + key + ": expected a list");
          for (std::size_t i = 0; i < data[key].size(); ++i) {
            const auto& x = data[key][i];
            if (!x.is_number()) {
              throw gas::ImportError(file + ": " + rp + ".data." + key + "[" + std::to_string(i) +
                                     "]: expected a number");
            }
            v.push_back(x.get<double>());
          }
          return v;
        };
        const auto t = series("timestamp");
        const auto h2o_mmol = series("h2o");  // mmol/mol
        if (t.empty())
          throw gas::ImportError(file + ": " + rp + ".data.timestamp: missing or empty");
        for (const auto& [key, gas] :
             {std::pair{"co2", gas::Gas::kCo2}, {"ch4", gas::Gas::kCh4}, {"n2o", gas::Gas::kN2o}}) {
          auto conc = series(key);
          if (conc.empty()) continue;
          if (conc.size() != t.size()) {
            throw gas::ImportError(file + ": " + rp + ".data." + key + ": " +
                                   std::to_string(conc.size()) + " values for " +
                                   std::to_string(t.size()) + " timestamps");
          }
          gas::Closure c;
          c.id = r.id;
          c.gas = gas;
          c.t_s = t;
          c.conc = std::move(conc);
          if (h2o_mmol.size() == t.size()) {
            for (double w : h2o_mmol) c.h2o_ppm.push_back(w * 1e3);
          }
          c.chamber = chamber;
          r.closures.push_back(std::move(c));
        }
        if (footer.contains("fluxes") && footer["fluxes"].is_array()) {
          for (const auto& f : footer["fluxes"]) {
            LicorFooterFlux lf;
            lf.gas = f.value("name", "");
            lf.f_o = f.value("F_o", 0.0);
            lf.c_o = f.value("C_o", 0.0);
            lf.c_x = f.value("C_x", 0.0);
            lf.a = f.value("a", 0.0);
            lf.t_o = f.value("t_o", 0.0);
            lf.r2 = f.value("r2", 0.0);
            lf.slope = f.value("slope", 0.0);
            lf.n = f.value("n", 0);
            r.footer.push_back(lf);
          }
        }
        out.push_back(std::move(r));
      }
    }
  }
  if (out.empty()) throw gas::ImportError(file + ": no measurements in 'datasets'");
  return out;
}

}  // namespace we::server
