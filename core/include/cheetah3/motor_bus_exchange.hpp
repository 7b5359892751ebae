// The host's side of the motor buses (cheetah3.hardware.can_transport): a
// motor's reply (MIT protocol, motor_protocol.hpp) decoded and turned into
// its joint's measurement, on any bus; and on frame sockets the whole round
// with no Python per frame: every motor's frame sent in SocketCAN's layout
// (struct can_frame: id, length, 3 pad bytes, 8 data bytes), a bus's frames
// of the round in one datagram (can_frame_datagram.hpp: one send, and one
// wake-up of each peer, per bus), and the replies queued on the sockets
// read and taken, a datagram of one frame or of several. A socket is a Unix
// datagram socket of a `unix_datagram` bus, whose frames go to each of its
// peers in turn (through a socket connected to each: unix_datagram_peer.hpp).
#pragma once

#include <poll.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cheetah3/motor_protocol.hpp"
#include "cheetah3/unix_datagram_folder.hpp"
#include "cheetah3/unix_datagram_peer.hpp"

namespace cheetah3 {

struct ExchangeMotor {
  int channel;          // index of its bus
  int can_id;           // its id on that bus
  double direction;     // +1 or -1
  double offset;        // rad, motor position at joint zero
  double transmission;  // motor output turns per joint turn
  MotorRanges ranges;
};

// What a send found, beyond the frames that went out.
struct SendReport {
  int failed = 0;                  // motors whose frame did not go out (status != 0)
  int dropped = 0;                 // frames a full peer queue lost (a bus's batch at a time)
  std::vector<std::string> gone;   // peers that refused (closed, or their process died)
  std::vector<int> gone_channels;  // the bus of each
};

// What a receive pass found.
struct ReceiveReport {
  int frames = 0;       // frames read
  int replies = 0;      // motors' replies taken
  int corrupt = 0;      // replies of a wrong length, or that did not decode
  int unknown = 0;      // replies from a motor id not on their bus
  int implausible = 0;  // replies no motor could have sent (ReplyOutcome::kImplausible)
  int failures = 0;     // reads that failed for another reason than an empty queue
  // the last of each kind, for one log line
  int corrupt_channel = -1;
  int unknown_channel = -1;
  int unknown_id = -1;
  int implausible_joint = -1;
  int failure_channel = -1;
  int failure_errno = 0;
};

// Where a joint's measurement is kept (joint side, 12 each).
struct JointMeasurementArrays {
  double* position;
  double* velocity;
  double* torque;
  double* reply_time;
  std::int64_t* missed;
  std::uint8_t* awaiting;     // 1: sent this round, no reply yet
  std::int64_t* implausible;  // replies not taken because no motor could have sent them
};

// The monotonic clock (CLOCK_MONOTONIC: Python's time.monotonic), s.
double MonotonicNow();

// kImplausible: a position that jumped from the motor's last reply by more
// than its fastest speed (its velocity range) allows in the time between
// (a corrupt or overflowed reply, as a board's unclamped firmware sends for
// a value beyond its range): not taken, and counted.
enum class ReplyOutcome { kTaken = 0, kCorrupt = 1, kUnknownMotor = 2, kImplausible = 3 };

class MotorBusExchange {
 public:
  // motors: in joint order; send_order: the joints in the order their
  // frames go out.
  MotorBusExchange(std::vector<ExchangeMotor> motors, std::vector<int> send_order, int num_channels, int host_id);
  // one owner of its peers' connections
  MotorBusExchange(const MotorBusExchange&) = delete;
  MotorBusExchange& operator=(const MotorBusExchange&) = delete;
  MotorBusExchange(MotorBusExchange&&) = default;
  MotorBusExchange& operator=(MotorBusExchange&&) = default;

  // The bus's socket (its replies are read there) and the paths of the
  // peers its frames go to (each connected to now, once), read from the
  // bus's `folder` when its modification time was `folder_version` (ns; an
  // empty folder: not watched, its peers always stale).
  void SetChannel(int channel, int fd, const std::vector<std::string>& peers, const std::string& folder = "",
                  std::int64_t folder_version = 0);

  // The channels whose peers may be out of date, to be read again and set
  // (SetChannel) before a send: their folder changed since (a node came or
  // went), or a peer refused a frame.
  std::vector<int> StaleChannels() const;

  // One frame per motor, in send order, each bus's in one datagram to each
  // of its peers: `frames` holds 8 bytes per joint (joint order); status[j]
  // is 0 when joint j's frame went to every live peer of its bus, else the
  // errno of the send that failed (the same for every joint of that bus).
  SendReport Send(const std::uint8_t* frames, int* status);

  // A reply to the host (its data, 6 to 8 bytes) from `channel`: the
  // motor's joint gets its measurement, reply_time = now, missed = 0 and
  // awaiting = 0; or the reply is corrupt (length, decoding), from a motor
  // id not on that bus, or implausible (its joint's implausible count + 1).
  ReplyOutcome TakeReply(int channel, const std::uint8_t* data, std::size_t length, double now,
                         const JointMeasurementArrays& measurements) const;

  // Reads the datagrams queued on each bus until at least `max_frames`
  // frames are read from it (a datagram's frames all taken) or none is
  // left, and takes the replies.
  ReceiveReport Receive(int max_frames, double now, const JointMeasurementArrays& measurements) const;

  // Receive passes of at most `frames_per_pass` frames a bus, each at the
  // monotonic clock's time (CLOCK_MONOTONIC: Python's time.monotonic),
  // until no joint awaits a reply or the clock passes `deadline`, asleep on
  // the sockets between passes that found nothing (a millisecond at most at
  // a time). A reply queued by the deadline came in time, however long
  // reading the queues takes: past the deadline they are read on while they
  // hold frames, for at most `max_late_passes` passes. The passes' counts
  // summed, the last of each kind kept.
  ReceiveReport Collect(double deadline, int frames_per_pass, int max_late_passes,
                        const JointMeasurementArrays& measurements) const;

 private:
  // One frame read from `channel` (SocketCAN's layout): a reply to the
  // host taken, its outcome counted in `report`; any other frame skipped.
  void TakeFrame(int channel, const std::uint8_t* frame, double now, const JointMeasurementArrays& measurements,
                 ReceiveReport& report) const;

  struct Channel {
    int fd = -1;
    std::vector<std::string> peers;
    std::vector<UnixDatagramPeer> connections;  // to the peers
    UnixDatagramFolder folder;                  // where the peers were read
    bool refused = false;                       // a peer refused a frame since they were set
  };

  std::vector<ExchangeMotor> motors_;
  std::vector<int> send_order_;
  std::vector<std::vector<int>> channel_joints_;  // per channel, its joints in send order
  std::vector<std::uint8_t> batch_;               // a bus's frames of a round, as sent
  std::vector<Channel> channels_;
  mutable std::vector<pollfd> poll_set_;  // the channels' sockets, for Collect's ppoll (which writes their revents)
  std::vector<std::vector<int>> joint_of_id_;  // per channel, CAN id -> joint (-1: none)
  int host_id_;
};

}  // namespace cheetah3
