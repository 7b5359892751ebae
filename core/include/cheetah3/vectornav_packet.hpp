// The Cheetah 3's VectorNav output in binary mode (cheetah3.hardware.vectornav):
// one packet is 0xFA | group 0x01 | fields 0x0130 (u16 little-endian) | 10
// float32 (quaternion x, y, z, w; angular rate; accel; little-endian) | CRC
// (u16 big-endian, CRC-16/XMODEM over everything after the sync byte). The
// parser splits a byte stream into packets as the Python parser did (bytes
// before a sync byte, packets of another output and packets with a bad CRC
// dropped and counted; a packet cut across reads completed by the next),
// and the newest packet becomes the robot's IMU sample in one call.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace cheetah3 {

constexpr std::size_t kVectorNavPacketSize = 46;
constexpr int kVectorNavPayloadSize = 10;

// CRC-16/XMODEM (polynomial 0x1021, initial 0) of `size` bytes.
std::uint16_t VectorNavCrc(const std::uint8_t* data, std::size_t size);

enum class ImuSampleStatus { kGood = 0, kBadQuaternion = 1, kNonFinite = 2 };

// The robot's IMU sample (quaternion w, x, y, z of the body in a z-up
// world; body angular velocity; body specific force) of one packet's
// payload in the VectorNav's z-down frames, for an aligned mount: the
// quaternion normalised, the vector part and body vectors' y and z negated.
// kBadQuaternion: a norm not above 0.5 (or NaN; written to `norm`);
// kNonFinite: a rate or acceleration that is not finite.
ImuSampleStatus RobotImuSample(const double* payload, double* sample, double* norm);

class VectorNavParser {
 public:
  VectorNavParser();

  // Adds bytes; the next complete good packet's payload (oldest first),
  // or false when none is complete.
  void Append(const std::uint8_t* data, std::size_t size);
  bool Next(double* payload);

  // Append, then every complete packet taken; the newest one's payload in
  // `payload` (untouched when none came). How many came.
  int FeedNewest(const std::uint8_t* data, std::size_t size, double* payload);

  std::int64_t discarded_bytes() const { return discarded_bytes_; }
  std::int64_t crc_errors() const { return crc_errors_; }
  std::int64_t unexpected_packets() const { return unexpected_packets_; }

 private:
  void Drop(std::size_t count);

  std::vector<std::uint8_t> buffer_;
  std::size_t start_ = 0;  // where the unread bytes of buffer_ begin
  std::int64_t discarded_bytes_ = 0;
  std::int64_t crc_errors_ = 0;
  std::int64_t unexpected_packets_ = 0;
};

}  // namespace cheetah3
