#include "robot/hal/drivers/gnss_decoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <tuple>

#include "tests/test_paths.hpp"

namespace we::hal::drivers {
namespace {

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class T>
std::vector<T> all_of(const std::vector<GnssMessage>& ms) {
  std::vector<T> out;
  for (const auto& m : ms) {
    if (const auto* x = std::get_if<T>(&m)) out.push_back(*x);
  }
  return out;
}

class GnssCaptures : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto d = test::data_dir();
    if (d.empty())
      GTEST_SKIP() << "no ../shared/data (set WETEXPLORER_DATA): GNSS captures not available";
    dir_ = d / "gnss";
  }
  std::vector<GnssMessage> decode(const std::string& name, GnssDecoder& dec) {
    return dec.feed(read_bytes(dir_ / name));
  }
  std::filesystem::path dir_;
};

TEST_F(GnssCaptures, EveryCaptureDecodesWithoutChecksumFailures) {
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) {
    const auto ext = e.path().extension();
    if (ext != ".ubx" && ext != ".log") continue;
    GnssDecoder dec;
    const auto ms = dec.feed(read_bytes(e.path()));
    EXPECT_FALSE(ms.empty()) << e.path();
    EXPECT_EQ(dec.stats().checksum_failures, 0u) << e.path();
    EXPECT_EQ(dec.stats().malformed, 0u) << e.path();
    EXPECT_EQ(dec.pending(), 0u) << e.path();
    ++files;
  }
  EXPECT_EQ(files, 10);
}

TEST_F(GnssCaptures, MovingBaseRelPosNedMatchesTheReadme) {
  GnssDecoder dec;
  const auto ms = decode("iotech_f9p_movingbase_relposned_20210922-125248.ubx", dec);
  const auto rel = all_of<UbxRelPosNed>(ms);
  ASSERT_EQ(rel.size(), 7u);
  const auto& r = rel[0];
  EXPECT_EQ(r.version, 1);
  EXPECT_EQ(r.ref_station_id, 0);
  EXPECT_EQ(r.itow_ms, 301987000u);
  // The README gives the whole centimetres; the 0.1 mm parts (relPosHP*) add up to +-9.9 mm.
  EXPECT_NEAR(r.rel_n_m, 0.93, 0.0099);
  EXPECT_NEAR(r.rel_e_m, -0.23, 0.0099);
  EXPECT_NEAR(r.rel_d_m, 0.0, 0.0099);
  EXPECT_NEAR(r.length_m, 0.96, 0.0099);
  EXPECT_NEAR(r.heading_deg, 345.7086, 1e-4);
  EXPECT_NEAR(r.acc_heading_deg, 0.591, 0.001);
  EXPECT_NEAR(r.acc_length_m, 0.010, 1e-6);
  EXPECT_EQ(r.flags, 0x137u);
  EXPECT_EQ(r.carr_soln(), 2);
  EXPECT_TRUE(r.heading_valid());
  EXPECT_TRUE(r.is_moving());
  // Heading over both files stays in 345.49 .. 346.11 deg.
  GnssDecoder dec2;
  auto more =
      all_of<UbxRelPosNed>(decode("iotech_f9p_movingbase_relposned_20210922-125342.ubx", dec2));
  more.insert(more.end(), rel.begin(), rel.end());
  ASSERT_EQ(more.size(), 11u);
  for (const auto& x : more) {
    EXPECT_GE(x.heading_deg, 345.48);
    EXPECT_LE(x.heading_deg, 346.12);
  }
  const auto pos = all_of<UbxPosLlh>(ms);
  ASSERT_EQ(pos.size(), 7u);
  EXPECT_NEAR(pos[0].lat_deg, 55.1666986, 1e-7);
  EXPECT_NEAR(pos[0].lon_deg, -7.4349107, 1e-7);
  EXPECT_NEAR(pos[0].hmsl_m, 109.66, 0.005);
  EXPECT_NEAR(pos[0].h_acc_m, 0.014, 1e-6);
  EXPECT_NEAR(pos[0].v_acc_m, 0.010, 1e-6);
  GnssDecoder dec3;
  const auto single = all_of<UbxRelPosNed>(decode("iotech_f9p_relposned_single.ubx", dec3));
  ASSERT_EQ(single.size(), 1u);
  EXPECT_NEAR(single[0].heading_deg, 344.54628, 1e-5);
  EXPECT_EQ(single[0].itow_ms, 159213000u);
}

TEST_F(GnssCaptures, NavPvtOfTheRtkFloatCapture) {
  GnssDecoder dec;
  const auto pvt = all_of<UbxNavPvt>(decode("gpsd_ublox-zed-f9p-rtk.log", dec));
  ASSERT_EQ(pvt.size(), 10u);
  const auto& p = pvt[0];
  EXPECT_EQ(p.year, 2022);
  EXPECT_EQ(p.month, 10);
  EXPECT_EQ(p.day, 11);
  EXPECT_EQ(p.hour, 11);
  EXPECT_EQ(p.minute, 4);
  EXPECT_EQ(p.second, 24);
  EXPECT_EQ(p.fix_type, 3);
  EXPECT_TRUE(p.gnss_fix_ok);
  EXPECT_TRUE(p.diff_soln);
  EXPECT_EQ(p.carr_soln, 1);
  EXPECT_EQ(p.num_sv, 21);
  EXPECT_NEAR(p.lat_deg, 47.1290927, 1e-7);
  EXPECT_NEAR(p.lon_deg, 15.2120430, 1e-7);
  EXPECT_NEAR(p.hmsl_m, 826.549, 1e-3);
  EXPECT_NEAR(p.h_acc_m, 0.323, 1e-3);
  EXPECT_NEAR(p.v_acc_m, 0.545, 1e-3);
}

TEST_F(GnssCaptures, NavPvtAndHighPrecisionPosition) {
  GnssDecoder dec;
  const auto ms = decode("gpsd_ublox-zed-f9p-hp.log", dec);
  const auto pvt = all_of<UbxNavPvt>(ms);
  ASSERT_EQ(pvt.size(), 29u);
  EXPECT_EQ(pvt[0].year, 2019);
  EXPECT_EQ(pvt[0].month, 4);
  EXPECT_EQ(pvt[0].day, 22);
  EXPECT_EQ(pvt[0].hour, 21);
  EXPECT_EQ(pvt[0].minute, 19);
  EXPECT_EQ(pvt[0].second, 20);
  EXPECT_EQ(pvt[0].fix_type, 3);
  EXPECT_EQ(pvt[0].carr_soln, 0);
  EXPECT_EQ(pvt[0].num_sv, 16);
  EXPECT_NEAR(pvt[0].lat_deg, -45.8775286, 1e-7);
  EXPECT_NEAR(pvt[0].lon_deg, 170.5001306, 1e-7);
  EXPECT_NEAR(pvt[0].h_acc_m, 14.481, 1e-3);
  const auto hp = all_of<UbxHpPosLlh>(ms);
  ASSERT_EQ(hp.size(), 29u);
  EXPECT_NEAR(hp[0].lat_deg, pvt[0].lat_deg, 1e-6);  // same epoch, more digits
}

TEST_F(GnssCaptures, NmeaSentences) {
  GnssDecoder dec;
  const auto ms = decode("gpsd_ublox-zed-f9p-nmea.log", dec);
  const auto gga = all_of<NmeaGga>(ms);
  ASSERT_EQ(gga.size(), 29u);
  // $GNGGA,003956.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,*56
  EXPECT_EQ(gga[0].talker, "GN");
  EXPECT_EQ(gga[0].utc, "003956.00");
  EXPECT_NEAR(*gga[0].lat_deg, -(45 + 52.65403 / 60), 1e-9);
  EXPECT_NEAR(*gga[0].lon_deg, 170 + 30.00668 / 60, 1e-9);
  EXPECT_EQ(gga[0].quality, 1);
  EXPECT_EQ(gga[0].num_sv, 12);
  EXPECT_NEAR(*gga[0].hdop, 0.64, 1e-12);
  EXPECT_EQ(all_of<NmeaGst>(ms).size(), 29u);
  EXPECT_EQ(all_of<NmeaRmc>(ms).size(), 29u);
  GnssDecoder hp;
  const auto hpg = all_of<NmeaGga>(decode("gpsd_ublox-f9p-hpnmea.log", hp));
  ASSERT_FALSE(hpg.empty());
  EXPECT_EQ(hpg[0].quality, 2);
  GnssDecoder trimble;
  bool rtk_fixed = false;
  for (const auto& g : all_of<NmeaGga>(decode("gpsd_nmea-rtk_trimble.log", trimble)))
    rtk_fixed |= g.quality == 4;
  EXPECT_TRUE(rtk_fixed);
}

TEST_F(GnssCaptures, RelPosNedWithoutABaseIsNotValid) {
  GnssDecoder dec;
  const auto rel = all_of<UbxRelPosNed>(decode("pyubx2_ucenter-ZEDF9P-configdebug.log", dec));
  ASSERT_EQ(rel.size(), 2u);
  for (const auto& r : rel) {
    EXPECT_EQ(r.flags, 0x1u);
    EXPECT_FALSE(r.rel_pos_valid());
    EXPECT_FALSE(r.heading_valid());
  }
  EXPECT_EQ(all_of<UbxNavPvt>(decode("pyubx2_ucenter-ZEDF9P-configdebug.log", dec)).size(), 2u);
}

TEST_F(GnssCaptures, TruncatedAndCorruptedCapturesAreReportedNotCrashed) {
  auto bytes = read_bytes(dir_ / "iotech_f9p_movingbase_relposned_20210922-125248.ubx");
  // Truncated in the middle of the last frame.
  GnssDecoder cut, whole;
  const auto part = cut.feed(std::vector<std::uint8_t>(
      bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() - 20)));
  const auto all = whole.feed(bytes);
  ASSERT_EQ(all.size(), 15u);
  // Every frame before the cut, the cut one held back, not a message lost or made up.
  ASSERT_EQ(part.size(), 14u);
  for (std::size_t i = 0; i < part.size(); ++i)
    EXPECT_EQ(message_name(part[i]), message_name(all[i]));
  EXPECT_GT(cut.pending(), 0u);
  EXPECT_EQ(cut.stats().checksum_failures, 0u);
  // A flipped payload byte fails its checksum; the frames after it still decode.
  bytes[10] ^= 0x5A;
  GnssDecoder bad;
  const auto ms = bad.feed(bytes);
  EXPECT_EQ(bad.stats().checksum_failures, 1u);
  EXPECT_EQ(ms.size(), 14u);  // 15 frames, one lost
  // Garbage between frames is skipped and counted.
  std::vector<std::uint8_t> noisy = {'x', 'y', 0xB5, 0x00, '$', 'G'};
  const auto frame = ubx_frame(0x01, 0x02, std::vector<std::uint8_t>(28, 0));
  noisy.insert(noisy.end(), frame.begin(), frame.end());
  GnssDecoder g;
  const auto out = g.feed(noisy);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(message_name(out[0]), "NAV-POSLLH");
}

TEST(GnssDecoder, ChunkedFeedingGivesTheSameMessages) {
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 5; ++i) {
    const auto f =
        ubx_frame(0x01, 0x02, std::vector<std::uint8_t>(28, static_cast<std::uint8_t>(i)));
    stream.insert(stream.end(), f.begin(), f.end());
    const std::string nmea = "$GPHDT,123.4,T*";
    std::uint8_t x = 0;
    for (char c : std::string("GPHDT,123.4,T")) x ^= static_cast<std::uint8_t>(c);
    char cs[8];
    std::snprintf(cs, sizeof cs, "%02X\r\n", x);
    for (char c : nmea + cs) stream.push_back(static_cast<std::uint8_t>(c));
  }
  GnssDecoder whole;
  const auto a = whole.feed(stream);
  GnssDecoder bytewise;
  std::size_t n = 0;
  for (auto b : stream) n += bytewise.feed(&b, 1).size();
  EXPECT_EQ(a.size(), 10u);
  EXPECT_EQ(n, 10u);
  const auto hdt = std::get_if<NmeaHeading>(&a[1]);
  ASSERT_NE(hdt, nullptr);
  EXPECT_NEAR(*hdt->heading_deg, 123.4, 1e-12);
}

std::vector<std::uint8_t> nmea_bytes(const std::string& body) {
  std::uint8_t x = 0;
  for (char c : body) x ^= static_cast<std::uint8_t>(c);
  char cs[8];
  std::snprintf(cs, sizeof cs, "*%02X\r\n", x);
  const std::string s = "$" + body + cs;
  return {s.begin(), s.end()};
}

// A sync pair inside noise (or a payload) followed by a length the receiver
// could send must not hold back the frames after it until that many bytes
// have come: at 1 kB/s a false 4 kB wait outlives the filter's history.
TEST(GnssDecoder, AFalseSyncWithAnAbsurdLengthDoesNotHoldBackTheFramesAfterIt) {
  const std::vector<std::vector<std::uint8_t>> false_headers = {
      {0xB5, 0x62, 0x01, 0x07, 0x00, 0x10},  // NAV-PVT is 92 bytes, not 4096
      {0xB5, 0x62, 0x0A, 0x04, 0xA0, 0x0F},  // an unknown message of 4000 bytes
      {0xB5, 0x62, 0x0A, 0x04, 0x58, 0x02},  // 600: plausible, proven false by what follows
      {0xB5, 0x62, 0x02, 0x15, 0x00, 0x1F},  // RXM-RAWX within its own bound (7936)
  };
  for (const auto& header : false_headers) {
    std::vector<std::uint8_t> stream = header;
    for (int i = 0; i < 5; ++i) {
      const auto f =
          ubx_frame(0x01, 0x02, std::vector<std::uint8_t>(28, static_cast<std::uint8_t>(i)));
      stream.insert(stream.end(), f.begin(), f.end());
    }
    const auto hdt = nmea_bytes("GPHDT,123.4,T");
    stream.insert(stream.end(), hdt.begin(), hdt.end());
    GnssDecoder whole;
    const auto a = whole.feed(stream);
    EXPECT_EQ(a.size(), 6u) << "header length " << (header[4] | header[5] << 8);
    EXPECT_EQ(whole.pending(), 0u);
    // The same fed in uneven chunks: every frame out by the time its last byte is in.
    GnssDecoder chunked;
    std::size_t got = 0;
    std::size_t pos = 0;
    for (std::size_t step = 1; pos < stream.size(); step = step % 7 + 3) {
      const std::size_t n = std::min(step, stream.size() - pos);
      got += chunked.feed(stream.data() + pos, n).size();
      pos += n;
    }
    EXPECT_EQ(got, 6u);
  }
}

// A message of counted blocks has exactly header + n * block bytes: a length
// between them is a false sync at once, not a wait for kilobytes (found by
// the 10-minute fuzz run, which held 3 KB behind a NAV-SAT header).
TEST(GnssDecoder, ACountedMessageWhoseLengthIsNotWholeBlocksIsNotWaitedFor) {
  const auto with_length = [](std::uint8_t cls, std::uint8_t id, std::uint16_t len) {
    std::vector<std::uint8_t> s = {0xB5,
                                   0x62,
                                   cls,
                                   id,
                                   static_cast<std::uint8_t>(len & 0xFF),
                                   static_cast<std::uint8_t>(len >> 8)};
    s.insert(s.end(), 40, 0x00);  // the start of a payload, no frame in it
    return s;
  };
  for (const auto& [cls, id, bad, good] :
       std::vector<std::tuple<std::uint8_t, std::uint8_t, std::uint16_t, std::uint16_t>>{
           {0x01, 0x35, 3001, 8 + 12 * 200},    // NAV-SAT
           {0x01, 0x43, 2001, 8 + 16 * 100},    // NAV-SIG
           {0x02, 0x15, 7937, 16 + 32 * 200},   // RXM-RAWX
           {0x02, 0x13, 1003, 8 + 4 * 200}}) {  // RXM-SFRBX
    GnssDecoder off;
    off.feed(with_length(cls, id, bad));
    EXPECT_EQ(off.pending(), 0u) << "length " << bad << " held back";
    GnssDecoder whole;
    whole.feed(with_length(cls, id, good));
    EXPECT_EQ(whole.pending(), 46u) << "length " << good << " is a frame to wait for";
  }
}

// Numbers from NMEA fields are range-checked before any narrowing cast.
TEST(GnssDecoder, NmeaNumbersOutOfRangeAreMalformedNotUndefined) {
  for (const char* quality : {"1e300", "nan", "inf", "-1", "9"}) {
    GnssDecoder dec;
    const auto out = dec.feed(nmea_bytes(std::string("GNGGA,123519.00,4807.038,N,01131.000,E,") +
                                         quality + ",08,0.9,545.4,M,46.9,M,,"));
    EXPECT_TRUE(out.empty()) << quality;
    EXPECT_EQ(dec.stats().malformed, 1u) << quality;
  }
  GnssDecoder dec;
  const auto out = dec.feed(nmea_bytes("GNGGA,123519.00,1e30,N,inf,E,4,1e12,0.9,545.4,M,46.9,M,,"));
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(dec.stats().malformed, 1u);
  const auto ok =
      dec.feed(nmea_bytes("GNGGA,123519.00,4807.038,N,01131.000,E,4,08,0.9,545.4,M,46.9,M,,"));
  ASSERT_EQ(ok.size(), 1u);
  const auto* gga = std::get_if<NmeaGga>(&ok[0]);
  ASSERT_NE(gga, nullptr);
  EXPECT_EQ(gga->quality, 4);
  EXPECT_EQ(gga->num_sv, 8);
  EXPECT_NEAR(*gga->lat_deg, 48.1173, 1e-9);
}

}  // namespace
}  // namespace we::hal::drivers
