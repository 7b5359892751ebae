// numpy arrays at the module's boundary: inputs are read without copying
// where they are contiguous float64 (converted otherwise), in/out arrays
// must be contiguous float64 and are written in place.
//
// A numpy array of contiguous float64 is read through the buffer protocol
// (one request, its pointer and length): nanobind's ndarray takes a DLPack
// capsule of each argument instead (a method call on the array, a tensor
// allocated and freed), four times the instructions, and a tick of the leg
// controller passes nine arrays. Anything else (a list, another dtype, a
// strided view) goes nanobind's way, converted for an input and refused
// for an in/out array, as before.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <string>

namespace cheetah3::bindings {

namespace nb = nanobind;

// The float64 values of an argument: `data()` and `size()` as nanobind's
// ndarray, which holds a converted copy where one was made.
template <typename Scalar>
class Float64Array {
 public:
  using Converted = nb::ndarray<Scalar, nb::c_contig, nb::device::cpu>;

  Float64Array() = default;
  Float64Array(Scalar* values, std::size_t count) : values_(values), count_(count) {}
  explicit Float64Array(const Converted& converted)
      : values_(converted.data()), count_(converted.size()), converted_(converted) {}

  Scalar* data() const { return values_; }
  std::size_t size() const { return count_; }

 private:
  Scalar* values_ = nullptr;
  std::size_t count_ = 0;
  Converted converted_;  // empty unless the argument was converted
};

using InArray = Float64Array<const double>;
using OutArray = Float64Array<double>;

// Whether `object` is a numpy array of contiguous float64 (writable if
// asked), and then its values: a numpy array's data stays where it is while
// the array lives, so the buffer is released at once.
template <typename Scalar>
bool ReadNumpyBuffer(PyObject* object, bool writable, Float64Array<Scalar>* array) {
  if (std::strcmp(Py_TYPE(object)->tp_name, "numpy.ndarray") != 0) {
    return false;
  }
  Py_buffer view;
  if (PyObject_GetBuffer(object, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) != 0) {
    PyErr_Clear();
    return false;
  }
  const char* format = view.format == nullptr ? "B" : view.format;
  if (format[0] == '<' || format[0] == '=' || format[0] == '@') {
    ++format;
  }
  const bool float64 = view.itemsize == sizeof(double) && std::strcmp(format, "d") == 0;
  if (float64) {
    *array = Float64Array<Scalar>(static_cast<Scalar*>(view.buf), static_cast<std::size_t>(view.len) / sizeof(double));
  }
  PyBuffer_Release(&view);
  return float64;
}

inline void CheckSize(std::size_t size, long expected, const char* name) {
  if (static_cast<long>(size) != expected) {
    throw nb::value_error(
        (std::string(name) + ": expected " + std::to_string(expected) + " values, got " + std::to_string(size))
            .c_str());
  }
}

// Whether every value of `array` is finite: Eigen's allFinite on a map of
// dynamic size compares x - x with itself entry by entry (a plan's few
// hundred values cost 4.6k instructions a tick, this a fifth).
template <typename Scalar>
bool AllFinite(const Float64Array<Scalar>& array) {
  for (std::size_t i = 0; i < array.size(); ++i) {
    if (!std::isfinite(array.data()[i])) {
      return false;
    }
  }
  return true;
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

namespace nanobind::detail {

template <typename Scalar>
struct type_caster<cheetah3::bindings::Float64Array<Scalar>> {
  using Array = cheetah3::bindings::Float64Array<Scalar>;
  using Converted = typename Array::Converted;
  NB_TYPE_CASTER(Array, make_caster<Converted>::Name)

  bool from_python(handle src, uint8_t flags, cleanup_list* cleanup) noexcept {
    if (cheetah3::bindings::ReadNumpyBuffer(src.ptr(), !std::is_const_v<Scalar>, &value)) {
      return true;
    }
    make_caster<Converted> converted;
    if (!converted.from_python(src, flags, cleanup)) {
      return false;
    }
    value = Array(converted.value);
    return true;
  }

  static handle from_cpp(const Array&, rv_policy, cleanup_list*) noexcept = delete;
};

}  // namespace nanobind::detail
