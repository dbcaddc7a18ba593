#include "cli/gnss_command.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "robot/hal/drivers/gnss_decoder.hpp"

namespace we::server {

using nlohmann::json;
namespace d = hal::drivers;

namespace {

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// The common record: type, time, position, accuracy, fix, heading, relative vector.
json record(const d::GnssMessage& m) {
  json r{{"type", d::message_name(m)}};
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, d::UbxNavPvt>) {
          char t[40];
          std::snprintf(t, sizeof t, "%04d-%02d-%02dT%02d:%02d:%02dZ", x.year, x.month, x.day,
                        x.hour, x.minute, x.second);
          r.update({{"itow_ms", x.itow_ms},
                    {"time", t},
                    {"lat", x.lat_deg},
                    {"lon", x.lon_deg},
                    {"height_m", x.height_m},
                    {"hmsl_m", x.hmsl_m},
                    {"h_acc_m", x.h_acc_m},
                    {"fix_type", x.fix_type},
                    {"carr_soln", x.carr_soln},
                    {"num_sv", x.num_sv},
                    {"gnss_fix_ok", x.gnss_fix_ok}});
        } else if constexpr (std::is_same_v<T, d::UbxRelPosNed>) {
          r.update({{"itow_ms", x.itow_ms},
                    {"heading_deg", x.heading_deg},
                    {"heading_acc_deg", x.acc_heading_deg},
                    {"rel_n_m", x.rel_n_m},
                    {"rel_e_m", x.rel_e_m},
                    {"rel_d_m", x.rel_d_m},
                    {"length_m", x.length_m},
                    {"carr_soln", x.carr_soln()},
                    {"rel_pos_valid", x.rel_pos_valid()},
                    {"heading_valid", x.heading_valid()},
                    {"flags", x.flags}});
        } else if constexpr (std::is_same_v<T, d::UbxPosLlh> || std::is_same_v<T, d::UbxHpPosLlh>) {
          r.update({{"itow_ms", x.itow_ms},
                    {"lat", x.lat_deg},
                    {"lon", x.lon_deg},
                    {"height_m", x.height_m},
                    {"hmsl_m", x.hmsl_m},
                    {"h_acc_m", x.h_acc_m},
                    {"v_acc_m", x.v_acc_m}});
        } else if constexpr (std::is_same_v<T, d::NmeaGga>) {
          r.update({{"time", x.utc},
                    {"lat", opt(x.lat_deg)},
                    {"lon", opt(x.lon_deg)},
                    {"height_m", opt(x.alt_msl_m)},
                    {"fix_type", x.quality},
                    {"num_sv", x.num_sv},
                    {"hdop", opt(x.hdop)}});
        } else if constexpr (std::is_same_v<T, d::NmeaRmc>) {
          r.update({{"time", x.utc},
                    {"date", x.date},
                    {"lat", opt(x.lat_deg)},
                    {"lon", opt(x.lon_deg)},
                    {"speed_mps", opt(x.speed_mps)},
                    {"course_deg", opt(x.course_deg)},
                    {"active", x.active}});
        } else if constexpr (std::is_same_v<T, d::NmeaGst>) {
          r.update({{"time", x.utc},
                    {"h_acc_m",
                     opt(x.sigma_lat_m && x.sigma_lon_m
                             ? std::optional<double>(std::hypot(*x.sigma_lat_m, *x.sigma_lon_m))
                             : std::nullopt)},
                    {"sigma_lat_m", opt(x.sigma_lat_m)},
                    {"sigma_lon_m", opt(x.sigma_lon_m)},
                    {"sigma_alt_m", opt(x.sigma_alt_m)}});
        } else if constexpr (std::is_same_v<T, d::NmeaHeading>) {
          r.update({{"heading_deg", opt(x.heading_deg)}});
        }
      },
      m);
  return r;
}

const char* kCsvColumns[] = {"type",
                             "itow_ms",
                             "time",
                             "lat",
                             "lon",
                             "height_m",
                             "h_acc_m",
                             "fix_type",
                             "carr_soln",
                             "heading_deg",
                             "heading_acc_deg",
                             "rel_n_m",
                             "rel_e_m",
                             "rel_d_m"};

}  // namespace

int run_gnss_decode(const std::string& file, const std::string& format) {
  if (format != "jsonl" && format != "csv") {
    std::cerr << "wetexplorer gnss decode: --format must be jsonl or csv (got '" << format
              << "')\n";
    return 2;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::cerr << "wetexplorer gnss decode: " << file << ": cannot open the file\n";
    return 1;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  d::GnssDecoder decoder;
  const auto messages = decoder.feed(bytes);
  if (format == "csv") {
    for (std::size_t i = 0; i < std::size(kCsvColumns); ++i)
      std::cout << (i ? "," : "") << kCsvColumns[i];
    std::cout << "\n";
  }
  for (const auto& m : messages) {
    const auto r = record(m);
    if (format == "jsonl") {
      std::cout << r.dump() << "\n";
    } else {
      for (std::size_t i = 0; i < std::size(kCsvColumns); ++i) {
        const auto it = r.find(kCsvColumns[i]);
        std::cout << (i ? "," : "");
        if (it != r.end() && !it->is_null())
          std::cout << (it->is_string() ? it->get<std::string>() : it->dump());
      }
      std::cout << "\n";
    }
  }
  const auto& s = decoder.stats();
  json summary{{"summary",
                {{"file", file},
                 {"messages", s.messages},
                 {"checksum_failures", s.checksum_failures},
                 {"bytes_skipped", s.bytes_skipped},
                 {"malformed", s.malformed},
                 {"truncated_bytes", decoder.pending()}}}};
  if (format == "jsonl") {
    std::cout << summary.dump() << std::endl;
  } else {
    std::cout << "# " << summary.dump() << std::endl;
  }
  if (decoder.pending() > 0)
    std::cerr << "wetexplorer gnss decode: " << file << ": ends inside a frame ("
              << decoder.pending() << " bytes)\n";
  if (messages.empty()) {
    std::cerr << "wetexplorer gnss decode: " << file << ": no UBX or NMEA message found\n";
    return 3;
  }
  return 0;
}

}  // namespace we::server
