// The contact schedule of a periodic gait (Sec. II-C: fixed-timing foot
// placement and lift-off): leg i's stance starts at the fraction offset_i of
// the cycle and lasts duty_i of it; a duty of 1 keeps the leg down, 0 in the
// air. Times count from the start of the gait's first cycle.
#pragma once

#include "cheetah3/robot_state.hpp"
#include "cheetah3/types.hpp"

namespace cheetah3 {

// The active gait's timing, as the gait clock publishes it (one vector).
namespace gait_timing {
constexpr int kSize = 14;
constexpr Slice kCycleStart{0, 1};  // s, when the gait's first cycle began
constexpr Slice kPeriod{1, 1};      // s
constexpr Slice kOffsets{2, 4};     // fractions of the cycle, in [0, 1)
constexpr Slice kDutyFactors{6, 4};
constexpr Slice kSwingHeight{10, 1};         // m
constexpr Slice kHorizontalFraction{11, 1};  // of the swing
constexpr Slice kMpcStep{12, 1};             // s
constexpr Slice kGaitIndex{13, 1};
}  // namespace gait_timing
using GaitTimingVector = Eigen::Matrix<double, gait_timing::kSize, 1>;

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
