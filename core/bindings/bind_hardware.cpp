#include <nanobind/stl/pair.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "cheetah3/motor_protocol.hpp"

namespace cheetah3::bindings {
namespace {

nb::bytes Bytes(const std::uint8_t* data, std::size_t size) {
  return nb::bytes(reinterpret_cast<const char*>(data), size);
}

}  // namespace

void BindHardware(nb::module_& m) {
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
