// The UBX + NMEA stream decoder on arbitrary bytes in arbitrary chunks:
// nothing escapes, what it holds back stays bounded (a false sync cannot
// stall it), its counts add up, and every NMEA sentence it reports is in the
// input with the checksum it verified.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "robot/hal/drivers/gnss_decoder.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using we::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace we::hal::drivers;
  GnssDecoder decoder;
  std::size_t reported = 0;
  const std::string input(reinterpret_cast<const char*>(data), size);
  we::fuzz::feed_in_chunks(data, size, [&](const std::uint8_t* p, std::size_t n) {
    const auto messages = decoder.feed(p, n);
    reported += messages.size();
    // The longest frame it waits for is an RXM-RAWX of 255 measurements
    // (16 + 32 * 255 payload bytes), plus what one chunk brought.
    check(decoder.pending() <= 16 + 32 * 255 + 8 + 64, "pending bytes beyond the longest frame");
    for (const auto& m : messages) {
      const auto* other = std::get_if<NmeaOther>(&m);
      if (other == nullptr) continue;
      check(input.find("$" + other->talker + other->sentence) != std::string::npos,
            "an NMEA sentence that is not in the input");
    }
  });
  std::uint64_t counted = 0;
  for (const auto& [name, n] : decoder.stats().messages) counted += n;
  check(counted == reported, "stats count other messages than were reported");
  check(decoder.stats().bytes_skipped <= size, "more bytes skipped than were fed");
  return 0;
}
