// The pipelined exchange's tick of a running robot in locomotion, in one
// call (cheetah3.hardware.can_leg_hardware with pipelined=True, on frame
// sockets; MIT's SPIne exchange): the replies to the last round's frames
// taken (until their deadline; past it, as it is a period later, one read
// of what the buses hold), the motors still awaited counted as missed, the
// supervisor's checks and limit (safety_limits.hpp) on the controller's
// torques (torque only, at the known positions), the frames packed, the
// late replies read and the round sent (motor_bus_exchange.hpp); the motors
// whose frame went out are awaited until the reply budget has passed.
//
// A round that must not go out this way stops before its send and says
// why, for the host's tick to finish it its own way: a reply no motor could
// have sent (the supervisor trips, naming the joints), a check that faults
// (it trips, naming the fault), or a bus whose peers must be read again (a
// node came or went). The last round's replies are taken then all the same.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "cheetah3/motor_bus_exchange.hpp"
#include "cheetah3/motor_protocol.hpp"
#include "cheetah3/safety_limits.hpp"
#include "cheetah3/types.hpp"

namespace cheetah3 {

// Where the frame counters lie (CanCounterVector's fields: offsets into
// the motor replies' vector, where its `counters` field is).
struct FrameCounterLayout {
  int sent;
  int received;
  int send_errors;
  int corrupt_frames;
  int implausible_replies;
  int unknown_ids;
  int missed_replies;
  int late_replies;
  int dropped_frames;
};

// Where the fields of the tick's vectors lie (offsets, read from their
// layouts once): the IMU sample's orientation (ImuSampleVector), and of
// CanLegHardware's discrete state the joint encoders (JointEncoderVector)
// and MotorReplyVector (every count a double there); the measured torques
// and the reply ages are 12 on their own.
struct PipelinedRoundLayout {
  int imu_quaternion;  // w, x, y, z
  int encoder_positions;
  int encoder_velocities;
  int reply_time;
  int reply_deadline;  // 1: by when the awaited replies count as in time (s, CLOCK_MONOTONIC)
  int missed;          // exchanges in a row without a reply
  int implausible;     // replies not taken because no motor could have sent them
  int awaiting;        // 1: its frame went out last round, its reply not taken yet
  int size;            // of the MotorReplyVector
  FrameCounterLayout counters;
};

// Each motor's reply age: seconds from its last reply to `now`, at most
// 1000 (-inf, no reply yet: 1000).
void WriteReplyAges(double now, const double* reply_time, double* age);

// How the round reads and waits (as CanMotorTransport's collect and send).
struct RoundReading {
  int frames_per_pass;  // at most this many frames of a bus a receive pass
  int max_late_passes;  // passes past the deadline while the queues hold frames
  int late_frames;      // frames of a bus read as late replies before the send
  double reply_budget;  // s after the send by which this round's replies are in time
};

enum class RoundOutcome {
  kSent = 0,
  kImplausibleReply = 1,  // not sent: the supervisor trips on it
  kCommandFault = 2,      // not sent: `fault` says which
  kStalePeers = 3,        // not sent: a bus's peers to be read again first
};

struct PipelinedRoundReport {
  RoundOutcome outcome = RoundOutcome::kSent;
  CommandFault fault = CommandFault::kNone;
  ReceiveReport last_round;  // the replies to the last round's frames
  int missed = 0;            // motors whose reply to the last round did not come
  ReceiveReport late;        // replies of earlier rounds read just before the send
  SendReport send;
  // whether there is anything to log or to do besides the counts: a corrupt,
  // unknown or implausible reply, a failed read or send, a peer that refused
  bool trouble = false;
  std::vector<int> failed_joints;  // whose frame did not go out (empty unless send.failed)
  std::vector<int> failure_errno;  // the errno of each
};

class PipelinedRound {
 public:
  // The supervisor's limits and fault thresholds (max_missed consecutive
  // missed replies; max_tilt, rad), the motors' packer, how to read.
  PipelinedRound(SafetyLimitValues limits, double max_missed, double max_tilt, CommandFramePacker packer,
                 RoundReading reading, PipelinedRoundLayout layout);

  // One round on `exchange`'s buses: the controller's joint torques (N m,
  // 12), the IMU's sample (its tilt is checked), the discrete state's
  // encoders, measured torques, motor replies (their counters counted as
  // CanMotorTransport counts them) and reply ages, updated in place.
  PipelinedRoundReport Run(MotorBusExchange& exchange, const double* torques, const double* imu, double* encoders,
                           double* measured_torques, double* replies, double* reply_age) const;

  long replies_size() const { return layout_.size; }
  long imu_size() const { return layout_.imu_quaternion + 4; }

 private:
  SafetyLimitValues limits_;
  double max_missed_;
  double max_tilt_;
  CommandFramePacker packer_;
  RoundReading reading_;
  PipelinedRoundLayout layout_;
};

}  // namespace cheetah3
