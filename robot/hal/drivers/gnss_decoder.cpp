#include "robot/hal/drivers/gnss_decoder.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace we::hal::drivers {

namespace {

constexpr std::size_t kMaxNmea = 120;  // 82 by the standard; high-precision u-blox output is longer
// The bound of a UBX payload whose class and id are not listed below. The
// longest frame in the shared ZED-F9P captures (u-center's configuration
// session) is 2244 bytes, of class 0x27 (SEC); CFG-VALGET replies there
// reach 676.
constexpr std::size_t kMaxOtherUbxPayload = 2560;

// The payload lengths a UBX header may announce (u-blox F9 HPG 1.3x
// interface description): the exact size of the messages decoded here,
// count x block for the F9P's messages with repeated blocks (counts are one
// byte), and kMaxOtherUbxPayload for the rest. A header outside them is a
// false sync (a 0xB5 0x62 in noise or in another frame's payload) and is
// skipped at once instead of waiting for up to 64 kB that never form a frame.
// A header and up to 255 repeated blocks: the length is exactly that, so a
// false sync's random length is refused most of the time at the header.
bool blocks(std::size_t len, std::size_t header, std::size_t block) {
  return len >= header && len <= header + block * 255 && (len - header) % block == 0;
}

bool plausible_ubx_length(std::uint8_t cls, std::uint8_t id, std::size_t len) {
  if (cls == 0x01) {
    switch (id) {
      case 0x07:
        return len == 92;  // NAV-PVT
      case 0x3C:
        return len == 64;  // NAV-RELPOSNED v1
      case 0x02:
        return len == 28;  // NAV-POSLLH
      case 0x14:
        return len == 36;  // NAV-HPPOSLLH
      case 0x35:
        return blocks(len, 8, 12);  // NAV-SAT
      case 0x43:
        return blocks(len, 8, 16);  // NAV-SIG
      default:
        break;
    }
  }
  if (cls == 0x02 && id == 0x15) return blocks(len, 16, 32);  // RXM-RAWX
  if (cls == 0x02 && id == 0x13) return blocks(len, 8, 4);    // RXM-SFRBX
  return len <= kMaxOtherUbxPayload;
}

std::uint32_t u4(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
std::int32_t i4(const std::uint8_t* p) { return static_cast<std::int32_t>(u4(p)); }
std::uint16_t u2(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | p[1] << 8); }
std::int8_t i1(const std::uint8_t* p) { return static_cast<std::int8_t>(p[0]); }

// A finite number, or nothing (from_chars also reads "nan" and "inf").
std::optional<double> to_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// A whole number within [lo, hi], checked before the cast.
std::optional<int> to_int(const std::string& s, int lo, int hi) {
  const auto v = to_double(s);
  if (!v || *v < lo || *v > hi || *v != std::floor(*v)) return std::nullopt;
  return static_cast<int>(*v);
}

// ddmm.mmmm (or dddmm.mmmm) and a hemisphere letter -> signed degrees.
std::optional<double> nmea_angle(const std::string& v, const std::string& hemi) {
  const auto x = to_double(v);
  if (!x || hemi.empty() || *x < 0.0 || *x >= 18100.0) return std::nullopt;
  const double deg = std::floor(*x / 100.0);
  const double out = deg + (*x - deg * 100.0) / 60.0;
  return (hemi == "S" || hemi == "W") ? -out : out;
}

std::vector<std::string> fields_of(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

std::pair<std::uint8_t, std::uint8_t> ubx_checksum(const std::uint8_t* data, std::size_t n) {
  std::uint8_t a = 0, b = 0;
  for (std::size_t i = 0; i < n; ++i) {
    a = static_cast<std::uint8_t>(a + data[i]);
    b = static_cast<std::uint8_t>(b + a);
  }
  return {a, b};
}

std::vector<std::uint8_t> ubx_frame(std::uint8_t cls, std::uint8_t id,
                                    const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> out;
  out.reserve(payload.size() + 8);
  for (std::uint8_t b : {std::uint8_t{0xB5}, std::uint8_t{0x62}, cls, id,
                         static_cast<std::uint8_t>(payload.size() & 0xFF),
                         static_cast<std::uint8_t>(payload.size() >> 8)}) {
    out.push_back(b);
  }
  for (std::uint8_t b : payload) out.push_back(b);
  const auto [a, b] = ubx_checksum(out.data() + 2, out.size() - 2);
  out.push_back(a);
  out.push_back(b);
  return out;
}

namespace {
void put(std::vector<std::uint8_t>& p, std::size_t off, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i)
    p[off + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t as_u(double v) {
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(std::llround(v)));
}
}  // namespace

std::vector<std::uint8_t> encode_payload(const UbxNavPvt& m) {
  std::vector<std::uint8_t> p(92, 0);
  put(p, 0, m.itow_ms, 4);
  put(p, 4, static_cast<std::uint32_t>(m.year), 2);
  p[6] = static_cast<std::uint8_t>(m.month);
  p[7] = static_cast<std::uint8_t>(m.day);
  p[8] = static_cast<std::uint8_t>(m.hour);
  p[9] = static_cast<std::uint8_t>(m.minute);
  p[10] = static_cast<std::uint8_t>(m.second);
  p[11] = static_cast<std::uint8_t>((m.valid_date ? 1 : 0) | (m.valid_time ? 2 : 0));
  put(p, 16, static_cast<std::uint32_t>(m.nano), 4);
  p[20] = static_cast<std::uint8_t>(m.fix_type);
  p[21] = static_cast<std::uint8_t>((m.gnss_fix_ok ? 1 : 0) | (m.diff_soln ? 2 : 0) |
                                    (m.head_veh_valid ? 32 : 0) | (m.carr_soln & 3) << 6);
  p[23] = static_cast<std::uint8_t>(m.num_sv);
  put(p, 24, as_u(m.lon_deg * 1e7), 4);
  put(p, 28, as_u(m.lat_deg * 1e7), 4);
  put(p, 32, as_u(m.height_m * 1e3), 4);
  put(p, 36, as_u(m.hmsl_m * 1e3), 4);
  put(p, 40, as_u(m.h_acc_m * 1e3), 4);
  put(p, 44, as_u(m.v_acc_m * 1e3), 4);
  put(p, 48, as_u(m.vel_n_mps * 1e3), 4);
  put(p, 52, as_u(m.vel_e_mps * 1e3), 4);
  put(p, 56, as_u(m.vel_d_mps * 1e3), 4);
  put(p, 60, as_u(m.ground_speed_mps * 1e3), 4);
  put(p, 64, as_u(m.head_mot_deg * 1e5), 4);
  put(p, 72, as_u(m.head_acc_deg * 1e5), 4);
  put(p, 76, as_u(m.pdop * 100.0), 2);
  put(p, 84, as_u(m.head_veh_deg * 1e5), 4);
  return p;
}

std::vector<std::uint8_t> encode_payload(const UbxRelPosNed& m) {
  std::vector<std::uint8_t> p(64, 0);
  p[0] = 1;
  put(p, 2, static_cast<std::uint32_t>(m.ref_station_id), 2);
  put(p, 4, m.itow_ms, 4);
  // Whole centimetres plus a 0.1 mm remainder, as the receiver sends them.
  auto split = [&](double v_m, std::size_t off_cm, std::size_t off_hp) {
    const auto cm = static_cast<std::int32_t>(std::trunc(v_m * 100.0));
    const auto hp = static_cast<std::int32_t>(std::lround((v_m * 100.0 - cm) * 100.0));
    put(p, off_cm, static_cast<std::uint32_t>(cm), 4);
    p[off_hp] = static_cast<std::uint8_t>(static_cast<std::int8_t>(std::clamp(hp, -99, 99)));
  };
  split(m.rel_n_m, 8, 32);
  split(m.rel_e_m, 12, 33);
  split(m.rel_d_m, 16, 34);
  split(m.length_m, 20, 35);
  put(p, 24, as_u(m.heading_deg * 1e5), 4);
  put(p, 36, as_u(m.acc_n_m * 1e4), 4);
  put(p, 40, as_u(m.acc_e_m * 1e4), 4);
  put(p, 44, as_u(m.acc_d_m * 1e4), 4);
  put(p, 48, as_u(m.acc_length_m * 1e4), 4);
  put(p, 52, as_u(m.acc_heading_deg * 1e5), 4);
  put(p, 60, m.flags, 4);
  return p;
}

std::string message_name(const GnssMessage& m) {
  struct V {
    std::string operator()(const UbxNavPvt&) const { return "NAV-PVT"; }
    std::string operator()(const UbxRelPosNed&) const { return "NAV-RELPOSNED"; }
    std::string operator()(const UbxPosLlh&) const { return "NAV-POSLLH"; }
    std::string operator()(const UbxHpPosLlh&) const { return "NAV-HPPOSLLH"; }
    std::string operator()(const UbxOther& o) const {
      char buf[32];
      std::snprintf(buf, sizeof buf, "UBX-0x%02X-0x%02X", o.cls, o.id);
      return buf;
    }
    std::string operator()(const NmeaGga&) const { return "GGA"; }
    std::string operator()(const NmeaRmc&) const { return "RMC"; }
    std::string operator()(const NmeaGst&) const { return "GST"; }
    std::string operator()(const NmeaHeading& h) const { return h.sentence; }
    std::string operator()(const NmeaOther& o) const { return o.sentence; }
  };
  return std::visit(V{}, m);
}

std::optional<GnssMessage> GnssDecoder::decode_ubx(std::uint8_t cls, std::uint8_t id,
                                                   const std::uint8_t* p, std::size_t len) {
  if (cls == 0x01 && id == 0x07) {
    if (len != 92) return std::nullopt;
    UbxNavPvt m;
    m.itow_ms = u4(p);
    m.year = u2(p + 4);
    m.month = p[6];
    m.day = p[7];
    m.hour = p[8];
    m.minute = p[9];
    m.second = p[10];
    m.valid_date = p[11] & 1;
    m.valid_time = p[11] & 2;
    m.nano = i4(p + 16);
    m.fix_type = p[20];
    m.gnss_fix_ok = p[21] & 1;
    m.diff_soln = p[21] & 2;
    m.head_veh_valid = p[21] & 32;
    m.carr_soln = (p[21] >> 6) & 3;
    m.num_sv = p[23];
    m.lon_deg = i4(p + 24) * 1e-7;
    m.lat_deg = i4(p + 28) * 1e-7;
    m.height_m = i4(p + 32) * 1e-3;
    m.hmsl_m = i4(p + 36) * 1e-3;
    m.h_acc_m = u4(p + 40) * 1e-3;
    m.v_acc_m = u4(p + 44) * 1e-3;
    m.vel_n_mps = i4(p + 48) * 1e-3;
    m.vel_e_mps = i4(p + 52) * 1e-3;
    m.vel_d_mps = i4(p + 56) * 1e-3;
    m.ground_speed_mps = i4(p + 60) * 1e-3;
    m.head_mot_deg = i4(p + 64) * 1e-5;
    m.head_acc_deg = u4(p + 72) * 1e-5;
    m.pdop = u2(p + 76) * 0.01;
    m.head_veh_deg = i4(p + 84) * 1e-5;
    return m;
  }
  if (cls == 0x01 && id == 0x3C) {
    if (len != 64 || p[0] != 1) return std::nullopt;  // the F9P's version 1
    UbxRelPosNed m;
    m.version = p[0];
    m.ref_station_id = u2(p + 2);
    m.itow_ms = u4(p + 4);
    m.rel_n_m = i4(p + 8) * 1e-2 + i1(p + 32) * 1e-4;
    m.rel_e_m = i4(p + 12) * 1e-2 + i1(p + 33) * 1e-4;
    m.rel_d_m = i4(p + 16) * 1e-2 + i1(p + 34) * 1e-4;
    m.length_m = i4(p + 20) * 1e-2 + i1(p + 35) * 1e-4;
    m.heading_deg = i4(p + 24) * 1e-5;
    m.acc_n_m = u4(p + 36) * 1e-4;
    m.acc_e_m = u4(p + 40) * 1e-4;
    m.acc_d_m = u4(p + 44) * 1e-4;
    m.acc_length_m = u4(p + 48) * 1e-4;
    m.acc_heading_deg = u4(p + 52) * 1e-5;
    m.flags = u4(p + 60);
    return m;
  }
  if (cls == 0x01 && id == 0x02) {
    if (len != 28) return std::nullopt;
    UbxPosLlh m;
    m.itow_ms = u4(p);
    m.lon_deg = i4(p + 4) * 1e-7;
    m.lat_deg = i4(p + 8) * 1e-7;
    m.height_m = i4(p + 12) * 1e-3;
    m.hmsl_m = i4(p + 16) * 1e-3;
    m.h_acc_m = u4(p + 20) * 1e-3;
    m.v_acc_m = u4(p + 24) * 1e-3;
    return m;
  }
  if (cls == 0x01 && id == 0x14) {
    if (len != 36) return std::nullopt;
    UbxHpPosLlh m;
    m.version = p[0];
    m.invalid_llh = p[3] & 1;
    m.itow_ms = u4(p + 4);
    m.lon_deg = i4(p + 8) * 1e-7 + i1(p + 24) * 1e-9;
    m.lat_deg = i4(p + 12) * 1e-7 + i1(p + 25) * 1e-9;
    m.height_m = i4(p + 16) * 1e-3 + i1(p + 26) * 1e-4;
    m.hmsl_m = i4(p + 20) * 1e-3 + i1(p + 27) * 1e-4;
    m.h_acc_m = u4(p + 28) * 1e-4;
    m.v_acc_m = u4(p + 32) * 1e-4;
    return m;
  }
  return UbxOther{cls, id, len};
}

std::optional<GnssMessage> GnssDecoder::decode_nmea(const std::string& body) {
  const auto f = fields_of(body);
  if (f.empty() || f[0].size() < 3) return std::nullopt;
  const std::string& addr = f[0];
  const std::string sentence = addr.substr(addr.size() - 3);
  const std::string talker = addr.substr(0, addr.size() - 3);
  auto at = [&](std::size_t i) -> std::string { return i < f.size() ? f[i] : std::string(); };
  if (sentence == "GGA") {
    if (f.size() < 15) return std::nullopt;
    NmeaGga m;
    m.talker = talker;
    m.utc = at(1);
    m.lat_deg = nmea_angle(at(2), at(3));
    m.lon_deg = nmea_angle(at(4), at(5));
    // Fix quality 0-8 (NMEA 0183 4.x); satellites in use, at most 99 on the wire.
    const auto quality = at(6).empty() ? std::optional<int>(0) : to_int(at(6), 0, 8);
    const auto num_sv = at(7).empty() ? std::optional<int>(0) : to_int(at(7), 0, 99);
    if (!quality || !num_sv) return std::nullopt;
    if ((!at(2).empty() && !m.lat_deg) || (!at(4).empty() && !m.lon_deg)) return std::nullopt;
    m.quality = *quality;
    m.num_sv = *num_sv;
    m.hdop = to_double(at(8));
    m.alt_msl_m = to_double(at(9));
    m.geoid_sep_m = to_double(at(11));
    return m;
  }
  if (sentence == "RMC") {
    if (f.size() < 10) return std::nullopt;
    NmeaRmc m;
    m.talker = talker;
    m.utc = at(1);
    m.active = at(2) == "A";
    m.lat_deg = nmea_angle(at(3), at(4));
    m.lon_deg = nmea_angle(at(5), at(6));
    if (auto kn = to_double(at(7))) m.speed_mps = *kn * 1852.0 / 3600.0;
    m.course_deg = to_double(at(8));
    m.date = at(9);
    m.mode = at(12);
    return m;
  }
  if (sentence == "GST") {
    if (f.size() < 9) return std::nullopt;
    NmeaGst m;
    m.talker = talker;
    m.utc = at(1);
    m.rms_m = to_double(at(2));
    m.sigma_lat_m = to_double(at(6));
    m.sigma_lon_m = to_double(at(7));
    m.sigma_alt_m = to_double(at(8));
    return m;
  }
  if (sentence == "HDT" || sentence == "THS") {
    NmeaHeading m;
    m.talker = talker;
    m.sentence = sentence;
    m.heading_deg = to_double(at(1));
    m.mode = sentence == "THS" ? at(2) : "";
    return m;
  }
  return NmeaOther{talker, sentence};
}

namespace {

enum class FrameAt { kIncomplete, kInvalid, kValid };

// The NMEA sentence starting at b[k] == '$': its end (the '\n', the next
// start, or kMaxNmea on), the text between '$' and the line end, and
// whether its checksum holds.
FrameAt nmea_at(const std::vector<std::uint8_t>& b, std::size_t k, std::size_t& end,
                std::string& line) {
  end = k + 1;
  while (end < b.size() && end - k <= kMaxNmea && b[end] != '\n' && b[end] != '$' && b[end] != 0xB5)
    ++end;
  if (end == b.size() && end - k <= kMaxNmea) return FrameAt::kIncomplete;
  line.assign(reinterpret_cast<const char*>(&b[k + 1]), end - k - 1);
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
  const auto star = line.rfind('*');
  if (star == std::string::npos || star + 3 != line.size()) return FrameAt::kInvalid;
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < star; ++i) x ^= static_cast<std::uint8_t>(line[i]);
  unsigned want = 0;
  return std::sscanf(line.c_str() + star + 1, "%2x", &want) == 1 && want == x ? FrameAt::kValid
                                                                              : FrameAt::kInvalid;
}

// The UBX frame starting at b[k] == 0xB5: complete with a plausible length
// and its checksum, or not (yet).
FrameAt ubx_at(const std::vector<std::uint8_t>& b, std::size_t k) {
  if (b.size() - k < 2) return FrameAt::kIncomplete;
  if (b[k + 1] != 0x62) return FrameAt::kInvalid;
  if (b.size() - k < 6) return FrameAt::kIncomplete;
  const std::size_t len = u2(&b[k + 4]);
  if (!plausible_ubx_length(b[k + 2], b[k + 3], len)) return FrameAt::kInvalid;
  if (b.size() - k < len + 8) return FrameAt::kIncomplete;
  const auto [ca, cb] = ubx_checksum(&b[k + 2], len + 4);
  return ca == b[k + 6 + len] && cb == b[k + 7 + len] ? FrameAt::kValid : FrameAt::kInvalid;
}

// True if a complete frame with a valid checksum starts anywhere in b from
// `from` on: then an incomplete frame begun before it was a false sync (a
// real frame's payload holding a whole valid frame is the one case this
// misjudges; it costs that one frame, where waiting cost every frame for
// seconds).
bool valid_frame_from(const std::vector<std::uint8_t>& b, std::size_t from) {
  std::size_t end = 0;
  std::string line;
  for (std::size_t k = from; k < b.size(); ++k) {
    if (b[k] == 0xB5 && ubx_at(b, k) == FrameAt::kValid) return true;
    if (b[k] == '$' && nmea_at(b, k, end, line) == FrameAt::kValid) return true;
  }
  return false;
}

}  // namespace

std::vector<GnssMessage> GnssDecoder::feed(const std::uint8_t* data, std::size_t n) {
  buf_.insert(buf_.end(), data, data + n);
  std::vector<GnssMessage> out;
  std::size_t i = 0;
  auto emit = [&](GnssMessage m) {
    ++stats_.messages[message_name(m)];
    out.push_back(std::move(m));
  };
  auto skip = [&] {
    ++i;
    ++stats_.bytes_skipped;
  };
  while (i < buf_.size()) {
    const std::uint8_t c = buf_[i];
    if (c == 0xB5) {
      if (buf_.size() - i < 2) break;
      if (buf_[i + 1] != 0x62) {
        skip();
        continue;
      }
      if (buf_.size() - i < 6) break;
      const std::size_t len = u2(&buf_[i + 4]);
      if (!plausible_ubx_length(buf_[i + 2], buf_[i + 3], len)) {
        skip();  // a false sync: no such frame
        continue;
      }
      if (buf_.size() - i < len + 8) {
        if (valid_frame_from(buf_, i + 2)) {
          skip();  // a false sync, shown by the whole frame inside it
          continue;
        }
        break;  // wait for the rest
      }
      const auto [a, b] = ubx_checksum(&buf_[i + 2], len + 4);
      if (a != buf_[i + 6 + len] || b != buf_[i + 7 + len]) {
        ++stats_.checksum_failures;
        i += 2;  // resynchronise after this sync pair
        continue;
      }
      if (auto m = decode_ubx(buf_[i + 2], buf_[i + 3], &buf_[i + 6], len)) {
        emit(std::move(*m));
      } else {
        ++stats_.malformed;
      }
      i += len + 8;
    } else if (c == '$') {
      std::size_t end = 0;
      std::string line;
      const FrameAt f = nmea_at(buf_, i, end, line);
      if (f == FrameAt::kIncomplete) break;  // wait for the rest
      if (f == FrameAt::kInvalid) {
        ++stats_.checksum_failures;
        ++i;
        continue;
      }
      if (auto m = decode_nmea(line.substr(0, line.rfind('*')))) {
        emit(std::move(*m));
      } else {
        ++stats_.malformed;
      }
      i = end;
    } else {
      skip();
    }
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(i));
  return out;
}

}  // namespace we::hal::drivers
