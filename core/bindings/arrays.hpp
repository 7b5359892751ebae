// numpy arrays at the module's boundary: inputs are read without copying
// where they are contiguous float64 (converted otherwise), in/out arrays
// must be contiguous float64 and are written in place.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <Eigen/Core>
#include <string>

namespace cheetah3::bindings {

namespace nb = nanobind;

using InArray = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;
using OutArray = nb::ndarray<double, nb::c_contig, nb::device::cpu>;

inline void CheckSize(std::size_t size, long expected, const char* name) {
  if (static_cast<long>(size) != expected) {
    throw nb::value_error(
        (std::string(name) + ": expected " + std::to_string(expected) + " values, got " + std::to_string(size))
            .c_str());
  }
}

// A fixed-size Eigen matrix (row-major for matrices) read from an array of
// exactly its number of entries, whatever the array's shape.
template <typename Fixed>
Fixed Read(const InArray& array, const char* name) {
  CheckSize(array.size(), Fixed::SizeAtCompileTime, name);
  return Eigen::Map<const Fixed>(array.data());
}

template <typename Fixed>
Eigen::Map<Fixed> Writable(OutArray& array, const char* name) {
  CheckSize(array.size(), Fixed::SizeAtCompileTime, name);
  return Eigen::Map<Fixed>(array.data());
}

// A new numpy array of the given shape holding a copy of `values`.
template <typename Matrix>
nb::ndarray<nb::numpy, double> ToNumpy(const Matrix& values, std::initializer_list<std::size_t> shape) {
  const std::size_t count = static_cast<std::size_t>(values.size());
  double* data = new double[count];
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 1>>(data, static_cast<Eigen::Index>(count)) =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 1>>(values.data(), static_cast<Eigen::Index>(count));
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return nb::ndarray<nb::numpy, double>(data, shape, owner);
}

}  // namespace cheetah3::bindings
