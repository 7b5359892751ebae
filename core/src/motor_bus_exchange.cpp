#include "cheetah3/motor_bus_exchange.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "cheetah3/can_frame_datagram.hpp"

namespace cheetah3 {
namespace {

// s: the least time a plausible reply may have moved over since the last
// (several control periods: replies queued late are read back to back)
constexpr double kReplyIntervalFloor = 0.005;

constexpr std::uint32_t kErrorFlag = 0x20000000U;
constexpr std::uint32_t kExtendedMask = 0x1FFFFFFFU;
constexpr int kMaxCanId = 2048;

bool AnyAwaiting(const JointMeasurementArrays& measurements, std::size_t joints) {
  return std::any_of(measurements.awaiting, measurements.awaiting + joints, [](std::uint8_t a) { return a != 0; });
}

// `pass`'s counts added to `total`, its last of each kind kept
void Accumulate(ReceiveReport& total, const ReceiveReport& pass) {
  total.frames += pass.frames;
  total.replies += pass.replies;
  if (pass.corrupt > 0) {
    total.corrupt += pass.corrupt;
    total.corrupt_channel = pass.corrupt_channel;
  }
  if (pass.unknown > 0) {
    total.unknown += pass.unknown;
    total.unknown_channel = pass.unknown_channel;
    total.unknown_id = pass.unknown_id;
  }
  if (pass.implausible > 0) {
    total.implausible += pass.implausible;
    total.implausible_joint = pass.implausible_joint;
  }
  if (pass.failures > 0) {
    total.failures += pass.failures;
    total.failure_channel = pass.failure_channel;
    total.failure_errno = pass.failure_errno;
  }
}

}  // namespace

double MonotonicNow() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

MotorBusExchange::MotorBusExchange(std::vector<ExchangeMotor> motors, std::vector<int> send_order, int num_channels,
                                   int host_id)
    : motors_(std::move(motors)),
      send_order_(std::move(send_order)),
      channel_joints_(static_cast<std::size_t>(num_channels)),
      channels_(static_cast<std::size_t>(num_channels)),
      poll_set_(static_cast<std::size_t>(num_channels), pollfd{-1, POLLIN, 0}),
      joint_of_id_(static_cast<std::size_t>(num_channels), std::vector<int>(kMaxCanId, -1)),
      host_id_(host_id) {
  for (std::size_t j = 0; j < motors_.size(); ++j) {
    const ExchangeMotor& motor = motors_[j];
    if (motor.channel < 0 || motor.channel >= num_channels || motor.can_id < 0 || motor.can_id >= kMaxCanId) {
      throw std::invalid_argument("MotorBusExchange: a motor's channel or CAN id is out of range");
    }
    joint_of_id_[static_cast<std::size_t>(motor.channel)][static_cast<std::size_t>(motor.can_id)] = static_cast<int>(j);
  }
  for (const int joint : send_order_) {
    if (joint < 0 || joint >= static_cast<int>(motors_.size())) {
      throw std::invalid_argument("MotorBusExchange: the send order names a joint that is not there");
    }
    std::vector<int>& on_bus =
        channel_joints_[static_cast<std::size_t>(motors_[static_cast<std::size_t>(joint)].channel)];
    on_bus.push_back(joint);
    if (on_bus.size() > kMaxFramesPerDatagram) {
      throw std::invalid_argument("MotorBusExchange: more motors on a bus than one datagram carries");
    }
  }
  batch_.reserve(kMaxDatagramSize);
}

void MotorBusExchange::SetChannel(int channel, int fd, const std::vector<std::string>& peers, const std::string& folder,
                                  std::int64_t folder_version) {
  if (channel < 0 || channel >= static_cast<int>(channels_.size())) {
    throw std::invalid_argument("MotorBusExchange: no such channel");
  }
  Channel& bus = channels_[static_cast<std::size_t>(channel)];
  bus.fd = fd;
  poll_set_[static_cast<std::size_t>(channel)].fd = fd;
  bus.peers = peers;
  bus.connections.clear();
  for (const std::string& peer : peers) {
    bus.connections.emplace_back(peer);
  }
  bus.folder = folder.empty() ? UnixDatagramFolder() : UnixDatagramFolder(folder, folder_version);
  bus.refused = false;
}

std::vector<int> MotorBusExchange::StaleChannels() const {
  std::vector<int> stale;
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    if (channels_[c].refused || channels_[c].folder.Changed()) {
      stale.push_back(static_cast<int>(c));
    }
  }
  return stale;
}

SendReport MotorBusExchange::Send(const std::uint8_t* frames, int* status) {
  SendReport report;
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const std::vector<int>& joints = channel_joints_[c];
    if (joints.empty()) {
      continue;
    }
    batch_.assign(joints.size() * kClassicFrameSize, 0);
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const int joint = joints[i];
      std::uint8_t* frame = batch_.data() + i * kClassicFrameSize;
      const std::uint32_t id = static_cast<std::uint32_t>(motors_[static_cast<std::size_t>(joint)].can_id);
      std::memcpy(frame, &id, sizeof(id));  // native byte order, as the kernel's struct can_frame
      frame[4] = 8;
      std::memcpy(frame + 8, frames + 8 * joint, 8);
      status[joint] = 0;
    }
    Channel& channel = channels_[c];
    int failure = 0;  // the errno of the first send that failed, for every joint of the bus
    for (std::size_t p = 0; p < channel.connections.size(); ++p) {
      const int error = channel.connections[p].Send(batch_.data(), batch_.size());
      if (error == 0) {
        continue;
      }
      if (error == EAGAIN || error == ENOBUFS) {
        report.dropped += static_cast<int>(joints.size());  // a full queue loses them, as a full CAN receive FIFO does
      } else if (error == ECONNREFUSED || error == ENOENT) {
        report.gone.push_back(channel.peers[p]);
        report.gone_channels.push_back(static_cast<int>(c));
        channel.refused = true;
      } else if (failure == 0) {
        failure = error;
      }
    }
    if (failure != 0) {
      for (const int joint : joints) {
        status[joint] = failure;
      }
      report.failed += static_cast<int>(joints.size());
    }
  }
  return report;
}

ReplyOutcome MotorBusExchange::TakeReply(int channel, const std::uint8_t* data, std::size_t length, double now,
                                         const JointMeasurementArrays& measurements) const {
  if (channel < 0 || channel >= static_cast<int>(channels_.size())) {
    throw std::invalid_argument("MotorBusExchange: no such channel");
  }
  if (length < 6 || length > 8) {
    return ReplyOutcome::kCorrupt;
  }
  const int joint = joint_of_id_[static_cast<std::size_t>(channel)][data[0]];
  if (joint < 0) {
    return ReplyOutcome::kUnknownMotor;
  }
  const ExchangeMotor& motor = motors_[static_cast<std::size_t>(joint)];
  MotorReply reply{};
  try {
    reply = UnpackReply(data, length, motor.ranges);
  } catch (const ProtocolError&) {
    return ReplyOutcome::kCorrupt;
  }
  const double n = motor.transmission;
  const double last_position = measurements.position[joint];
  const double last_time = measurements.reply_time[joint];
  if (std::isfinite(last_position) && std::isfinite(last_time)) {
    // at the motor side: the fastest it can turn over the time since its
    // last reply, and a few steps of quantisation
    const double fastest = std::max(std::abs(motor.ranges.velocity.low), std::abs(motor.ranges.velocity.high));
    const double step = (motor.ranges.position.high - motor.ranges.position.low) / ((1u << kPositionBits) - 1u);
    const double jump = std::abs(reply.position - (motor.direction * last_position * n + motor.offset));
    // the host's receive times say little of when the motor sampled: a
    // late reply and the next round's are read back to back; so at least
    // kReplyIntervalFloor of motion is allowed
    if (jump > 1.5 * fastest * std::max(now - last_time, kReplyIntervalFloor) + 4.0 * step) {
      ++measurements.implausible[joint];
      return ReplyOutcome::kImplausible;
    }
  }
  measurements.position[joint] = motor.direction * (reply.position - motor.offset) / n;
  measurements.velocity[joint] = motor.direction * reply.velocity / n;
  measurements.torque[joint] = motor.direction * reply.torque * n;
  measurements.reply_time[joint] = now;
  measurements.missed[joint] = 0;
  measurements.awaiting[joint] = 0;
  return ReplyOutcome::kTaken;
}

ReceiveReport MotorBusExchange::Receive(int max_frames, double now, const JointMeasurementArrays& measurements) const {
  ReceiveReport report;
  std::uint8_t datagram[kMaxDatagramSize];
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    for (int read = 0; read < max_frames;) {
      // MSG_TRUNC: the datagram's own size, should it not fit
      const ssize_t size = recv(channels_[c].fd, datagram, sizeof(datagram), MSG_DONTWAIT | MSG_TRUNC);
      if (size < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK) {
          ++report.failures;
          report.failure_channel = static_cast<int>(c);
          report.failure_errno = errno;
        }
        break;
      }
      std::size_t frame_size = 0;
      const std::size_t count = FramesInDatagram(static_cast<std::size_t>(size), frame_size);
      if (count == 0) {
        ++read;
        ++report.frames;
        ++report.failures;
        report.failure_channel = static_cast<int>(c);
        report.failure_errno = EMSGSIZE;
        continue;
      }
      read += static_cast<int>(count);
      report.frames += static_cast<int>(count);
      for (std::size_t f = 0; f < count; ++f) {
        TakeFrame(static_cast<int>(c), datagram + f * frame_size, now, measurements, report);
      }
    }
  }
  return report;
}

void MotorBusExchange::TakeFrame(int channel, const std::uint8_t* frame, double now,
                                 const JointMeasurementArrays& measurements, ReceiveReport& report) const {
  std::uint32_t id = 0;
  std::memcpy(&id, frame, sizeof(id));
  if ((id & kErrorFlag) != 0 || static_cast<int>(id & kExtendedMask) != host_id_) {
    return;  // not a reply to the host
  }
  const std::uint8_t* data = frame + 8;
  switch (TakeReply(channel, data, frame[4], now, measurements)) {
    case ReplyOutcome::kTaken:
      ++report.replies;
      break;
    case ReplyOutcome::kCorrupt:
      ++report.corrupt;
      report.corrupt_channel = channel;
      break;
    case ReplyOutcome::kUnknownMotor:
      ++report.unknown;
      report.unknown_channel = channel;
      report.unknown_id = data[0];
      break;
    case ReplyOutcome::kImplausible:
      ++report.implausible;
      report.implausible_joint = joint_of_id_[static_cast<std::size_t>(channel)][data[0]];
      break;
  }
}

ReceiveReport MotorBusExchange::Collect(double deadline, int frames_per_pass, int max_late_passes,
                                        const JointMeasurementArrays& measurements) const {
  ReceiveReport total;
  int late_passes = 0;
  while (AnyAwaiting(measurements, motors_.size())) {
    const ReceiveReport pass = Receive(frames_per_pass, MonotonicNow(), measurements);
    Accumulate(total, pass);
    const double now = MonotonicNow();
    if (now >= deadline) {
      ++late_passes;
      if (pass.frames == 0 || late_passes > max_late_passes) {
        break;
      }
    } else if (pass.frames == 0) {  // asleep until a bus has a frame, or the deadline
      const double wait = std::min(deadline - now, 1e-3);
      timespec timeout{};
      timeout.tv_nsec = static_cast<long>(wait * 1e9);
      ppoll(poll_set_.data(), poll_set_.size(), &timeout, nullptr);
    }
  }
  return total;
}

}  // namespace cheetah3
