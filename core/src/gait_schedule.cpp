#include "cheetah3/gait_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace cheetah3 {
namespace {

// A foot's event (touchdown, lift-off) falls on a control tick, t a whole
// number of ticks since the cycle's start; the progress then lands a
// rounding error either side of the event's, and the tick would count as
// the end of one phase in one cycle and as the start of the next in
// another (a touchdown a tick late every few cycles, an orbit that does not
// repeat). Within the tolerance, far above the rounding error and far below
// a tick, the event's tick is the new phase's first, every cycle.
constexpr double kEventTimeTolerance = 1e-9;  // s

double CycleProgress(const GaitTiming& timing, int leg, double t) {
  const double x = t / timing.period - timing.offsets[leg];
  const double progress = x - std::floor(x);
  return progress > 1.0 - kEventTimeTolerance / timing.period ? 0.0 : progress;  // a cycle's start
}

bool InStance(const GaitTiming& timing, int leg, double progress) {
  const double lift_off = timing.duty_factors[leg] - kEventTimeTolerance / timing.period;
  return progress < lift_off || timing.duty_factors[leg] >= 1.0;
}

}  // namespace

GaitLegState GaitLegStateAt(const GaitTiming& timing, double t) {
  GaitLegState state;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double duty = timing.duty_factors[leg];
    const double progress = CycleProgress(timing, leg, t);
    const bool stance = InStance(timing, leg, progress);
    const double inverse_duty = duty > 0 ? 1.0 / std::max(duty, 1e-12) : 0.0;
    const double inverse_swing = 1.0 / std::max(1.0 - duty, 1e-12);
    const double phase = stance ? progress * inverse_duty : (progress - duty) * inverse_swing;
    const double remaining = 1.0 - progress;
    state.contact[leg] = stance ? 1.0 : 0.0;
    state.phase[leg] = std::min(std::max(phase, 0.0), 1.0);
    state.time_to_touchdown[leg] = (remaining - std::floor(remaining)) * timing.period;
  }
  return state;
}

Eigen::Array<bool, kNumLegs, 1> GaitContactAt(const GaitTiming& timing, double t) {
  Eigen::Array<bool, kNumLegs, 1> contact;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    contact[leg] = InStance(timing, leg, CycleProgress(timing, leg, t));
  }
  return contact;
}

GaitSchedules::GaitSchedules(std::vector<GaitTiming> gaits) : gaits_(std::move(gaits)) {
  if (gaits_.empty()) {
    throw std::invalid_argument("GaitSchedules: no gait");
  }
}

void GaitSchedules::ContactSchedule(int active, double cycle_start, double phase_shift, int incoming, double boundary,
                                    double entered, double t, double step, Eigen::Ref<ContactRows> schedule) const {
  if (active < 0 || active >= size() || incoming < -1 || incoming >= size()) {
    throw std::out_of_range("GaitSchedules: no such gait");
  }
  const GaitTiming& now = gaits_[static_cast<std::size_t>(active)];
  for (Eigen::Index i = 0; i < schedule.rows(); ++i) {
    const double time = t + step * (static_cast<double>(i) + 0.5);
    const bool entering = incoming >= 0 && time >= boundary;
    const Eigen::Array<bool, kNumLegs, 1> contact =
        entering ? GaitContactAt(gaits_[static_cast<std::size_t>(incoming)], time - entered)
                 : GaitContactAt(now, time - cycle_start + phase_shift);
    schedule.row(i) = contact.cast<double>().transpose();
  }
}

}  // namespace cheetah3
