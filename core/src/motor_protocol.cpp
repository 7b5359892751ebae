#include "cheetah3/motor_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace cheetah3 {
namespace {

bool IsSpecial(const std::uint8_t* data) {
  for (const CommandFrame& special : {kEnterMotorMode, kExitMotorMode, kZeroPosition}) {
    if (std::memcmp(data, special.data(), special.size()) == 0) {
      return true;
    }
  }
  return false;
}

std::uint8_t Byte(std::uint32_t value) { return static_cast<std::uint8_t>(value & 0xFFu); }

}  // namespace

std::uint32_t FloatToUint(double value, FieldRange range, int bits) {
  if (!std::isfinite(value)) {
    throw ProtocolError("cannot encode a non-finite value " + std::to_string(value));
  }
  // single precision throughout, one rounding an operation, as the host
  // code's pack_cmd: x clamped with fminf(fmaxf(low, x), high), then
  // (int)((x - low) * (2^bits - 1) / (high - low))
  const float low = static_cast<float>(range.low);
  const float high = static_cast<float>(range.high);
  const float x = std::fmin(std::fmax(static_cast<float>(value), low), high);
  const float top = static_cast<float>((1u << bits) - 1u);
  return static_cast<std::uint32_t>((x - low) * top / (high - low));
}

double UintToFloat(std::uint32_t u, FieldRange range, int bits) {
  // single precision, as the reference's u * (high - low) / (2^bits - 1) + low
  const float low = static_cast<float>(range.low);
  const float high = static_cast<float>(range.high);
  const float top = static_cast<float>((1u << bits) - 1u);
  return static_cast<double>(static_cast<float>(u) * (high - low) / top + low);
}

int FirmwareFloatToInt(double value, FieldRange range, int bits) {
  // the firmware's float_to_uint on its own reply: no clamping; its
  // float-to-int conversion saturates (the Cortex-M's VCVT)
  const float low = static_cast<float>(range.low);
  const float high = static_cast<float>(range.high);
  const float top = static_cast<float>((1u << bits) - 1u);
  const float scaled = (static_cast<float>(value) - low) * top / (high - low);
  if (std::isnan(scaled)) {
    return 0;
  }
  if (scaled >= 2147483520.0f) {  // the largest float below 2^31
    return std::numeric_limits<int>::max();
  }
  if (scaled <= -2147483648.0f) {
    return std::numeric_limits<int>::min();
  }
  return static_cast<int>(scaled);
}

CommandFrame PackCommand(const MotorCommand& command, const MotorRanges& ranges) {
  const std::uint32_t p = FloatToUint(command.position, ranges.position, kPositionBits);
  const std::uint32_t v = FloatToUint(command.velocity, ranges.velocity, kFieldBits);
  const std::uint32_t kp = FloatToUint(command.kp, ranges.kp, kFieldBits);
  const std::uint32_t kd = FloatToUint(command.kd, ranges.kd, kFieldBits);
  const std::uint32_t t = FloatToUint(command.torque, ranges.torque, kFieldBits);
  return {Byte(p >> 8),
          Byte(p),
          Byte(v >> 4),
          Byte(((v & 0xFu) << 4) | (kp >> 8)),
          Byte(kp),
          Byte(kd >> 4),
          Byte(((kd & 0xFu) << 4) | (t >> 8)),
          Byte(t)};
}

void CommandFramePacker::Pack(const double* position, const double* velocity, const double* kp, const double* kd,
                              const double* torque, std::uint8_t* frames) const {
  for (std::size_t j = 0; j < motors_.size(); ++j) {
    const Motor& motor = motors_[j];
    const double ratio = motor.transmission;
    const MotorCommand command{motor.direction * ratio * position[j] + motor.offset,
                               motor.direction * ratio * velocity[j], kp[j] / (ratio * ratio), kd[j] / (ratio * ratio),
                               motor.direction * torque[j] / ratio};
    const CommandFrame frame = PackCommand(command, motor.ranges);
    std::copy(frame.begin(), frame.end(), frames + 8 * j);
  }
}

MotorCommand UnpackCommand(const std::uint8_t* data, std::size_t size, const MotorRanges& ranges) {
  if (size != 8) {
    throw ProtocolError("a command frame has 8 bytes, got " + std::to_string(size));
  }
  if (IsSpecial(data)) {
    throw ProtocolError("a special frame, not a command");
  }
  const std::uint32_t p = (std::uint32_t{data[0]} << 8) | data[1];
  const std::uint32_t v = (std::uint32_t{data[2]} << 4) | (data[3] >> 4);
  const std::uint32_t kp = ((std::uint32_t{data[3]} & 0xFu) << 8) | data[4];
  const std::uint32_t kd = (std::uint32_t{data[5]} << 4) | (data[6] >> 4);
  const std::uint32_t t = ((std::uint32_t{data[6]} & 0xFu) << 8) | data[7];
  return {UintToFloat(p, ranges.position, kPositionBits), UintToFloat(v, ranges.velocity, kFieldBits),
          UintToFloat(kp, ranges.kp, kFieldBits), UintToFloat(kd, ranges.kd, kFieldBits),
          UintToFloat(t, ranges.torque, kFieldBits)};
}

ReplyFrame PackReply(int motor_id, double position, double velocity, double torque, const MotorRanges& ranges) {
  if (motor_id < 0 || motor_id > 0xFF) {
    throw ProtocolError("motor id " + std::to_string(motor_id) + " does not fit in one byte");
  }
  const int p = FirmwareFloatToInt(position, ranges.position, kPositionBits);
  const int v = FirmwareFloatToInt(velocity, ranges.velocity, kFieldBits);
  const int t = FirmwareFloatToInt(torque, ranges.torque, kFieldBits);
  // the firmware's byte stores: each truncated to 8 bits, the torque's top
  // bits added (not or-ed) into the velocity's low nibble
  const auto byte = [](int value) { return static_cast<std::uint8_t>(static_cast<unsigned>(value) & 0xFFu); };
  return {static_cast<std::uint8_t>(motor_id), byte(p >> 8), byte(p), byte(v >> 4),
          byte(((v & 0xF) << 4) + (t >> 8)),   byte(t)};
}

MotorReply UnpackReply(const std::uint8_t* data, std::size_t size, const MotorRanges& ranges) {
  if (size < 6 || size > 8) {
    throw ProtocolError("a reply frame has 6 to 8 bytes, got " + std::to_string(size));
  }
  const std::uint32_t p = (std::uint32_t{data[1]} << 8) | data[2];
  const std::uint32_t v = (std::uint32_t{data[3]} << 4) | (data[4] >> 4);
  const std::uint32_t t = ((std::uint32_t{data[4]} & 0xFu) << 8) | data[5];
  return {data[0], UintToFloat(p, ranges.position, kPositionBits), UintToFloat(v, ranges.velocity, kFieldBits),
          UintToFloat(t, ranges.torque, kFieldBits)};
}

}  // namespace cheetah3
