// The MIT / Ben Katz motor-controller CAN protocol ("MIT mode"). Command
// (host to motor, 8 bytes, big-endian bit fields): 16-bit position, 12-bit
// velocity, kp, kd and feed-forward torque. Reply (motor to host, 6 to 8
// bytes): motor id, 16-bit position, 12-bit velocity, 12-bit torque. The
// host clamps a command's values to their ranges before packing; the
// firmware neither clamps nor checks its replies, and an out-of-range value
// spills into the next field (PackReply does as the firmware does).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace cheetah3 {

constexpr int kPositionBits = 16;
constexpr int kFieldBits = 12;

// A frame that is not a valid command or reply, or a value that cannot be encoded.
class ProtocolError : public std::invalid_argument {
 public:
  explicit ProtocolError(const std::string& message) : std::invalid_argument(message) {}
};

struct FieldRange {
  double low;
  double high;
};

// Encoding ranges at the actuator's output (joint side); they must match the
// motor firmware's settings exactly.
struct MotorRanges {
  FieldRange position;  // rad
  FieldRange velocity;  // rad/s
  FieldRange kp;        // N m / rad
  FieldRange kd;        // N m s / rad
  FieldRange torque;    // N m
};

struct MotorCommand {
  double position;
  double velocity;
  double kp;
  double kd;
  double torque;
};

struct MotorReply {
  int motor_id;
  double position;
  double velocity;
  double torque;
};

using CommandFrame = std::array<std::uint8_t, 8>;
using ReplyFrame = std::array<std::uint8_t, 6>;

// The host's encoding of a command field: x (as a float) clamped to the
// range and mapped to 0 .. 2^bits - 1, u = int((x - low) (2^bits - 1) /
// (high - low)), in single precision with one rounding an operation, as the
// reference host code computes it (so that the same value gives the same
// bits at a quantisation threshold). NaN and infinities raise ProtocolError.
std::uint32_t FloatToUint(double x, FieldRange range, int bits);
// The inverse map, u (high - low) / (2^bits - 1) + low, in single precision.
double UintToFloat(std::uint32_t u, FieldRange range, int bits);

CommandFrame PackCommand(const MotorCommand& command, const MotorRanges& ranges);
// Decodes an 8-byte command frame (the motor's side); a special frame or
// another length raises ProtocolError.
MotorCommand UnpackCommand(const std::uint8_t* data, std::size_t size, const MotorRanges& ranges);
// The motor board's reply as its firmware packs it: in single precision and
// unclamped, so that a value out of its range wraps within its bytes and
// its 12-bit fields spill into the next (a torque beyond its range adds
// into the velocity's low bits), as a real board's reply would.
ReplyFrame PackReply(int motor_id, double position, double velocity, double torque, const MotorRanges& ranges);
// Decodes a reply of 6 to 8 bytes (bytes past the sixth are firmware extras).
MotorReply UnpackReply(const std::uint8_t* data, std::size_t size, const MotorRanges& ranges);

// The command frames of a set of motors in one call: each joint's command
// (joint side) turned into its motor's (direction, zero offset) and packed
// in its motor's ranges.
class CommandFramePacker {
 public:
  struct Motor {
    double direction;     // +1 or -1
    double offset;        // rad, motor position at joint zero
    double transmission;  // motor output turns per joint turn (a belt or linkage after the actuator)
    MotorRanges ranges;
  };

  explicit CommandFramePacker(std::vector<Motor> motors) : motors_(std::move(motors)) {}

  // 8 bytes per motor, in joint order, into `frames` (8 x the number of motors).
  void Pack(const double* position, const double* velocity, const double* kp, const double* kd, const double* torque,
            std::uint8_t* frames) const;

  std::size_t size() const { return motors_.size(); }

 private:
  std::vector<Motor> motors_;
};

// The special frames: enter and exit motor mode, set the zero position.
constexpr CommandFrame kEnterMotorMode{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC};
constexpr CommandFrame kExitMotorMode{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD};
constexpr CommandFrame kZeroPosition{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE};

}  // namespace cheetah3
