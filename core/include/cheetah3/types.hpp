// Fixed-size types shared by the per-tick laws. Quantities of the four legs
// are rows of a 4 x 3 row-major matrix, leg order FR, FL, HR, HL, as the
// (4, 3) numpy arrays of the Python side.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace cheetah3 {

constexpr int kNumLegs = 4;
constexpr int kNumJoints = 12;

using Vector3 = Eigen::Vector3d;
using Vector4 = Eigen::Vector4d;
using Matrix3 = Eigen::Matrix3d;
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using LegRows = Eigen::Matrix<double, kNumLegs, 3, Eigen::RowMajor>;
using LegMatrices = std::array<Matrix3, kNumLegs>;
using LegFlags = Eigen::Array<bool, kNumLegs, 1>;

inline LegMatrices ZeroMatrices() { return {Matrix3::Zero(), Matrix3::Zero(), Matrix3::Zero(), Matrix3::Zero()}; }

}  // namespace cheetah3
