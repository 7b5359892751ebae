#include "cheetah3/vectornav_packet.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace cheetah3 {
namespace {

constexpr std::uint8_t kSync = 0xFA;
constexpr std::uint8_t kCommonGroup = 0x01;
constexpr std::uint16_t kOutputFields = 0x0130;  // quaternion, angular rate, accel
constexpr std::size_t kHeaderSize = 4;
constexpr std::size_t kReserve = 8192;

std::array<std::uint16_t, 256> CrcTable() {
  std::array<std::uint16_t, 256> table{};
  for (int byte = 0; byte < 256; ++byte) {
    std::uint16_t crc = static_cast<std::uint16_t>(byte << 8);
    for (int bit = 0; bit < 8; ++bit) {
      crc = static_cast<std::uint16_t>((crc & 0x8000U) != 0 ? (crc << 1) ^ 0x1021U : crc << 1);
    }
    table[static_cast<std::size_t>(byte)] = crc;
  }
  return table;
}

}  // namespace

std::uint16_t VectorNavCrc(const std::uint8_t* data, std::size_t size) {
  static const std::array<std::uint16_t, 256> table = CrcTable();
  std::uint16_t crc = 0;
  for (std::size_t i = 0; i < size; ++i) {
    crc = static_cast<std::uint16_t>((crc << 8) ^ table[((crc >> 8) ^ data[i]) & 0xFFU]);
  }
  return crc;
}

ImuSampleStatus RobotImuSample(const double* payload, double* sample, double* norm) {
  const double x = payload[0], y = payload[1], z = payload[2], w = payload[3];
  *norm = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(*norm > 0.5)) {  // not a rotation (zero, NaN): a sensor fault, not an attitude
    return ImuSampleStatus::kBadQuaternion;
  }
  // M = diag(1, -1, -1) on the quaternion's vector part and on body vectors
  const double values[kVectorNavPayloadSize] = {w / *norm,   x / *norm,   -y / *norm, -z / *norm,  payload[4],
                                                -payload[5], -payload[6], payload[7], -payload[8], -payload[9]};
  std::copy(values, values + kVectorNavPayloadSize, sample);
  for (int i = 4; i < kVectorNavPayloadSize; ++i) {
    if (!std::isfinite(sample[i])) {
      return ImuSampleStatus::kNonFinite;
    }
  }
  return ImuSampleStatus::kGood;
}

VectorNavParser::VectorNavParser() { buffer_.reserve(kReserve); }

void VectorNavParser::Append(const std::uint8_t* data, std::size_t size) {
  if (start_ > 0 && buffer_.size() + size > buffer_.capacity()) {  // the read bytes out of the way first
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), data, data + size);
}

void VectorNavParser::Drop(std::size_t count) {
  start_ += count;
  if (start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  }
}

bool VectorNavParser::Next(double* payload) {
  while (true) {
    const std::uint8_t* begin = buffer_.data() + start_;
    const std::size_t held = buffer_.size() - start_;
    const std::uint8_t* sync = static_cast<const std::uint8_t*>(std::memchr(begin, kSync, held));
    if (sync == nullptr) {
      discarded_bytes_ += static_cast<std::int64_t>(held);
      Drop(held);
      return false;
    }
    if (sync > begin) {
      discarded_bytes_ += sync - begin;
      Drop(static_cast<std::size_t>(sync - begin));
    }
    const std::uint8_t* packet = buffer_.data() + start_;
    const std::size_t available = buffer_.size() - start_;
    if (available < kHeaderSize) {
      return false;
    }
    const std::uint16_t fields = static_cast<std::uint16_t>(packet[2] | (packet[3] << 8));
    if (packet[1] != kCommonGroup || fields != kOutputFields) {
      // another output (or a sync value inside one): skip this byte
      ++unexpected_packets_;
      ++discarded_bytes_;
      Drop(1);
      continue;
    }
    if (available < kVectorNavPacketSize) {
      return false;
    }
    if (VectorNavCrc(packet + 1, kVectorNavPacketSize - 1) != 0) {
      ++crc_errors_;
      ++discarded_bytes_;
      Drop(1);
      continue;
    }
    for (int i = 0; i < kVectorNavPayloadSize; ++i) {
      float value = 0.0F;
      std::memcpy(&value, packet + kHeaderSize + 4 * i, sizeof(value));  // little-endian, as x86 and ARM
      payload[i] = static_cast<double>(value);
    }
    Drop(kVectorNavPacketSize);
    return true;
  }
}

int VectorNavParser::FeedNewest(const std::uint8_t* data, std::size_t size, double* payload) {
  if (size == 0 && buffer_.size() == start_) {  // nothing came, nothing held
    return 0;
  }
  Append(data, size);
  int packets = 0;
  while (Next(payload)) {
    ++packets;
  }
  return packets;
}

}  // namespace cheetah3
