#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace we::lift {

/// The wire protocol between the robot computer and the STM32 lift
/// controller (docs/lift_protocol.md). A frame is
///   0xA5 | len | seq | type | payload[len] | crc_hi | crc_lo
/// with CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) over len..payload and
/// little-endian integers in the payload. The host sends commands; the
/// controller answers each with ACK, NACK or STATUS echoing seq.
inline constexpr std::uint8_t kSync = 0xA5;
inline constexpr std::size_t kMaxPayload = 32;

enum class MsgType : std::uint8_t {
  kPing = 0x01,
  kHome = 0x02,    ///< move up to the top switch and zero the position
  kMoveTo = 0x03,  ///< i32 target_steps (down positive), u32 max_speed_steps_s, u32 accel_steps_s2
  kStop = 0x04,    ///< decelerate to standstill
  kEStop = 0x05,   ///< stop at once and latch until the next HOME
  kSetBrackets = 0x06,  ///< u8 1 = lock, 0 = release
  kStatusRequest = 0x07,
  kAck = 0x81,     ///< u8 acknowledged type
  kNack = 0x82,    ///< u8 refused type, u8 ErrorCode
  kStatus = 0x83,  ///< u8 state, i32 position_steps, u8 flags, u8 last error
};

enum class ErrorCode : std::uint8_t {
  kNone = 0,
  kBadChecksum = 1,
  kUnknownCommand = 2,
  kBadArgument = 3,
  kNotHomed = 4,
  kOutOfRange = 5,
  kEStopLatched = 6,
  kBracketsLocked = 7,
};
const char* to_string(ErrorCode e);

/// Controller state as reported in STATUS.
enum class DeviceState : std::uint8_t { kIdle = 0, kHoming = 1, kMoving = 2, kEStopped = 3 };

/// Bits of STATUS flags.
namespace status_flag {
inline constexpr std::uint8_t kTopSwitch = 1 << 0;
inline constexpr std::uint8_t kBottomSwitch = 1 << 1;
inline constexpr std::uint8_t kBracketsLocked = 1 << 2;
inline constexpr std::uint8_t kContact = 1 << 3;  ///< chamber resting on something (cable slack)
inline constexpr std::uint8_t kStall = 1 << 4;    ///< driver reports a stall
inline constexpr std::uint8_t kHomed = 1 << 5;
}  // namespace status_flag

struct Frame {
  std::uint8_t seq = 0;
  MsgType type = MsgType::kPing;
  std::vector<std::uint8_t> payload;
};

struct Status {
  DeviceState state = DeviceState::kIdle;
  std::int32_t position_steps = 0;
  std::uint8_t flags = 0;
  ErrorCode last_error = ErrorCode::kNone;
  bool has(std::uint8_t flag) const { return (flags & flag) != 0; }
};

std::uint16_t crc16_ccitt(const std::uint8_t* data, std::size_t n);
std::vector<std::uint8_t> encode(const Frame& frame);

// Payload helpers.
Frame make_move_to(std::uint8_t seq, std::int32_t target_steps, std::uint32_t max_speed,
                   std::uint32_t accel);
Frame make_status(std::uint8_t seq, const Status& s);
std::optional<Status> parse_status(const Frame& f);
Frame make_nack(std::uint8_t seq, MsgType refused, ErrorCode e);

/// Streaming decoder: feed bytes as they arrive; complete frames come out.
/// Garbage before a sync byte is skipped; a frame with a bad CRC is dropped
/// and counted, and the decoder resynchronises on the next sync byte.
class Decoder {
 public:
  std::vector<Frame> feed(const std::uint8_t* data, std::size_t n);
  std::vector<Frame> feed(const std::vector<std::uint8_t>& bytes) {
    return feed(bytes.data(), bytes.size());
  }
  std::uint64_t crc_errors() const { return crc_errors_; }
  std::uint64_t bytes_skipped() const { return skipped_; }

 private:
  std::vector<std::uint8_t> buf_;
  std::uint64_t crc_errors_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace we::lift
