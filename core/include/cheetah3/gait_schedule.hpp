// The contact schedule of a periodic gait (Sec. II-C: fixed-timing foot
// placement and lift-off): leg i's stance starts at the fraction offset_i of
// the cycle and lasts duty_i of it; a duty of 1 keeps the leg down, 0 in the
// air. Times count from the start of the gait's first cycle.
#pragma once

#include "cheetah3/robot_state.hpp"
#include "cheetah3/types.hpp"

namespace cheetah3 {

struct GaitTiming {
  double period;
  Vector4 offsets;
  Vector4 duty_factors;
};

// Each leg at time t (from the first cycle's start).
struct GaitLegState {
  Vector4 contact;            // 1 stance, 0 swing
  Vector4 phase;              // progress through the stance or swing, [0, 1]
  Vector4 time_to_touchdown;  // s, to the next stance's start
};

GaitLegState GaitLegStateAt(const GaitTiming& timing, double t);

// Whether each leg is in stance at time t.
Eigen::Array<bool, kNumLegs, 1> GaitContactAt(const GaitTiming& timing, double t);

}  // namespace cheetah3
