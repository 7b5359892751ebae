// The emulated motor boards (cheetah3.hardware.motor_emulator): the MIT /
// Ben Katz motor-controller firmware's answer to a frame, and the boards of
// one bus answering every frame queued on its frame socket (a Unix datagram
// socket of a `unix_datagram` bus, in SocketCAN's layout) with no Python per
// frame. A motor's state is one row of kMotorStateSize doubles, which
// Python's EmulatedMotor reads and writes as its fields.
#pragma once

#include <sys/un.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cheetah3/motor_protocol.hpp"

namespace cheetah3 {

// Where each of a motor's fields lies in its state row.
enum MotorStateEntry {
  kShaftPosition = 0,  // rad, its output shaft (before the zero offset)
  kShaftVelocity,      // rad/s
  kMotorMode,          // 1 in motor mode, 0 in the menu
  kCommandPosition,    // the stored command: position, velocity, kp, kd, torque
  kCommandVelocity,
  kCommandKp,
  kCommandKd,
  kCommandTorque,
  kLastCommandTime,  // s, of the last normal command
  kZeroOffset,       // rad
  kFramesReceived,
  kWatchdogTimeout,  // s without a normal command before it goes limp
  kMotorStateSize,
};

// The torque the motor applies at `now` (N m): its stored command's law
// tau = kp (p_des - p) + kd (v_des - v) + tau_ff clamped to its torque
// range; 0 in the menu or past the watchdog.
double FirmwareTorque(const double* state, const MotorRanges& ranges, double now);

// Handles one frame at `now` as the firmware does and returns its reply,
// the state before the frame: 0xFC enters motor mode, 0xFD leaves it (and
// clears the command), 0xFE zeroes the position in the menu only; any other
// frame that decodes is the new command; one that does not is ignored.
ReplyFrame FirmwareReceive(double* state, int can_id, const MotorRanges& ranges, const std::uint8_t* data,
                           std::size_t size, double now);

// What a board service found.
struct BoardServiceReport {
  int answered = 0;               // frames answered
  int dropped = 0;                // replies a full peer queue lost
  std::vector<std::string> gone;  // peers that refused (closed, or their process died)
};

// The motors of one bus on its frame socket.
class MotorBoardService {
 public:
  MotorBoardService(std::vector<int> can_ids, std::vector<MotorRanges> ranges, int host_id);

  // Answers every frame queued on socket `fd` addressed to one of the
  // motors (states: a row per motor, in the order given), the replies to a
  // datagram's frames sent to every peer as frames from host_id in one
  // datagram (can_frame_datagram.hpp); the rest is skipped.
  BoardServiceReport Service(int fd, const std::vector<std::string>& peers, double* states, double now) const;

  // Every motor's torque at `now` (N m), into `torques`.
  void Torques(const double* states, double now, double* torques) const;

  std::size_t size() const { return can_ids_.size(); }

 private:
  std::vector<int> can_ids_;
  std::vector<MotorRanges> ranges_;
  std::vector<int> motor_of_id_;  // CAN id -> motor (-1: none)
  int host_id_;
};

}  // namespace cheetah3
