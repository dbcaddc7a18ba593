#include "robot/lift/lift_protocol.hpp"

namespace we::lift {

const char* to_string(ErrorCode e) {
  switch (e) {
    case ErrorCode::kNone:
      return "none";
    case ErrorCode::kBadChecksum:
      return "bad checksum";
    case ErrorCode::kUnknownCommand:
      return "unknown command";
    case ErrorCode::kBadArgument:
      return "bad argument";
    case ErrorCode::kNotHomed:
      return "not homed";
    case ErrorCode::kOutOfRange:
      return "target out of range";
    case ErrorCode::kEStopLatched:
      return "e-stop latched";
    case ErrorCode::kBracketsLocked:
      return "brackets locked";
  }
  return "unknown error";
}

std::uint16_t crc16_ccitt(const std::uint8_t* data, std::size_t n) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= static_cast<std::uint16_t>(data[i]) << 8;
    for (int b = 0; b < 8; ++b)
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

std::vector<std::uint8_t> encode(const Frame& f) {
  std::vector<std::uint8_t> out;
  out.reserve(f.payload.size() + 6);
  out.push_back(kSync);
  out.push_back(static_cast<std::uint8_t>(f.payload.size()));
  out.push_back(f.seq);
  out.push_back(static_cast<std::uint8_t>(f.type));
  out.insert(out.end(), f.payload.begin(), f.payload.end());
  const std::uint16_t crc = crc16_ccitt(out.data() + 1, out.size() - 1);
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  return out;
}

namespace {
void put32(std::vector<std::uint8_t>& p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint32_t get32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
}  // namespace

Frame make_move_to(std::uint8_t seq, std::int32_t target, std::uint32_t max_speed,
                   std::uint32_t accel) {
  Frame f{seq, MsgType::kMoveTo, {}};
  put32(f.payload, static_cast<std::uint32_t>(target));
  put32(f.payload, max_speed);
  put32(f.payload, accel);
  return f;
}

Frame make_status(std::uint8_t seq, const Status& s) {
  Frame f{seq, MsgType::kStatus, {}};
  f.payload.push_back(static_cast<std::uint8_t>(s.state));
  put32(f.payload, static_cast<std::uint32_t>(s.position_steps));
  f.payload.push_back(s.flags);
  f.payload.push_back(static_cast<std::uint8_t>(s.last_error));
  return f;
}

std::optional<Status> parse_status(const Frame& f) {
  if (f.type != MsgType::kStatus || f.payload.size() != 7 || f.payload[0] > 3) return std::nullopt;
  Status s;
  s.state = static_cast<DeviceState>(f.payload[0]);
  s.position_steps = static_cast<std::int32_t>(get32(&f.payload[1]));
  s.flags = f.payload[5];
  s.last_error = static_cast<ErrorCode>(f.payload[6]);
  return s;
}

Frame make_nack(std::uint8_t seq, MsgType refused, ErrorCode e) {
  return Frame{
      seq, MsgType::kNack, {static_cast<std::uint8_t>(refused), static_cast<std::uint8_t>(e)}};
}

std::vector<Frame> Decoder::feed(const std::uint8_t* data, std::size_t n) {
  buf_.insert(buf_.end(), data, data + n);
  std::vector<Frame> out;
  std::size_t i = 0;
  while (true) {
    while (i < buf_.size() && buf_[i] != kSync) {
      ++i;
      ++skipped_;
    }
    if (buf_.size() - i < 6) break;
    const std::size_t len = buf_[i + 1];
    if (len > kMaxPayload) {  // not a real frame start: skip this sync byte
      ++i;
      ++skipped_;
      continue;
    }
    if (buf_.size() - i < len + 6) break;
    const std::uint16_t crc = crc16_ccitt(&buf_[i + 1], len + 3);
    const std::uint16_t got =
        static_cast<std::uint16_t>(buf_[i + 4 + len] << 8 | buf_[i + 5 + len]);
    if (crc != got) {
      ++crc_errors_;
      ++i;  // resynchronise on the next sync byte
      continue;
    }
    Frame f;
    f.seq = buf_[i + 2];
    f.type = static_cast<MsgType>(buf_[i + 3]);
    f.payload.assign(buf_.begin() + static_cast<std::ptrdiff_t>(i + 4),
                     buf_.begin() + static_cast<std::ptrdiff_t>(i + 4 + len));
    out.push_back(std::move(f));
    i += len + 6;
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(i));
  return out;
}

}  // namespace we::lift
