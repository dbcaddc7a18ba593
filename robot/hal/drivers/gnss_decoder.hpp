#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace we::hal::drivers {

// Typed messages of a u-blox ZED-F9P stream (UBX protocol, interface
// description for HPG 1.3x; offsets as in the KumarRobotics ublox_msgs) and
// NMEA 0183. Units as on the wire are converted to SI and degrees here.

/// UBX-NAV-PVT (0x01 0x07).
struct UbxNavPvt {
  std::uint32_t itow_ms = 0;
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  std::int32_t nano = 0;
  bool valid_date = false, valid_time = false;
  int fix_type = 0;  ///< 0 none, 1 DR, 2 2D, 3 3D, 4 GNSS+DR, 5 time only
  bool gnss_fix_ok = false;
  bool diff_soln = false;
  int carr_soln = 0;  ///< 0 none, 1 float, 2 fixed
  bool head_veh_valid = false;
  int num_sv = 0;
  double lat_deg = 0, lon_deg = 0;
  double height_m = 0;  ///< above the ellipsoid
  double hmsl_m = 0;
  double h_acc_m = 0, v_acc_m = 0;
  double vel_n_mps = 0, vel_e_mps = 0, vel_d_mps = 0;
  double ground_speed_mps = 0;
  double head_mot_deg = 0, head_acc_deg = 0, head_veh_deg = 0;
  double pdop = 0;
};

/// UBX-NAV-RELPOSNED version 1 (0x01 0x3C, 64 bytes): the moving-base vector.
struct UbxRelPosNed {
  int version = 0;
  int ref_station_id = 0;
  std::uint32_t itow_ms = 0;
  double rel_n_m = 0, rel_e_m = 0, rel_d_m = 0;  ///< cm + 0.1 mm parts
  double length_m = 0;
  double heading_deg = 0;  ///< NED, clockwise from north
  double acc_n_m = 0, acc_e_m = 0, acc_d_m = 0, acc_length_m = 0;
  double acc_heading_deg = 0;
  std::uint32_t flags = 0;
  bool gnss_fix_ok() const { return flags & 1u; }
  bool diff_soln() const { return flags & 2u; }
  bool rel_pos_valid() const { return flags & 4u; }
  int carr_soln() const { return static_cast<int>((flags >> 3) & 3u); }
  bool is_moving() const { return flags & 32u; }
  bool heading_valid() const { return flags & 256u; }
};

/// UBX-NAV-POSLLH (0x01 0x02).
struct UbxPosLlh {
  std::uint32_t itow_ms = 0;
  double lat_deg = 0, lon_deg = 0, height_m = 0, hmsl_m = 0, h_acc_m = 0, v_acc_m = 0;
};

/// UBX-NAV-HPPOSLLH (0x01 0x14): high-precision position.
struct UbxHpPosLlh {
  int version = 0;
  bool invalid_llh = false;
  std::uint32_t itow_ms = 0;
  double lat_deg = 0, lon_deg = 0, height_m = 0, hmsl_m = 0, h_acc_m = 0, v_acc_m = 0;
};

/// Any other well-formed UBX frame.
struct UbxOther {
  std::uint8_t cls = 0, id = 0;
  std::size_t length = 0;
};

/// NMEA GGA.
struct NmeaGga {
  std::string talker;
  std::string utc;  ///< hhmmss.ss as sent
  std::optional<double> lat_deg, lon_deg;
  int quality = 0;  ///< 0 none, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float, 6 DR
  int num_sv = 0;
  std::optional<double> hdop, alt_msl_m, geoid_sep_m;
};

/// NMEA RMC.
struct NmeaRmc {
  std::string talker, utc, date;
  bool active = false;  ///< status A
  std::optional<double> lat_deg, lon_deg, speed_mps, course_deg;
  std::string mode;
};

/// NMEA GST: pseudorange error statistics.
struct NmeaGst {
  std::string talker, utc;
  std::optional<double> rms_m, sigma_lat_m, sigma_lon_m, sigma_alt_m;
};

/// NMEA HDT or THS: true heading.
struct NmeaHeading {
  std::string talker, sentence;  ///< "HDT" or "THS"
  std::optional<double> heading_deg;
  std::string mode;  ///< THS mode indicator (A autonomous, ... V invalid)
};

/// Any other NMEA sentence with a valid checksum.
struct NmeaOther {
  std::string talker, sentence;
};

using GnssMessage = std::variant<UbxNavPvt, UbxRelPosNed, UbxPosLlh, UbxHpPosLlh, UbxOther, NmeaGga,
                                 NmeaRmc, NmeaGst, NmeaHeading, NmeaOther>;
/// "NAV-PVT", "GGA", "UBX-0x0A-0x04", ...
std::string message_name(const GnssMessage& m);

struct GnssDecoderStats {
  std::map<std::string, std::uint64_t> messages;
  std::uint64_t checksum_failures = 0;
  std::uint64_t bytes_skipped = 0;  ///< not part of any valid frame (comments, garbage)
  std::uint64_t malformed = 0;      ///< valid checksum but a payload of the wrong size or fields
};

/// Streaming decoder for mixed UBX + NMEA byte streams. Feed bytes in any
/// chunks; complete messages come out. Resynchronises after garbage or a bad
/// checksum by searching for the next 0xB5 0x62 or '$'.
class GnssDecoder {
 public:
  std::vector<GnssMessage> feed(const std::uint8_t* data, std::size_t n);
  std::vector<GnssMessage> feed(const std::vector<std::uint8_t>& b) {
    return feed(b.data(), b.size());
  }
  /// Bytes held back waiting for the rest of a frame (a truncated tail when the input ended).
  std::size_t pending() const { return buf_.size(); }
  const GnssDecoderStats& stats() const { return stats_; }

 private:
  std::optional<GnssMessage> decode_ubx(std::uint8_t cls, std::uint8_t id, const std::uint8_t* p,
                                        std::size_t len);
  std::optional<GnssMessage> decode_nmea(const std::string& body);
  std::vector<std::uint8_t> buf_;
  GnssDecoderStats stats_;
};

/// Fletcher-8 checksum of a UBX frame (over class, id, length and payload).
std::pair<std::uint8_t, std::uint8_t> ubx_checksum(const std::uint8_t* data, std::size_t n);
/// UBX payloads from the typed messages (the inverse of the decoder), for the
/// twin's receiver and tests.
std::vector<std::uint8_t> encode_payload(const UbxNavPvt& m);
std::vector<std::uint8_t> encode_payload(const UbxRelPosNed& m);
/// Builds a UBX frame (for the twin's receiver and tests).
std::vector<std::uint8_t> ubx_frame(std::uint8_t cls, std::uint8_t id,
                                    const std::vector<std::uint8_t>& payload);

}  // namespace we::hal::drivers
