#include "cheetah3/pipelined_round.hpp"

#include <cmath>
#include <cstdint>
#include <utility>

namespace cheetah3 {
namespace {

// a receive report's counts into the frame counters (`late`: the replies
// were read past their round, before the next send); whether it holds
// anything to log
bool CountReceived(const ReceiveReport& report, bool late, const FrameCounterLayout& at, double* counters) {
  counters[at.received] += report.replies;
  counters[at.corrupt_frames] += report.corrupt;
  counters[at.unknown_ids] += report.unknown;
  counters[at.implausible_replies] += report.implausible;
  if (late) {
    counters[at.late_replies] += report.replies;
  }
  return report.corrupt > 0 || report.unknown > 0 || report.implausible > 0 || report.failures > 0;
}

}  // namespace

void WriteReplyAges(double now, const double* reply_time, double* age) {
  for (int j = 0; j < kNumJoints; ++j) {
    age[j] = std::fmin(now - reply_time[j], 1e3);
  }
}

PipelinedRound::PipelinedRound(SafetyLimitValues limits, double max_missed, double max_tilt, CommandFramePacker packer,
                               RoundReading reading, PipelinedRoundLayout layout)
    : limits_(std::move(limits)),
      max_missed_(max_missed),
      max_tilt_(max_tilt),
      packer_(std::move(packer)),
      reading_(reading),
      layout_(layout) {}

PipelinedRoundReport PipelinedRound::Run(MotorBusExchange& exchange, const double* torques, const double* imu,
                                         double* encoders, double* measured_torques, double* replies,
                                         double* reply_age) const {
  PipelinedRoundReport report;
  const FrameCounterLayout& at = layout_.counters;
  double* const counters = replies;  // the counters' offsets are into the replies' vector
  double* const state_missed = replies + layout_.missed;
  double* const state_implausible = replies + layout_.implausible;
  double* const state_awaiting = replies + layout_.awaiting;
  // the exchange counts in integers, the state in doubles
  std::array<std::int64_t, kNumJoints> missed{};
  std::array<std::int64_t, kNumJoints> implausible{};
  std::array<std::uint8_t, kNumJoints> awaiting{};
  for (int j = 0; j < kNumJoints; ++j) {
    missed[j] = static_cast<std::int64_t>(state_missed[j]);
    implausible[j] = static_cast<std::int64_t>(state_implausible[j]);
    awaiting[j] = state_awaiting[j] != 0.0 ? 1 : 0;
  }
  double* const position = encoders + layout_.encoder_positions;
  double* const velocity = encoders + layout_.encoder_velocities;
  const JointMeasurementArrays measurements{
      position,      velocity,        measured_torques,  replies + layout_.reply_time,
      missed.data(), awaiting.data(), implausible.data()};
  const auto store = [&] {
    for (int j = 0; j < kNumJoints; ++j) {
      state_missed[j] = static_cast<double>(missed[j]);
      state_implausible[j] = static_cast<double>(implausible[j]);
      state_awaiting[j] = static_cast<double>(awaiting[j]);
    }
    WriteReplyAges(MonotonicNow(), replies + layout_.reply_time, reply_age);
  };

  // the last round's replies; a motor still awaited missed it
  report.last_round = exchange.Collect(replies[layout_.reply_deadline], reading_.frames_per_pass,
                                       reading_.max_late_passes, measurements);
  report.trouble = CountReceived(report.last_round, false, at, counters);
  bool any_implausible = false;
  for (int j = 0; j < kNumJoints; ++j) {
    if (awaiting[j] != 0) {
      ++missed[j];
      ++report.missed;
      awaiting[j] = 0;
    }
    any_implausible = any_implausible || implausible[j] != 0;
  }
  counters[at.missed_replies] += report.missed;
  if (any_implausible) {
    store();
    report.outcome = RoundOutcome::kImplausibleReply;
    return report;
  }

  // the supervisor's checks and limit on a torque-only command
  JointCommandVectors desired{JointVector::Zero(), JointVector::Zero(), JointVector::Zero(), JointVector::Zero(),
                              JointVector::Zero()};
  const Eigen::Map<const JointVector> q(position);
  const Eigen::Map<const JointVector> qd(velocity);
  for (int j = 0; j < kNumJoints; ++j) {
    desired.position[j] = std::isfinite(position[j]) ? position[j] : 0.0;  // a motor not heard from: 0
    desired.torque[j] = torques[j];
  }
  JointVector missed_vector;
  for (int j = 0; j < kNumJoints; ++j) {
    missed_vector[j] = static_cast<double>(missed[j]);
  }
  const auto [roll, pitch] = ImuRollPitch(imu + layout_.imu_quaternion);
  report.fault = FirstCommandFault(missed_vector, max_missed_, roll, pitch, max_tilt_, q, qd, desired);
  if (report.fault != CommandFault::kNone) {
    store();
    report.outcome = RoundOutcome::kCommandFault;
    return report;
  }
  const JointCommandVectors limited = LimitJointCommands(limits_, desired, q, qd);
  std::uint8_t frames[8 * kNumJoints];
  packer_.Pack(limited.position.data(), limited.velocity.data(), limited.kp.data(), limited.kd.data(),
               limited.torque.data(), frames);
  if (!exchange.StaleChannels().empty()) {
    store();
    report.outcome = RoundOutcome::kStalePeers;
    return report;
  }

  // the late replies, then the round out; the motors it reached awaited
  report.late = exchange.Receive(reading_.late_frames, MonotonicNow(), measurements);
  report.trouble = CountReceived(report.late, true, at, counters) || report.trouble;
  std::array<int, kNumJoints> status{};
  report.send = exchange.Send(frames, status.data());
  counters[at.sent] += kNumJoints - report.send.failed;
  counters[at.dropped_frames] += report.send.dropped;
  for (int j = 0; j < kNumJoints; ++j) {
    awaiting[j] = status[j] == 0 ? 1 : 0;
    if (status[j] != 0) {  // no frame out, so no reply this round
      counters[at.send_errors] += 1;
      ++missed[j];
      report.failed_joints.push_back(j);
      report.failure_errno.push_back(status[j]);
    }
  }
  report.trouble = report.trouble || report.send.failed > 0 || !report.send.gone.empty();
  replies[layout_.reply_deadline] = MonotonicNow() + reading_.reply_budget;
  store();
  return report;
}

}  // namespace cheetah3
