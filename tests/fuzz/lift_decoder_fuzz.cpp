// The lift wire protocol's decoder on arbitrary bytes in arbitrary chunks:
// every frame it reports passed its CRC, so encoding it again gives bytes
// that were in the input; a status payload parses or is refused, never more.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "robot/lift/lift_protocol.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using we::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  we::lift::Decoder decoder;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  we::fuzz::feed_in_chunks(data, size, [&](const std::uint8_t* p, std::size_t n) {
    for (const auto& frame : decoder.feed(p, n)) {
      const auto bytes = we::lift::encode(frame);
      const std::string_view again(reinterpret_cast<const char*>(bytes.data()), bytes.size());
      check(input.find(again) != std::string_view::npos,
            "a frame that is not in the input (its CRC was not what was checked)");
      (void)we::lift::parse_status(frame);
    }
  });
  check(decoder.bytes_skipped() <= size, "more bytes skipped than were fed");
  return 0;
}
