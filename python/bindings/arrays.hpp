// Reading numpy arrays (and short Python sequences) into the core's types,
// and making the numpy arrays we return, with little per-call overhead.
//
// Inputs are read through the buffer protocol directly (no conversion, no
// copy): float32 and float64 are accepted in any memory order (C, Fortran,
// sliced); lists and tuples of numbers are accepted too. Anything else gets a
// TypeError or ValueError that names the argument.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include <cstdint>
#include <cstring>
#include <optional>

extern "C" {
#include "imufuse/quaternion.h"
}

namespace IMUFUSE_BINDING_NAMESPACE {

namespace nb = nanobind;

// Raised as ValueError / TypeError with a formatted message.
[[noreturn]] void raise_value_error(const char *format, ...);
[[noreturn]] void raise_type_error(const char *format, ...);

// A read-only view of an input of rows of `width` numbers: either one row
// (a 1-D input of length `width`) or N rows (an N x width input).
class RowInput {
public:
    // Reads `object` as rows of `width`; `name` is used in error messages.
    // width 0 reads a 1-D input of any length as that many rows of one value.
    RowInput(nb::handle object, Py_ssize_t width, const char *name);
    ~RowInput();
    RowInput(const RowInput &) = delete;
    RowInput &operator=(const RowInput &) = delete;

    // True when the input was one row (1-D).
    bool single() const { return single_; }
    Py_ssize_t rows() const { return rows_; }
    const char *name() const { return name_; }

    double at(Py_ssize_t row, Py_ssize_t column) const {
        const char *p = data_ + row * row_stride_ + column * column_stride_;
        if (is_double_) {
            double v;
            std::memcpy(&v, p, sizeof v);
            return v;
        }
        float v;
        std::memcpy(&v, p, sizeof v);
        return static_cast<double>(v);
    }
    imufuse_vec3 vec3(Py_ssize_t row) const {
        return imufuse_vec3_make(static_cast<imufuse_real>(at(row, 0)),
                                 static_cast<imufuse_real>(at(row, 1)),
                                 static_cast<imufuse_real>(at(row, 2)));
    }
    // The data as packed float64 rows of `width` (C order, no gaps), or nullptr: the batch
    // loops have a fast path for this, the common case.
    const double *packed_float64() const {
        bool packed = is_double_ && column_stride_ == static_cast<Py_ssize_t>(sizeof(double)) &&
                      (rows_ == 1 || row_stride_ == width_ * static_cast<Py_ssize_t>(sizeof(double)));
        return packed ? reinterpret_cast<const double *>(data_) : nullptr;
    }
    imufuse_quat quat(Py_ssize_t row) const {
        return imufuse_quat_make(static_cast<imufuse_real>(at(row, 0)),
                                 static_cast<imufuse_real>(at(row, 1)),
                                 static_cast<imufuse_real>(at(row, 2)),
                                 static_cast<imufuse_real>(at(row, 3)));
    }

private:
    void read_buffer(nb::handle object);
    bool read_numpy_fields(nb::handle object);
    void read_sequence(nb::handle object);
    void set_layout(int ndim, const Py_ssize_t *shape, const Py_ssize_t *strides);

    const char *name_;
    Py_ssize_t width_;
    Py_buffer buffer_{};
    bool have_buffer_ = false;
    nb::object converted_; // a numpy copy of a nested sequence
    double small_[4] = {0, 0, 0, 0}; // a short list/tuple, read directly
    const char *data_ = nullptr;
    Py_ssize_t rows_ = 0;
    Py_ssize_t row_stride_ = 0;
    Py_ssize_t column_stride_ = 0;
    bool is_double_ = true;
    bool single_ = true;
};

// The time steps of a call: one value for every sample, or one per sample.
class TimeSteps {
public:
    // `object`: None (-> default_dt), a number, or a 1-D array of `samples`
    // values. A scalar dt <= 0 or non-finite for a batch is refused (it would
    // reject every sample); per-sample values follow the core's policy.
    TimeSteps(nb::handle object, double default_dt, Py_ssize_t samples, bool batch);
    double at(Py_ssize_t i) const { return values_ ? values_->at(i, 0) : scalar_; }
    bool constant() const { return !values_; }

private:
    double scalar_ = 0.0;
    std::optional<RowInput> values_;
};

// A new float64 (or uint32) numpy array and a pointer to its C-contiguous
// data, made by numpy.empty (cached) so that small results stay cheap.
struct NewArray {
    nb::object array;
    void *data;
};
NewArray new_float64_array(Py_ssize_t rows, Py_ssize_t columns); // columns 0: 1-D
NewArray new_uint32_array(Py_ssize_t rows);
NewArray new_bool_array(Py_ssize_t rows);  // numpy bool, one byte each
NewArray new_int32_array(Py_ssize_t rows);
// numpy.asarray(object, dtype=float64), or a TypeError naming it.
nb::object as_float64_array(nb::handle object, const char *name);

// A quaternion as [w, x, y, z] / a vector as [x, y, z] in float64: every result is
// written through these.
inline void store_quaternion(double *d, imufuse_quat q) {
    d[0] = static_cast<double>(q.w), d[1] = static_cast<double>(q.x);
    d[2] = static_cast<double>(q.y), d[3] = static_cast<double>(q.z);
}
inline void store_vec3(double *d, imufuse_vec3 v) {
    d[0] = static_cast<double>(v.x), d[1] = static_cast<double>(v.y), d[2] = static_cast<double>(v.z);
}

// Small outputs: a (4,) or (3,) float64 array.
nb::object quaternion_to_array(imufuse_quat q);
nb::object vec3_to_array(imufuse_vec3 v);

// A finite number or a ValueError naming it.
double finite_number(nb::handle object, const char *name);

} // namespace IMUFUSE_BINDING_NAMESPACE
