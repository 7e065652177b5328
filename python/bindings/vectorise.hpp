// Vectorised functions: every argument one row or N rows (one row applies to
// all N), the result one row or N rows. Used by quaternion.cpp and tools.cpp.
#pragma once

#include "arrays.hpp"

#include <initializer_list>

namespace IMUFUSE_BINDING_NAMESPACE {

// The number of rows of a call, and whether the result is one row.
struct Rows {
    Py_ssize_t count = 1;
    bool single = true;
};

inline Rows common_rows(std::initializer_list<const RowInput *> inputs) {
    Rows rows;
    for (const RowInput *input : inputs) {
        if (input->single())
            continue;
        if (rows.single || rows.count == 1)
            rows.count = input->rows();
        rows.single = false;
    }
    for (const RowInput *input : inputs)
        if (!input->single() && input->rows() != 1 && input->rows() != rows.count)
            raise_value_error("%s has %zd rows, expected %zd (or one row)", input->name(),
                              input->rows(), rows.count);
    return rows;
}

// Row i of an input, or its only row.
inline Py_ssize_t row_of(const RowInput &input, Py_ssize_t i) { return input.rows() == 1 ? 0 : i; }

// A result of `width` numbers per row: (width,) for one row, else (N, width);
// width 0: one number per row, a float for one row, else (N,).
class Result {
public:
    Result(Rows rows, Py_ssize_t width) : rows_(rows), width_(width) {
        if (rows.single && width == 0)
            return;
        out_ = rows.single ? new_float64_array(width, 0) : new_float64_array(rows.count, width);
    }
    double *row(Py_ssize_t i) {
        if (rows_.single && width_ == 0)
            return &scalar_;
        return static_cast<double *>(out_.data) + i * (width_ == 0 ? 1 : width_);
    }
    void put(Py_ssize_t i, imufuse_quat q) { store_quaternion(row(i), q); }
    void put(Py_ssize_t i, imufuse_real number) { *row(i) = static_cast<double>(number); } // width 0
    void put(Py_ssize_t i, imufuse_vec3 v) { store_vec3(row(i), v); }
    void put(Py_ssize_t i, const imufuse_mat3 &m) { // row-major, 9 numbers
        double *d = row(i);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                d[3 * r + c] = static_cast<double>(m.m[r][c]);
    }
    nb::object take() {
        if (rows_.single && width_ == 0)
            return nb::float_(scalar_);
        return out_.array;
    }

private:
    Rows rows_;
    Py_ssize_t width_;
    NewArray out_{nb::none(), nullptr};
    double scalar_ = 0.0;
};

// Row readers for map_rows and map_row_pairs.
inline imufuse_quat quaternion_row(const RowInput &input, Py_ssize_t row) { return input.quat(row); }
inline imufuse_vec3 vector_row(const RowInput &input, Py_ssize_t row) { return input.vec3(row); }

// The one-argument functions: `function` of every row of `object` (rows of `width`, read by
// `read`); its results (numbers, quaternions, vectors or matrices) are rows of `out_width`.
template <class Read, class Function>
nb::object map_rows(nb::handle object, Py_ssize_t width, const char *name, Py_ssize_t out_width, Read read,
                    Function function) {
    RowInput input(object, width, name);
    Rows rows = common_rows({&input});
    Result out(rows, out_width);
    for (Py_ssize_t i = 0; i < rows.count; ++i)
        out.put(i, function(read(input, i)));
    return out.take();
}

// The two-argument functions: `function` of row i of `a` and of `b` (or of an input's only row).
template <class ReadA, class ReadB, class Function>
nb::object map_row_pairs(const RowInput &a, ReadA read_a, const RowInput &b, ReadB read_b, Py_ssize_t out_width,
                         Function function) {
    Rows rows = common_rows({&a, &b});
    Result out(rows, out_width);
    for (Py_ssize_t i = 0; i < rows.count; ++i)
        out.put(i, function(read_a(a, row_of(a, i)), read_b(b, row_of(b, i))));
    return out.take();
}

} // namespace IMUFUSE_BINDING_NAMESPACE
