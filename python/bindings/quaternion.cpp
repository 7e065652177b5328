// The core's quaternion functions (imufuse/quaternion.h), vectorised: every
// argument is one row (e.g. a (4,) quaternion) or N rows ((N, 4)); one row is
// applied to all N. The loop runs here. Python's imufuse.quaternion wraps
// these with docstrings and the 3x3 matrix shapes.
#include "bindings.hpp"
#include "vectorise.hpp"

namespace IMUFUSE_BINDING_NAMESPACE {

using namespace nb::literals;

namespace {

imufuse_mat3 matrix_row(const RowInput &input, Py_ssize_t row) {
    imufuse_mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r.m[i][j] = static_cast<imufuse_real>(input.at(row, 3 * i + j));
    return r;
}

nb::object multiply(nb::handle a, nb::handle b) {
    RowInput qa(a, 4, "a"), qb(b, 4, "b");
    return map_row_pairs(qa, quaternion_row, qb, quaternion_row, 4, imufuse_quat_multiply);
}

template <class Function> nb::object rotate_with(nb::handle q, nb::handle v, Function function) {
    RowInput quaternion(q, 4, "q"), vector(v, 3, "v");
    return map_row_pairs(quaternion, quaternion_row, vector, vector_row, 3, function);
}

nb::object conjugate(nb::handle q) { return map_rows(q, 4, "q", 4, quaternion_row, imufuse_quat_conjugate); }

nb::object normalize(nb::handle q) {
    return map_rows(q, 4, "q", 4, quaternion_row,
                    [](imufuse_quat x) { return imufuse_quat_normalized(x, nullptr); });
}

nb::object to_matrix(nb::handle q) { return map_rows(q, 4, "q", 9, quaternion_row, imufuse_quat_to_matrix); }

nb::object from_matrix(nb::handle m) {
    return map_rows(m, 9, "matrix", 4, matrix_row,
                    [](imufuse_mat3 matrix) { return imufuse_quat_from_matrix(&matrix); });
}

nb::object to_euler(nb::handle q) {
    return map_rows(q, 4, "q", 3, quaternion_row, [](imufuse_quat x) {
        imufuse_euler e = imufuse_quat_to_euler(x);
        return imufuse_vec3_make(e.roll, e.pitch, e.yaw);
    });
}

nb::object from_euler(nb::handle angles) {
    return map_rows(angles, 3, "angles", 4, vector_row, [](imufuse_vec3 v) {
        imufuse_euler e;
        e.roll = v.x, e.pitch = v.y, e.yaw = v.z;
        return imufuse_quat_from_euler(e);
    });
}

nb::object to_rotation_vector(nb::handle q) {
    return map_rows(q, 4, "q", 3, quaternion_row, imufuse_quat_to_rotation_vector);
}

nb::object from_rotation_vector(nb::handle r) {
    return map_rows(r, 3, "rotation_vector", 4, vector_row, imufuse_quat_from_rotation_vector);
}

// t: a number or an (N,) array.
nb::object slerp(nb::handle a, nb::handle b, nb::handle t) {
    RowInput qa(a, 4, "a"), qb(b, 4, "b");
    bool t_is_number = PyFloat_Check(t.ptr()) || PyLong_Check(t.ptr());
    double t_scalar = t_is_number ? finite_number(t, "t") : 0.0;
    std::optional<RowInput> t_rows;
    if (!t_is_number)
        t_rows.emplace(t, 0, "t");
    Rows rows = t_rows ? common_rows({&qa, &qb, &*t_rows}) : common_rows({&qa, &qb});
    Result out(rows, 4);
    for (Py_ssize_t i = 0; i < rows.count; ++i) {
        double ti = t_rows ? t_rows->at(row_of(*t_rows, i), 0) : t_scalar;
        out.put(i, imufuse_quat_slerp(qa.quat(row_of(qa, i)), qb.quat(row_of(qb, i)),
                                      static_cast<imufuse_real>(ti)));
    }
    return out.take();
}

nb::object angle_between(nb::handle a, nb::handle b) {
    RowInput qa(a, 4, "a"), qb(b, 4, "b");
    return map_row_pairs(qa, quaternion_row, qb, quaternion_row, 0, imufuse_quat_angle_between);
}

} // namespace

void bind_quaternion(nb::module_ &m) {
    m.def("quaternion_multiply", &multiply, "a"_a, "b"_a, "Hamilton product a (x) b.");
    m.def("quaternion_conjugate", &conjugate, "q"_a, "Conjugate [w, -x, -y, -z].");
    m.def("quaternion_normalize", &normalize, "q"_a, "Unit quaternion; zero or non-finite rows give the identity.");
    m.def("quaternion_rotate", [](nb::handle q, nb::handle v) {
        return rotate_with(q, v, imufuse_quat_rotate);
    }, "q"_a, "v"_a, "q (x) v (x) q*: sensor -> earth.");
    m.def("quaternion_rotate_inverse", [](nb::handle q, nb::handle v) {
        return rotate_with(q, v, imufuse_quat_rotate_inverse);
    }, "q"_a, "v"_a, "q* (x) v (x) q: earth -> sensor.");
    m.def("quaternion_to_matrix", &to_matrix, "q"_a, "Row-major 3x3 matrices as rows of 9.");
    m.def("quaternion_from_matrix", &from_matrix, "matrix"_a, "From rows of 9 (row-major 3x3).");
    m.def("quaternion_to_euler", &to_euler, "q"_a, "[roll, pitch, yaw], rad, ZYX.");
    m.def("quaternion_from_euler", &from_euler, "angles"_a, "From [roll, pitch, yaw], rad, ZYX.");
    m.def("quaternion_to_rotation_vector", &to_rotation_vector, "q"_a, "Axis * angle, rad.");
    m.def("quaternion_from_rotation_vector", &from_rotation_vector, "rotation_vector"_a,
          "From axis * angle, rad.");
    m.def("quaternion_slerp", &slerp, "a"_a, "b"_a, "t"_a, "Shortest-path interpolation.");
    m.def("quaternion_angle_between", &angle_between, "a"_a, "b"_a,
          "Rotation angle of a (x) b*, rad in [0, pi].");
}

} // namespace IMUFUSE_BINDING_NAMESPACE
