// The contact schedule of a periodic gait (Sec. II-C: fixed-timing foot
// placement and lift-off): leg i's stance starts at the fraction offset_i of
// the cycle and lasts duty_i of it; a duty of 1 keeps the leg down, 0 in the
// air. Times count from the start of the gait's first cycle.
#pragma once

#include <vector>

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

// Rows of the MPC's contact schedule: per step, 1 stance or 0 swing per leg.
using ContactRows = Eigen::Matrix<double, Eigen::Dynamic, kNumLegs, Eigen::RowMajor>;

// A gait clock's gaits (cheetah3/controller/gait_clock.py) and the MPC's
// contact schedule it publishes from them.
class GaitSchedules {
 public:
  explicit GaitSchedules(std::vector<GaitTiming> gaits);

  int size() const { return static_cast<int>(gaits_.size()); }

  // The schedule of the steps of `step` from time t (rows), each sampled at
  // its middle, t + step (i + 1/2): gait `active`'s contact at that time
  // less `cycle_start` plus `phase_shift` (its cycle's start, and where in
  // its cycle it began, s); from `boundary` on, when `incoming` is a gait
  // (-1: none), the incoming gait's at that time less `entered` (where its
  // cycle would have begun).
  void ContactSchedule(int active, double cycle_start, double phase_shift, int incoming, double boundary,
                       double entered, double t, double step, Eigen::Ref<ContactRows> schedule) const;

 private:
  std::vector<GaitTiming> gaits_;
};

}  // namespace cheetah3
