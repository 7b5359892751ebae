#include <nanobind/stl/map.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "cheetah3/motor_bus_exchange.hpp"
#include "cheetah3/motor_firmware.hpp"
#include "cheetah3/motor_protocol.hpp"
#include "cheetah3/pipelined_round.hpp"
#include "cheetah3/safety_limits.hpp"
#include "cheetah3/vectornav_packet.hpp"

namespace cheetah3::bindings {
namespace {

// `map[name]`, or a ValueError naming what is missing from `what`
template <typename Value>
Value Entry(const std::map<std::string, Value>& map, const char* name, const char* what) {
  const auto found = map.find(name);
  if (found == map.end()) {
    throw nb::value_error((std::string(what) + ": no '" + name + "'").c_str());
  }
  return found->second;
}

nb::bytes Bytes(const std::uint8_t* data, std::size_t size) {
  return nb::bytes(reinterpret_cast<const char*>(data), size);
}

JointCommandVectors ReadCommands(const InArray& position, const InArray& velocity, const InArray& kp, const InArray& kd,
                                 const InArray& torque) {
  return {Read<JointVector>(position, "position"), Read<JointVector>(velocity, "velocity"), Read<JointVector>(kp, "kp"),
          Read<JointVector>(kd, "kd"), Read<JointVector>(torque, "torque")};
}

void BindSafetyLimits(nb::module_& m) {
  nb::class_<SafetyLimitValues>(m, "JointCommandLimiter",
                                "The safety supervisor's limits on the joint commands it lets through.")
      .def(
          "__init__",
          [](SafetyLimitValues* self, const InArray& torque, const InArray& position_lower,
             const InArray& position_upper, const InArray& velocity, double soft_stop_margin, double soft_stop_kp,
             double soft_stop_kd) {
            new (self) SafetyLimitValues{Read<JointVector>(torque, "torque"),
                                         Read<JointVector>(position_lower, "position_lower"),
                                         Read<JointVector>(position_upper, "position_upper"),
                                         Read<JointVector>(velocity, "velocity"),
                                         soft_stop_margin,
                                         soft_stop_kp,
                                         soft_stop_kd};
          },
          nb::arg("torque"), nb::arg("position_lower"), nb::arg("position_upper"), nb::arg("velocity"),
          nb::arg("soft_stop_margin"), nb::arg("soft_stop_kp"), nb::arg("soft_stop_kd"))
      .def(
          "limit",
          [](const SafetyLimitValues& self, const InArray& position, const InArray& velocity, const InArray& kp,
             const InArray& kd, const InArray& torque, const InArray& q, const InArray& qd) {
            const JointCommandVectors limited =
                LimitJointCommands(self, ReadCommands(position, velocity, kp, kd, torque), Read<JointVector>(q, "q"),
                                   Read<JointVector>(qd, "qd"));
            return nb::make_tuple(ToNumpy(limited.position, {kNumJoints}), ToNumpy(limited.velocity, {kNumJoints}),
                                  ToNumpy(limited.kp, {kNumJoints}), ToNumpy(limited.kd, {kNumJoints}),
                                  ToNumpy(limited.torque, {kNumJoints}));
          },
          nb::arg("position"), nb::arg("velocity"), nb::arg("kp"), nb::arg("kd"), nb::arg("torque"), nb::arg("q"),
          nb::arg("qd"),
          "The command limited for joints measured at q, qd: (position, velocity, kp, kd, torque), 12 each.")
      .def(
          "check_and_limit",
          [](const SafetyLimitValues& self, const InArray& missed, double max_missed, double roll, double pitch,
             double max_tilt, const InArray& q, const InArray& qd, const InArray& position, const InArray& velocity,
             const InArray& kp, const InArray& kd, const InArray& torque) -> nb::object {
            const JointCommandVectors desired = ReadCommands(position, velocity, kp, kd, torque);
            const JointVector measured_q = Read<JointVector>(q, "q");
            const JointVector measured_qd = Read<JointVector>(qd, "qd");
            const CommandFault fault = FirstCommandFault(Read<JointVector>(missed, "missed"), max_missed, roll, pitch,
                                                         max_tilt, measured_q, measured_qd, desired);
            if (fault != CommandFault::kNone) {
              return nb::int_(static_cast<int>(fault));
            }
            const JointCommandVectors limited = LimitJointCommands(self, desired, measured_q, measured_qd);
            return nb::make_tuple(ToNumpy(limited.position, {kNumJoints}), ToNumpy(limited.velocity, {kNumJoints}),
                                  ToNumpy(limited.kp, {kNumJoints}), ToNumpy(limited.kd, {kNumJoints}),
                                  ToNumpy(limited.torque, {kNumJoints}));
          },
          nb::arg("missed"), nb::arg("max_missed"), nb::arg("roll"), nb::arg("pitch"), nb::arg("max_tilt"),
          nb::arg("q"), nb::arg("qd"), nb::arg("position"), nb::arg("velocity"), nb::arg("kp"), nb::arg("kd"),
          nb::arg("torque"),
          "A running supervisor's tick in one call: first_command_fault's code when there is a fault, else the "
          "command limited (limit's 5-tuple).")
      .def(
          "check_limit_and_pack",
          [](const SafetyLimitValues& self, const CommandFramePacker& packer, const InArray& missed, double max_missed,
             const InArray& quaternion, double max_tilt, const InArray& q, const InArray& qd, const InArray& position,
             const InArray& velocity, const InArray& kp, const InArray& kd, const InArray& torque) -> nb::object {
            CheckSize(quaternion.size(), 4, "quaternion");
            CheckSize(static_cast<std::size_t>(packer.size()), kNumJoints, "packer's motors");
            const JointCommandVectors desired = ReadCommands(position, velocity, kp, kd, torque);
            const JointVector measured_q = Read<JointVector>(q, "q");
            const JointVector measured_qd = Read<JointVector>(qd, "qd");
            const auto [roll, pitch] = ImuRollPitch(quaternion.data());
            if (FirstCommandFault(Read<JointVector>(missed, "missed"), max_missed, roll, pitch, max_tilt, measured_q,
                                  measured_qd, desired) != CommandFault::kNone) {
              return nb::none();
            }
            const JointCommandVectors limited = LimitJointCommands(self, desired, measured_q, measured_qd);
            std::uint8_t frames[8 * kNumJoints];
            packer.Pack(limited.position.data(), limited.velocity.data(), limited.kp.data(), limited.kd.data(),
                        limited.torque.data(), frames);
            return Bytes(frames, sizeof(frames));
          },
          nb::arg("packer"), nb::arg("missed"), nb::arg("max_missed"), nb::arg("quaternion"), nb::arg("max_tilt"),
          nb::arg("q"), nb::arg("qd"), nb::arg("position"), nb::arg("velocity"), nb::arg("kp"), nb::arg("kd"),
          nb::arg("torque"),
          "A running supervisor's tick when nothing faults, in one call: check_and_limit's checks (the tilt of "
          "the IMU's orientation quaternion, imu_roll_pitch's), the command limited and packed by `packer` (a "
          "CommandFramePacker of the 12 motors): 8 bytes per joint; None when a check faults.");
  m.def("roll_pitch_from_quaternion", &RollPitchFromQuaternion, nb::arg("w"), nb::arg("x"), nb::arg("y"), nb::arg("z"),
        "The roll and pitch (rad) of eq. 8 (Z-Y-X) of a quaternion, normalised first.");
  m.def(
      "imu_roll_pitch",
      [](const InArray& quaternion) {
        CheckSize(quaternion.size(), 4, "quaternion");
        return ImuRollPitch(quaternion.data());
      },
      nb::arg("quaternion"),
      "The roll and pitch the supervisor checks, of an IMU sample's orientation (w, x, y, z): (0, 0) for one "
      "that is no rotation (not finite, or of squared norm 0.25 or less).");
  m.def(
      "first_command_fault",
      [](const InArray& missed, double max_missed, double roll, double pitch, double max_tilt, const InArray& q,
         const InArray& qd, const InArray& position, const InArray& velocity, const InArray& kp, const InArray& kd,
         const InArray& torque) {
        return static_cast<int>(FirstCommandFault(Read<JointVector>(missed, "missed"), max_missed, roll, pitch,
                                                  max_tilt, Read<JointVector>(q, "q"), Read<JointVector>(qd, "qd"),
                                                  ReadCommands(position, velocity, kp, kd, torque)));
      },
      nb::arg("missed"), nb::arg("max_missed"), nb::arg("roll"), nb::arg("pitch"), nb::arg("max_tilt"), nb::arg("q"),
      nb::arg("qd"), nb::arg("position"), nb::arg("velocity"), nb::arg("kp"), nb::arg("kd"), nb::arg("torque"),
      "The running supervisor's first fault, in the order it checks: 0 none, 1 a motor that missed max_missed "
      "exchanges in a row, 2 roll or pitch beyond max_tilt (rad), 3 a non-finite measurement, 4 a non-finite command.");
}

}  // namespace

using IntOut = nb::ndarray<int, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Int64Out = nb::ndarray<std::int64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using FlagsOut = nb::ndarray<std::uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

JointMeasurementArrays Measurements(OutArray& position, OutArray& velocity, OutArray& torque, OutArray& reply_time,
                                    Int64Out& missed, FlagsOut& awaiting, Int64Out& implausible) {
  for (const auto size : {position.size(), velocity.size(), torque.size(), reply_time.size(), missed.size(),
                          awaiting.size(), implausible.size()}) {
    CheckSize(size, static_cast<long>(kNumJoints), "measurements");
  }
  return {position.data(), velocity.data(), torque.data(),     reply_time.data(),
          missed.data(),   awaiting.data(), implausible.data()};
}

void BindFrameExchange(nb::module_& m) {
  nb::class_<ReceiveReport>(m, "ReceiveReport", "What a receive pass of MotorBusExchange found.")
      .def_ro("frames", &ReceiveReport::frames)
      .def_ro("replies", &ReceiveReport::replies)
      .def_ro("corrupt", &ReceiveReport::corrupt)
      .def_ro("unknown", &ReceiveReport::unknown)
      .def_ro("implausible", &ReceiveReport::implausible)
      .def_ro("implausible_joint", &ReceiveReport::implausible_joint)
      .def_ro("failures", &ReceiveReport::failures)
      .def_ro("corrupt_channel", &ReceiveReport::corrupt_channel)
      .def_ro("unknown_channel", &ReceiveReport::unknown_channel)
      .def_ro("unknown_id", &ReceiveReport::unknown_id)
      .def_ro("failure_channel", &ReceiveReport::failure_channel)
      .def_ro("failure_errno", &ReceiveReport::failure_errno);
  nb::class_<SendReport>(m, "SendReport", "What a send of MotorBusExchange found.")
      .def_ro("failed", &SendReport::failed)
      .def_ro("dropped", &SendReport::dropped)
      .def_ro("gone", &SendReport::gone)
      .def_ro("gone_channels", &SendReport::gone_channels);
  nb::class_<MotorBusExchange>(
      m, "MotorBusExchange",
      "The host's side of the motor buses: replies into joint measurements on any bus, and on Unix "
      "datagram frame sockets the whole round (see motor_bus_exchange.hpp).")
      .def(
          "__init__",
          [](MotorBusExchange* self, const std::vector<int>& channels, const std::vector<int>& can_ids,
             const InArray& directions, const InArray& offsets, const InArray& transmissions,
             const std::vector<MotorRanges>& ranges, const std::vector<int>& send_order, int num_channels,
             int host_id) {
            const std::size_t n = ranges.size();
            if (channels.size() != n || can_ids.size() != n || directions.size() != n || offsets.size() != n ||
                transmissions.size() != n) {
              throw nb::value_error(
                  "MotorBusExchange: one channel, id, direction, offset, transmission and "
                  "ranges per motor");
            }
            std::vector<ExchangeMotor> motors;
            for (std::size_t j = 0; j < n; ++j) {
              motors.push_back({channels[j], can_ids[j], directions.data()[j], offsets.data()[j],
                                transmissions.data()[j], ranges[j]});
            }
            new (self) MotorBusExchange(std::move(motors), send_order, num_channels, host_id);
          },
          nb::arg("channels"), nb::arg("can_ids"), nb::arg("directions"), nb::arg("offsets"), nb::arg("transmissions"),
          nb::arg("ranges"), nb::arg("send_order"), nb::arg("num_channels"), nb::arg("host_id"))
      .def("set_channel", &MotorBusExchange::SetChannel, nb::arg("channel"), nb::arg("fd"), nb::arg("peers"),
           nb::arg("folder") = "", nb::arg("folder_version") = 0,
           "The bus's socket and the paths of its peers, read from `folder` at its modification time "
           "`folder_version` (ns, os.stat's st_mtime_ns; no folder: never current).")
      .def("stale_channels", &MotorBusExchange::StaleChannels,
           "The channels whose peers may be out of date (their folder changed, or a peer refused a frame since "
           "set_channel): to be read and set again before the next send.")
      .def(
          "send",
          [](MotorBusExchange& self, nb::bytes frames, IntOut status) {
            CheckSize(status.size(), static_cast<long>(kNumJoints), "status");
            CheckSize(frames.size(), 8L * kNumJoints, "frames");
            return self.Send(reinterpret_cast<const std::uint8_t*>(frames.c_str()), status.data());
          },
          nb::arg("frames"), nb::arg("status").noconvert(),
          "One frame per motor (8 bytes per joint, joint order); status[j] = 0 if it went out, else the errno.")
      .def(
          "send_after_late_replies",
          [](MotorBusExchange& self, nb::bytes frames, IntOut status, int late_frames, double now, OutArray position,
             OutArray velocity, OutArray torque, OutArray reply_time, Int64Out missed, FlagsOut awaiting,
             Int64Out implausible) {
            CheckSize(status.size(), static_cast<long>(kNumJoints), "status");
            CheckSize(frames.size(), 8L * kNumJoints, "frames");
            const ReceiveReport late = self.Receive(
                late_frames, now, Measurements(position, velocity, torque, reply_time, missed, awaiting, implausible));
            return std::make_pair(late,
                                  self.Send(reinterpret_cast<const std::uint8_t*>(frames.c_str()), status.data()));
          },
          nb::arg("frames"), nb::arg("status").noconvert(), nb::arg("late_frames"), nb::arg("now"),
          nb::arg("position").noconvert(), nb::arg("velocity").noconvert(), nb::arg("torque").noconvert(),
          nb::arg("reply_time").noconvert(), nb::arg("missed").noconvert(), nb::arg("awaiting").noconvert(),
          nb::arg("implausible").noconvert(),
          "A round's send as the host makes it, in one call: receive's pass (at most late_frames frames a bus, at "
          "`now`: the replies of earlier rounds, past their deadline), then send's; (receive report, send report).")
      .def(
          "take_reply",
          [](const MotorBusExchange& self, int channel, nb::bytes data, double now, OutArray position,
             OutArray velocity, OutArray torque, OutArray reply_time, Int64Out missed, FlagsOut awaiting,
             Int64Out implausible) {
            return static_cast<int>(
                self.TakeReply(channel, reinterpret_cast<const std::uint8_t*>(data.c_str()), data.size(), now,
                               Measurements(position, velocity, torque, reply_time, missed, awaiting, implausible)));
          },
          nb::arg("channel"), nb::arg("data"), nb::arg("now"), nb::arg("position").noconvert(),
          nb::arg("velocity").noconvert(), nb::arg("torque").noconvert(), nb::arg("reply_time").noconvert(),
          nb::arg("missed").noconvert(), nb::arg("awaiting").noconvert(), nb::arg("implausible").noconvert(),
          "A reply's data (6 to 8 bytes) from bus `channel` into the measurements: 0 taken, 1 corrupt, 2 from a "
          "motor id not on that bus, 3 implausible (a jump no motor could make; counted, not taken).")
      .def(
          "receive",
          [](const MotorBusExchange& self, int max_frames, double now, OutArray position, OutArray velocity,
             OutArray torque, OutArray reply_time, Int64Out missed, FlagsOut awaiting, Int64Out implausible) {
            return self.Receive(max_frames, now,
                                Measurements(position, velocity, torque, reply_time, missed, awaiting, implausible));
          },
          nb::arg("max_frames"), nb::arg("now"), nb::arg("position").noconvert(), nb::arg("velocity").noconvert(),
          nb::arg("torque").noconvert(), nb::arg("reply_time").noconvert(), nb::arg("missed").noconvert(),
          nb::arg("awaiting").noconvert(), nb::arg("implausible").noconvert(),
          "Reads at most max_frames frames per bus and takes the motors' replies into the measurements.")
      .def(
          "collect",
          [](const MotorBusExchange& self, double deadline, int frames_per_pass, int max_late_passes, OutArray position,
             OutArray velocity, OutArray torque, OutArray reply_time, Int64Out missed, FlagsOut awaiting,
             Int64Out implausible) {
            const JointMeasurementArrays measurements =
                Measurements(position, velocity, torque, reply_time, missed, awaiting, implausible);
            nb::gil_scoped_release released;  // asleep on the sockets: the planner's threads may run
            return self.Collect(deadline, frames_per_pass, max_late_passes, measurements);
          },
          nb::arg("deadline"), nb::arg("frames_per_pass"), nb::arg("max_late_passes"), nb::arg("position").noconvert(),
          nb::arg("velocity").noconvert(), nb::arg("torque").noconvert(), nb::arg("reply_time").noconvert(),
          nb::arg("missed").noconvert(), nb::arg("awaiting").noconvert(), nb::arg("implausible").noconvert(),
          "Receive passes until no joint awaits a reply or time.monotonic() passes the deadline (asleep on the "
          "sockets between passes), the late queue read on for at most max_late_passes passes: their counts summed.");
}

void BindPipelinedRound(nb::module_& m) {
  nb::class_<PipelinedRoundReport>(m, "PipelinedRoundReport", "What a PipelinedRound did (pipelined_round.hpp).")
      .def_prop_ro(
          "outcome", [](const PipelinedRoundReport& self) { return static_cast<int>(self.outcome); },
          "0 sent; not sent: 1 an implausible reply, 2 a check faulted (fault), 3 a bus's peers stale.")
      .def_prop_ro(
          "fault", [](const PipelinedRoundReport& self) { return static_cast<int>(self.fault); },
          "first_command_fault's code (0: none).")
      .def_ro("last_round", &PipelinedRoundReport::last_round)
      .def_ro("missed", &PipelinedRoundReport::missed)
      .def_ro("late", &PipelinedRoundReport::late)
      .def_ro("send", &PipelinedRoundReport::send)
      .def_ro("failed_joints", &PipelinedRoundReport::failed_joints)
      .def_ro("failure_errno", &PipelinedRoundReport::failure_errno)
      .def_ro("trouble", &PipelinedRoundReport::trouble,
              "Anything to log or do besides the counts (a corrupt, unknown or implausible reply, a failed read "
              "or send, a peer that refused).");
  m.def(
      "write_reply_ages",
      [](double now, const InArray& reply_time, OutArray age) {
        CheckSize(reply_time.size(), kNumJoints, "reply_time");
        CheckSize(age.size(), kNumJoints, "age");
        WriteReplyAges(now, reply_time.data(), age.data());
      },
      nb::arg("now"), nb::arg("reply_time"), nb::arg("age").noconvert(),
      "Each motor's reply age into `age`: seconds from its last reply to `now`, at most 1000.");
  nb::class_<PipelinedRound>(m, "PipelinedRound",
                             "The pipelined exchange's tick of a running robot in locomotion, in one call "
                             "(pipelined_round.hpp).")
      .def(
          "__init__",
          [](PipelinedRound* self, const SafetyLimitValues& limiter, double max_missed, double max_tilt,
             const CommandFramePacker& packer, const std::map<std::string, double>& reading,
             const std::map<std::string, int>& offsets) {
            CheckSize(packer.size(), kNumJoints, "packer's motors");
            const auto offset = [&offsets](const char* name) { return Entry(offsets, name, "offsets"); };
            const auto read = [&reading](const char* name) { return Entry(reading, name, "reading"); };
            const FrameCounterLayout counters{offset("sent"),
                                              offset("received"),
                                              offset("send_errors"),
                                              offset("corrupt_frames"),
                                              offset("implausible_replies"),
                                              offset("unknown_ids"),
                                              offset("missed_replies"),
                                              offset("late_replies"),
                                              offset("dropped_frames")};
            new (self)
                PipelinedRound(limiter, max_missed, max_tilt, packer,
                               {static_cast<int>(read("frames_per_pass")), static_cast<int>(read("max_late_passes")),
                                static_cast<int>(read("late_frames")), read("reply_budget")},
                               {offset("imu_quaternion"), offset("encoder_positions"), offset("encoder_velocities"),
                                offset("reply_time"), offset("reply_deadline"), offset("missed"), offset("implausible"),
                                offset("awaiting"), offset("replies_size"), counters});
          },
          nb::arg("limiter"), nb::arg("max_missed"), nb::arg("max_tilt"), nb::arg("packer"), nb::arg("reading"),
          nb::arg("offsets"),
          "The supervisor's limiter and thresholds, the motors' packer, how the round reads (frames_per_pass, "
          "max_late_passes, late_frames, reply_budget) and where the vectors' fields lie (`offsets`, from their "
          "layouts: imu_quaternion, encoder_positions, encoder_velocities; reply_time, reply_deadline, missed, "
          "implausible, awaiting and replies_size of the motor replies; each CanCounterVector field, into the motor "
          "replies).")
      .def(
          "run",
          [](const PipelinedRound& self, MotorBusExchange& exchange, const InArray& torques, const InArray& imu,
             OutArray encoders, OutArray measured_torques, OutArray replies, OutArray reply_age) {
            CheckSize(torques.size(), kNumJoints, "torques");
            CheckSize(reply_age.size(), kNumJoints, "reply_age");
            CheckSize(encoders.size(), 2 * kNumJoints, "encoders");
            CheckSize(measured_torques.size(), kNumJoints, "measured_torques");
            CheckSize(replies.size(), self.replies_size(), "replies");
            if (static_cast<long>(imu.size()) < self.imu_size()) {
              throw nb::value_error("imu: too short for its quaternion");
            }
            return self.Run(exchange, torques.data(), imu.data(), encoders.data(), measured_torques.data(),
                            replies.data(), reply_age.data());
          },
          nb::arg("exchange"), nb::arg("torques"), nb::arg("imu"), nb::arg("encoders").noconvert(),
          nb::arg("measured_torques").noconvert(), nb::arg("replies").noconvert(), nb::arg("reply_age").noconvert(),
          "One round on the exchange's buses (a frame socket each), the state's vectors updated in place.");
}

void BindMotorBoards(nb::module_& m) {
  m.attr("MOTOR_STATE_FIELDS") =
      nb::make_tuple("position", "velocity", "motor_mode", "command_position", "command_velocity", "command_kp",
                     "command_kd", "command_torque", "last_command_time", "zero_offset", "frames", "watchdog_timeout");
  m.def(
      "firmware_receive",
      [](OutArray state, int can_id, const MotorRanges& ranges, nb::bytes data, double now) {
        CheckSize(state.size(), kMotorStateSize, "state");
        const ReplyFrame reply = FirmwareReceive(state.data(), can_id, ranges,
                                                 reinterpret_cast<const std::uint8_t*>(data.c_str()), data.size(), now);
        return Bytes(reply.data(), reply.size());
      },
      nb::arg("state").noconvert(), nb::arg("can_id"), nb::arg("ranges"), nb::arg("data"), nb::arg("now"),
      "An emulated motor's firmware handles one frame at `now` (its state row updated in place): the reply, its "
      "state before the frame.");
  m.def(
      "firmware_torque",
      [](const InArray& state, const MotorRanges& ranges, double now) {
        CheckSize(state.size(), kMotorStateSize, "state");
        return FirmwareTorque(state.data(), ranges, now);
      },
      nb::arg("state"), nb::arg("ranges"), nb::arg("now"), "The torque an emulated motor applies at `now` (N m).");
  nb::class_<BoardServiceReport>(m, "BoardServiceReport", "What a service of MotorBoardService found.")
      .def_ro("answered", &BoardServiceReport::answered)
      .def_ro("dropped", &BoardServiceReport::dropped)
      .def_ro("gone", &BoardServiceReport::gone);
  nb::class_<MotorBoardService>(m, "MotorBoardService",
                                "The emulated motors of one bus answering the frames queued on its frame socket "
                                "(see motor_firmware.hpp).")
      .def(nb::init<std::vector<int>, std::vector<MotorRanges>, int>(), nb::arg("can_ids"), nb::arg("ranges"),
           nb::arg("host_id"))
      .def(
          "service",
          [](const MotorBoardService& self, int fd, const std::vector<std::string>& peers, OutArray states,
             double now) {
            CheckSize(states.size(), static_cast<long>(self.size()) * kMotorStateSize, "states");
            return self.Service(fd, peers, states.data(), now);
          },
          nb::arg("fd"), nb::arg("peers"), nb::arg("states").noconvert(), nb::arg("now"),
          "Answers every frame queued on socket fd addressed to a motor (a state row each, in place), each reply "
          "sent to every peer.")
      .def(
          "torques",
          [](const MotorBoardService& self, const InArray& states, double now, OutArray torques) {
            CheckSize(states.size(), static_cast<long>(self.size()) * kMotorStateSize, "states");
            CheckSize(torques.size(), static_cast<long>(self.size()), "torques");
            self.Torques(states.data(), now, torques.data());
          },
          nb::arg("states"), nb::arg("now"), nb::arg("torques").noconvert(),
          "Every motor's torque at `now` (N m), into `torques`.");
}

void BindVectorNav(nb::module_& m) {
  const auto data_of = [](const nb::bytes& data) { return reinterpret_cast<const std::uint8_t*>(data.c_str()); };
  m.def(
      "vectornav_crc", [=](nb::bytes data) { return VectorNavCrc(data_of(data), data.size()); }, nb::arg("data"),
      "CRC-16/XMODEM (0x1021, initial 0) of the bytes: the VectorNav's.");
  m.def(
      "robot_imu_sample",
      [](const InArray& payload, OutArray sample) {
        CheckSize(payload.size(), kVectorNavPayloadSize, "payload");
        CheckSize(sample.size(), kVectorNavPayloadSize, "sample");
        double norm = 0.0;
        const ImuSampleStatus status = RobotImuSample(payload.data(), sample.data(), &norm);
        return nb::make_tuple(static_cast<int>(status), norm);
      },
      nb::arg("payload"), nb::arg("sample").noconvert(),
      "One packet's payload (VectorNav frames) as the robot's IMU sample, aligned mount, into `sample`: (status, "
      "quaternion norm), status 0 good, 1 a quaternion norm not above 0.5, 2 a rate or acceleration not finite.");
  nb::class_<VectorNavParser>(m, "VectorNavParser",
                              "Splits the VectorNav's byte stream into packets of the Cheetah 3's output (see "
                              "vectornav_packet.hpp).")
      .def(nb::init<>())
      .def(
          "feed",
          [=](VectorNavParser& self, nb::bytes data) {
            self.Append(data_of(data), data.size());
            nb::list payloads;
            Eigen::Matrix<double, kVectorNavPayloadSize, 1> payload;
            while (self.Next(payload.data())) {
              payloads.append(ToNumpy(payload, {kVectorNavPayloadSize}));
            }
            return payloads;
          },
          nb::arg("data"), "Adds bytes; the payload (10) of each complete good packet, oldest first.")
      .def(
          "feed_newest_sample",
          [=](VectorNavParser& self, nb::bytes data, OutArray sample) {
            CheckSize(sample.size(), kVectorNavPayloadSize, "sample");
            double payload[kVectorNavPayloadSize];
            const int packets = self.FeedNewest(data_of(data), data.size(), payload);
            if (packets == 0) {
              return nb::make_tuple(0, 0, 0.0);
            }
            double norm = 0.0;
            const ImuSampleStatus status = RobotImuSample(payload, sample.data(), &norm);
            return nb::make_tuple(packets, static_cast<int>(status), norm);
          },
          nb::arg("data"), nb::arg("sample").noconvert(),
          "Adds bytes and takes every complete packet; the newest one's robot IMU sample (robot_imu_sample) into "
          "`sample`: (packets, status, norm), status and norm robot_imu_sample's (0 and 0.0 when none came).")
      .def_prop_ro("discarded_bytes", &VectorNavParser::discarded_bytes)
      .def_prop_ro("crc_errors", &VectorNavParser::crc_errors)
      .def_prop_ro("unexpected_packets", &VectorNavParser::unexpected_packets);
}

void BindHardware(nb::module_& m) {
  BindSafetyLimits(m);
  BindFrameExchange(m);
  BindPipelinedRound(m);
  BindMotorBoards(m);
  BindVectorNav(m);
  nb::class_<MotorRanges>(m, "MotorRanges", "Encoding ranges of one actuator (joint side).")
      .def(
          "__init__",
          [](MotorRanges* self, std::pair<double, double> position, std::pair<double, double> velocity,
             std::pair<double, double> kp, std::pair<double, double> kd, std::pair<double, double> torque) {
            new (self) MotorRanges{{position.first, position.second},
                                   {velocity.first, velocity.second},
                                   {kp.first, kp.second},
                                   {kd.first, kd.second},
                                   {torque.first, torque.second}};
          },
          nb::arg("position"), nb::arg("velocity"), nb::arg("kp"), nb::arg("kd"), nb::arg("torque"));
  m.def(
      "float_to_uint", [](double x, double low, double high, int bits) { return FloatToUint(x, {low, high}, bits); },
      nb::arg("x"), nb::arg("low"), nb::arg("high"), nb::arg("bits"));
  m.def(
      "uint_to_float",
      [](std::uint32_t u, double low, double high, int bits) { return UintToFloat(u, {low, high}, bits); },
      nb::arg("u"), nb::arg("low"), nb::arg("high"), nb::arg("bits"));
  m.def(
      "pack_command",
      [](double position, double velocity, double kp, double kd, double torque, const MotorRanges& ranges) {
        const CommandFrame frame = PackCommand({position, velocity, kp, kd, torque}, ranges);
        return Bytes(frame.data(), frame.size());
      },
      nb::arg("position"), nb::arg("velocity"), nb::arg("kp"), nb::arg("kd"), nb::arg("torque"), nb::arg("ranges"),
      "The 8-byte command frame.");
  m.def(
      "unpack_command",
      [](nb::bytes data, const MotorRanges& ranges) {
        const MotorCommand c = UnpackCommand(reinterpret_cast<const std::uint8_t*>(data.c_str()), data.size(), ranges);
        return nb::make_tuple(c.position, c.velocity, c.kp, c.kd, c.torque);
      },
      nb::arg("data"), nb::arg("ranges"), "(position, velocity, kp, kd, torque) of a command frame.");
  m.def(
      "pack_reply",
      [](int motor_id, double position, double velocity, double torque, const MotorRanges& ranges) {
        const ReplyFrame frame = PackReply(motor_id, position, velocity, torque, ranges);
        return Bytes(frame.data(), frame.size());
      },
      nb::arg("motor_id"), nb::arg("position"), nb::arg("velocity"), nb::arg("torque"), nb::arg("ranges"),
      "The 6-byte reply frame.");
  m.def(
      "unpack_reply",
      [](nb::bytes data, const MotorRanges& ranges) {
        const MotorReply r = UnpackReply(reinterpret_cast<const std::uint8_t*>(data.c_str()), data.size(), ranges);
        return nb::make_tuple(r.motor_id, r.position, r.velocity, r.torque);
      },
      nb::arg("data"), nb::arg("ranges"), "(motor_id, position, velocity, torque) of a reply frame.");
  nb::class_<CommandFramePacker>(m, "CommandFramePacker",
                                 "The command frames of a set of motors (direction, offset, transmission, ranges "
                                 "each) in one call.")
      .def(
          "__init__",
          [](CommandFramePacker* self, const InArray& directions, const InArray& offsets, const InArray& transmissions,
             const std::vector<MotorRanges>& ranges) {
            if (directions.size() != ranges.size() || offsets.size() != ranges.size() ||
                transmissions.size() != ranges.size()) {
              throw nb::value_error("CommandFramePacker: one direction, offset, transmission and ranges per motor");
            }
            std::vector<CommandFramePacker::Motor> motors;
            for (std::size_t j = 0; j < ranges.size(); ++j) {
              motors.push_back({directions.data()[j], offsets.data()[j], transmissions.data()[j], ranges[j]});
            }
            new (self) CommandFramePacker(std::move(motors));
          },
          nb::arg("directions"), nb::arg("offsets"), nb::arg("transmissions"), nb::arg("ranges"))
      .def(
          "pack",
          [](const CommandFramePacker& self, const InArray& position, const InArray& velocity, const InArray& kp,
             const InArray& kd, const InArray& torque) {
            const long n = static_cast<long>(self.size());
            CheckSize(position.size(), n, "position");
            CheckSize(velocity.size(), n, "velocity");
            CheckSize(kp.size(), n, "kp");
            CheckSize(kd.size(), n, "kd");
            CheckSize(torque.size(), n, "torque");
            std::vector<std::uint8_t> frames(8 * self.size());
            self.Pack(position.data(), velocity.data(), kp.data(), kd.data(), torque.data(), frames.data());
            return Bytes(frames.data(), frames.size());
          },
          nb::arg("position"), nb::arg("velocity"), nb::arg("kp"), nb::arg("kd"), nb::arg("torque"),
          "8 bytes per motor, in joint order (joint-side commands).");
  m.attr("ENTER_MOTOR_MODE") = Bytes(kEnterMotorMode.data(), kEnterMotorMode.size());
  m.attr("EXIT_MOTOR_MODE") = Bytes(kExitMotorMode.data(), kExitMotorMode.size());
  m.attr("ZERO_POSITION") = Bytes(kZeroPosition.data(), kZeroPosition.size());
}

}  // namespace cheetah3::bindings
