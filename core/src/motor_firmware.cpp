#include "cheetah3/motor_firmware.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "cheetah3/can_frame_datagram.hpp"
#include "cheetah3/unix_datagram_address.hpp"

namespace cheetah3 {
namespace {

constexpr std::uint32_t kErrorFlag = 0x20000000U;
constexpr std::uint32_t kRemoteFlag = 0x40000000U;
constexpr std::uint32_t kExtendedMask = 0x1FFFFFFFU;
constexpr int kMaxCanId = 2048;

bool Is(const std::uint8_t* data, std::size_t size, const CommandFrame& special) {
  return size == special.size() && std::memcmp(data, special.data(), special.size()) == 0;
}

}  // namespace

double FirmwareTorque(const double* state, const MotorRanges& ranges, double now) {
  if (state[kMotorMode] == 0.0 || now - state[kLastCommandTime] > state[kWatchdogTimeout]) {
    return 0.0;
  }
  const double position = state[kShaftPosition] - state[kZeroOffset];
  const double tau = state[kCommandKp] * (state[kCommandPosition] - position) +
                     state[kCommandKd] * (state[kCommandVelocity] - state[kShaftVelocity]) + state[kCommandTorque];
  return std::min(std::max(tau, ranges.torque.low), ranges.torque.high);
}

ReplyFrame FirmwareReceive(double* state, int can_id, const MotorRanges& ranges, const std::uint8_t* data,
                           std::size_t size, double now) {
  const ReplyFrame reply = PackReply(can_id, state[kShaftPosition] - state[kZeroOffset], state[kShaftVelocity],
                                     FirmwareTorque(state, ranges, now), ranges);
  state[kFramesReceived] += 1.0;
  if (Is(data, size, kEnterMotorMode)) {
    state[kMotorMode] = 1.0;
  } else if (Is(data, size, kExitMotorMode)) {
    state[kMotorMode] = 0.0;
    std::fill(state + kCommandPosition, state + kCommandTorque + 1, 0.0);
  } else if (Is(data, size, kZeroPosition)) {
    if (state[kMotorMode] == 0.0) {
      state[kZeroOffset] = state[kShaftPosition];
    }
  } else {
    try {
      const MotorCommand command = UnpackCommand(data, size, ranges);
      state[kCommandPosition] = command.position;
      state[kCommandVelocity] = command.velocity;
      state[kCommandKp] = command.kp;
      state[kCommandKd] = command.kd;
      state[kCommandTorque] = command.torque;
      state[kLastCommandTime] = now;
    } catch (const ProtocolError&) {
      // the firmware ignores frames it cannot parse
    }
  }
  return reply;
}

MotorBoardService::MotorBoardService(std::vector<int> can_ids, std::vector<MotorRanges> ranges, int host_id)
    : can_ids_(std::move(can_ids)), ranges_(std::move(ranges)), motor_of_id_(kMaxCanId, -1), host_id_(host_id) {
  if (can_ids_.size() != ranges_.size()) {
    throw std::invalid_argument("MotorBoardService: one set of ranges per motor");
  }
  for (std::size_t m = 0; m < can_ids_.size(); ++m) {
    if (can_ids_[m] < 0 || can_ids_[m] >= kMaxCanId) {
      throw std::invalid_argument("MotorBoardService: a CAN id is out of range");
    }
    motor_of_id_[static_cast<std::size_t>(can_ids_[m])] = static_cast<int>(m);
  }
}

BoardServiceReport MotorBoardService::Service(int fd, const std::vector<std::string>& peers, double* states,
                                              double now) const {
  BoardServiceReport report;
  std::vector<sockaddr_un> addresses;
  for (const std::string& peer : peers) {
    addresses.push_back(UnixDatagramAddress(peer));
  }
  std::vector<bool> is_gone(peers.size(), false);
  std::uint8_t datagram[kMaxDatagramSize];
  std::uint8_t replies[kMaxDatagramSize] = {};  // the replies to one datagram's frames, sent as one
  const std::uint32_t host = static_cast<std::uint32_t>(host_id_);
  while (true) {
    // MSG_TRUNC: the datagram's own size, should it not fit
    const ssize_t size = recv(fd, datagram, sizeof(datagram), MSG_DONTWAIT | MSG_TRUNC);
    if (size < 0) {
      break;  // nothing queued (or a socket that fails: the host then misses the replies)
    }
    std::size_t frame_size = 0;
    const std::size_t count = FramesInDatagram(static_cast<std::size_t>(size), frame_size);
    std::size_t answered = 0;
    for (std::size_t f = 0; f < count; ++f) {
      const std::uint8_t* frame = datagram + f * frame_size;
      std::uint32_t id = 0;
      std::memcpy(&id, frame, sizeof(id));
      if ((id & (kErrorFlag | kRemoteFlag)) != 0 || (id & kExtendedMask) >= static_cast<std::uint32_t>(kMaxCanId)) {
        continue;
      }
      const int motor = motor_of_id_[id & kExtendedMask];
      if (motor < 0) {
        continue;
      }
      const std::size_t length = std::min<std::size_t>(frame[4], frame_size - 8);
      const std::size_t m = static_cast<std::size_t>(motor);
      const ReplyFrame reply =
          FirmwareReceive(states + m * kMotorStateSize, can_ids_[m], ranges_[m], frame + 8, length, now);
      std::uint8_t* reply_frame = replies + answered * kClassicFrameSize;
      std::memcpy(reply_frame, &host, sizeof(host));  // native byte order, as the kernel's struct can_frame
      reply_frame[4] = static_cast<std::uint8_t>(reply.size());
      std::memcpy(reply_frame + 8, reply.data(), reply.size());
      ++answered;
    }
    if (answered == 0) {
      continue;
    }
    report.answered += static_cast<int>(answered);
    for (std::size_t p = 0; p < addresses.size(); ++p) {
      if (is_gone[p] || sendto(fd, replies, answered * kClassicFrameSize, MSG_DONTWAIT,
                               reinterpret_cast<const sockaddr*>(&addresses[p]), sizeof(sockaddr_un)) >= 0) {
        continue;
      }
      const int error = errno;
      if (error == ECONNREFUSED || error == ENOENT) {
        is_gone[p] = true;
        report.gone.push_back(peers[p]);
      } else {
        report.dropped += static_cast<int>(answered);  // a full queue (or another failure) loses them, as on a CAN bus
      }
    }
  }
  return report;
}

void MotorBoardService::Torques(const double* states, double now, double* torques) const {
  for (std::size_t m = 0; m < can_ids_.size(); ++m) {
    torques[m] = FirmwareTorque(states + m * kMotorStateSize, ranges_[m], now);
  }
}

}  // namespace cheetah3
