// Input reading and output arrays for the bindings; see arrays.hpp.
#include "arrays.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace IMUFUSE_BINDING_NAMESPACE {

using namespace nb::literals;

namespace {

std::string format_message(const char *format, va_list args) {
    char text[512];
    std::vsnprintf(text, sizeof text, format, args);
    return text;
}

// "(5, 4)" for messages.
std::string shape_text(int ndim, const Py_ssize_t *shape) {
    std::string text = "(";
    for (int i = 0; i < ndim; ++i) {
        if (i > 0)
            text += ", ";
        text += std::to_string(static_cast<long long>(shape[i]));
    }
    if (ndim == 1)
        text += ",";
    return text + ")";
}

// numpy's name of the dtype ("int64"), or the buffer's format code.
std::string dtype_text(nb::handle object, const char *format) {
    PyObject *dtype = PyObject_GetAttrString(object.ptr(), "dtype");
    if (dtype) {
        PyObject *text = PyObject_Str(dtype);
        Py_DECREF(dtype);
        if (text) {
            const char *utf8 = PyUnicode_AsUTF8(text);
            std::string result = utf8 ? utf8 : "?";
            Py_DECREF(text);
            return result;
        }
    }
    PyErr_Clear();
    return std::string("format '") + (format ? format : "?") + "'";
}

// 'd' for float64, 'f' for float32, 0 for anything else. A little-endian
// host is assumed for '<'; a byte-swapped array is refused with the rest.
char real_format(const char *format) {
    if (!format)
        return 0;
    if (*format == '@' || *format == '=' || *format == '<')
        ++format;
    if ((format[0] == 'd' || format[0] == 'f') && format[1] == '\0')
        return format[0];
    return 0;
}

std::string expected_shape(Py_ssize_t width) {
    if (width == 0)
        return "(N,)";
    std::string w = std::to_string(static_cast<long long>(width));
    return "(" + w + ",) or (N, " + w + ")";
}

} // namespace

void raise_value_error(const char *format, ...) {
    va_list args;
    va_start(args, format);
    std::string text = format_message(format, args);
    va_end(args);
    throw nb::value_error(text.c_str());
}

void raise_type_error(const char *format, ...) {
    va_list args;
    va_start(args, format);
    std::string text = format_message(format, args);
    va_end(args);
    throw nb::type_error(text.c_str());
}

RowInput::RowInput(nb::handle object, Py_ssize_t width, const char *name)
    : name_(name), width_(width) {
    if (PyList_Check(object.ptr()) || PyTuple_Check(object.ptr()))
        read_sequence(object);
    else if (read_numpy_fields(object))
        return;
    else if (PyObject_CheckBuffer(object.ptr()))
        read_buffer(object);
    else
        raise_type_error("%s must be a float32/float64 array of shape %s, got %s", name,
                         expected_shape(width).c_str(), Py_TYPE(object.ptr())->tp_name);
}

RowInput::~RowInput() {
    if (have_buffer_)
        PyBuffer_Release(&buffer_);
}

// A short list/tuple of numbers (one sample) is read without numpy; a nested
// sequence is converted to a float64 array first.
void RowInput::read_sequence(nb::handle object) {
    PyObject *sequence = object.ptr();
    Py_ssize_t size = PySequence_Fast_GET_SIZE(sequence);
    PyObject **items = PySequence_Fast_ITEMS(sequence);
    bool numbers = width_ > 0 && size == width_;
    for (Py_ssize_t i = 0; numbers && i < size; ++i)
        numbers = PyFloat_Check(items[i]) || PyLong_Check(items[i]);
    if (numbers) {
        for (Py_ssize_t i = 0; i < size; ++i) {
            small_[i] = PyFloat_AsDouble(items[i]);
            if (small_[i] == -1.0 && PyErr_Occurred())
                throw nb::python_error();
        }
        data_ = reinterpret_cast<const char *>(small_);
        rows_ = 1;
        column_stride_ = sizeof(double);
        is_double_ = true;
        single_ = true;
        return;
    }
    try {
        nb::object asarray = nb::module_::import_("numpy").attr("asarray");
        converted_ = asarray(object, "dtype"_a = "float64");
    } catch (nb::python_error &) {
        raise_type_error("%s must be an array of numbers of shape %s", name_,
                         expected_shape(width_).c_str());
    }
    read_buffer(converted_);
}

void RowInput::read_buffer(nb::handle object) {
    if (PyObject_GetBuffer(object.ptr(), &buffer_, PyBUF_RECORDS_RO) != 0) {
        PyErr_Clear();
        raise_type_error("%s must be a float32/float64 array, its buffer cannot be read", name_);
    }
    have_buffer_ = true;
    char format = real_format(buffer_.format);
    if (!format)
        raise_type_error("%s must hold float32 or float64 values, got %s", name_,
                         dtype_text(object, buffer_.format).c_str());
    is_double_ = format == 'd';
    data_ = static_cast<const char *>(buffer_.buf);
    set_layout(buffer_.ndim, buffer_.shape, buffer_.strides);
}

void RowInput::set_layout(int ndim, const Py_ssize_t *shape, const Py_ssize_t *strides) {
    if (width_ == 0 && ndim == 1) {
        single_ = false;
        rows_ = shape[0];
        row_stride_ = strides[0];
    } else if (width_ > 0 && ndim == 1 && shape[0] == width_) {
        single_ = true;
        rows_ = 1;
        column_stride_ = strides[0];
    } else if (width_ > 0 && ndim == 2 && shape[1] == width_) {
        single_ = false;
        rows_ = shape[0];
        row_stride_ = strides[0];
        column_stride_ = strides[1];
    } else {
        raise_value_error("%s must have shape %s, got %s", name_, expected_shape(width_).c_str(),
                          shape_text(ndim, shape).c_str());
    }
}

namespace {

// The start of numpy's array object as its C API declares it (PyArrayObject_fields in
// numpy/ndarraytypes.h, the same in NumPy 1.x and 2.x). Reading these fields directly instead
// of requesting a buffer saves ~0.1-0.2 us per argument of a streaming update and per small
// result. Inputs use it only for exact numpy.ndarray objects whose dtype is the float64 or
// float32 singleton; inputs and results only after the first array was checked field by
// field against the buffer protocol.
struct NumpyArrayFields {
    PyObject_HEAD
    char *data;
    int nd;
    Py_ssize_t *dimensions;
    Py_ssize_t *strides;
    PyObject *base;
    PyObject *descr;
};

struct NumpyTypes {
    PyTypeObject *ndarray;
    PyObject *float64;
    PyObject *float32;
};

const NumpyTypes &numpy_types() {
    static NumpyTypes types = [] {
        nb::module_ numpy = nb::module_::import_("numpy");
        NumpyTypes t;
        t.ndarray = reinterpret_cast<PyTypeObject *>(nb::object(numpy.attr("ndarray")).release().ptr());
        t.float64 = numpy.attr("dtype")("float64").release().ptr();
        t.float32 = numpy.attr("dtype")("float32").release().ptr();
        return t;
    }();
    return types;
}

// -1: not checked yet, 0: the fields do not match the buffer protocol (never used), 1: match.
int numpy_layout_matches = -1;

bool fields_match_buffer(PyObject *array, const NumpyArrayFields *fields) {
    Py_buffer view;
    if (PyObject_GetBuffer(array, &view, PyBUF_RECORDS_RO) != 0) {
        PyErr_Clear();
        return false;
    }
    bool same = view.buf == fields->data && view.ndim == fields->nd;
    for (int i = 0; same && i < view.ndim; ++i)
        same = view.shape[i] == fields->dimensions[i] && view.strides[i] == fields->strides[i];
    PyBuffer_Release(&view);
    return same;
}

// Whether numpy's fields may be read (checked once, on the first array that asks).
bool numpy_fields_usable(PyObject *array) {
    if (numpy_layout_matches == -1)
        numpy_layout_matches =
            fields_match_buffer(array, reinterpret_cast<const NumpyArrayFields *>(array)) ? 1 : 0;
    return numpy_layout_matches == 1;
}

} // namespace

bool RowInput::read_numpy_fields(nb::handle object) {
    if (numpy_layout_matches == 0)
        return false;
    const NumpyTypes &types = numpy_types();
    PyObject *array = object.ptr();
    if (Py_TYPE(array) != types.ndarray)
        return false;
    const NumpyArrayFields *fields = reinterpret_cast<const NumpyArrayFields *>(array);
    if (fields->descr != types.float64 && fields->descr != types.float32)
        return false; // other dtypes, byte orders: the buffer path (and its messages)
    if (!numpy_fields_usable(array))
        return false;
    is_double_ = fields->descr == types.float64;
    data_ = fields->data;
    set_layout(fields->nd, fields->dimensions, fields->strides);
    return true;
}

TimeSteps::TimeSteps(nb::handle object, double default_dt, Py_ssize_t samples, bool batch) {
    PyObject *o = object.ptr();
    if (object.is_none()) {
        scalar_ = default_dt;
        return;
    }
    bool is_sequence = PyList_Check(o) || PyTuple_Check(o);
    bool is_array = false;
    if (!is_sequence && !PyFloat_Check(o) && !PyLong_Check(o) && PyObject_CheckBuffer(o)) {
        Py_buffer view;
        if (PyObject_GetBuffer(o, &view, PyBUF_ND) == 0) {
            is_array = view.ndim > 0;
            PyBuffer_Release(&view);
        } else {
            PyErr_Clear();
        }
    }
    if (!is_sequence && !is_array) {
        scalar_ = PyFloat_AsDouble(o);
        if (scalar_ == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            raise_type_error("dt must be a number of seconds or an array of N of them, got %s",
                             Py_TYPE(o)->tp_name);
        }
        if (batch && !(std::isfinite(scalar_) && scalar_ > 0.0))
            raise_value_error("dt must be a positive finite number of seconds, got %g", scalar_);
        return;
    }
    if (!batch)
        raise_value_error("dt must be one number for one sample");
    values_.emplace(object, 0, "dt");
    if (values_->rows() != samples)
        raise_value_error("dt has %zd values, the samples are %zd", values_->rows(), samples);
}

namespace {

// numpy.empty and numpy.uint32, looked up once and kept for the process.
PyObject *numpy_attribute(const char *name) {
    nb::object value = nb::module_::import_("numpy").attr(name);
    return value.release().ptr();
}

// The data of a new array: numpy's field (see NumpyArrayFields) or else a buffer request.
void *array_data(PyObject *array) {
    if (numpy_fields_usable(array))
        return reinterpret_cast<const NumpyArrayFields *>(array)->data;
    Py_buffer view;
    if (PyObject_GetBuffer(array, &view, PyBUF_WRITABLE) != 0)
        throw nb::python_error();
    void *data = view.buf;
    PyBuffer_Release(&view); // the array owns the memory
    return data;
}

NewArray new_array(PyObject *shape, PyObject *dtype) {
    static PyObject *empty = numpy_attribute("empty");
    PyObject *args[] = {nullptr, shape, dtype};
    size_t nargs = (dtype ? 2 : 1) | PY_VECTORCALL_ARGUMENTS_OFFSET;
    PyObject *array = PyObject_Vectorcall(empty, args + 1, nargs, nullptr);
    Py_DECREF(shape);
    if (!array)
        throw nb::python_error();
    NewArray result{nb::steal(array), nullptr};
    result.data = array_data(array);
    return result;
}

} // namespace

NewArray new_float64_array(Py_ssize_t rows, Py_ssize_t columns) {
    PyObject *shape = columns == 0 ? PyLong_FromSsize_t(rows)
                                   : Py_BuildValue("(nn)", rows, columns);
    if (!shape)
        throw nb::python_error();
    return new_array(shape, nullptr);
}

namespace {
NewArray new_vector_of(Py_ssize_t rows, PyObject *dtype) {
    PyObject *shape = PyLong_FromSsize_t(rows);
    if (!shape)
        throw nb::python_error();
    return new_array(shape, dtype);
}
} // namespace

NewArray new_uint32_array(Py_ssize_t rows) {
    static PyObject *uint32 = numpy_attribute("uint32");
    return new_vector_of(rows, uint32);
}

NewArray new_bool_array(Py_ssize_t rows) {
    static PyObject *bool_type = numpy_attribute("bool_");
    return new_vector_of(rows, bool_type);
}

NewArray new_int32_array(Py_ssize_t rows) {
    static PyObject *int32 = numpy_attribute("int32");
    return new_vector_of(rows, int32);
}

nb::object as_float64_array(nb::handle object, const char *name) {
    static PyObject *asarray = numpy_attribute("asarray");
    try {
        return nb::borrow(asarray)(object, "dtype"_a = "float64");
    } catch (nb::python_error &) {
        raise_type_error("%s must be an array of numbers or booleans", name);
    }
}

nb::object quaternion_to_array(imufuse_quat q) {
    NewArray out = new_float64_array(4, 0);
    store_quaternion(static_cast<double *>(out.data), q);
    return out.array;
}

nb::object vec3_to_array(imufuse_vec3 v) {
    NewArray out = new_float64_array(3, 0);
    store_vec3(static_cast<double *>(out.data), v);
    return out.array;
}

double finite_number(nb::handle object, const char *name) {
    double value = PyFloat_AsDouble(object.ptr());
    if (value == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        raise_type_error("%s must be a number, got %s", name, Py_TYPE(object.ptr())->tp_name);
    }
    if (!std::isfinite(value))
        raise_value_error("%s must be finite, got %g", name, value);
    return value;
}

} // namespace IMUFUSE_BINDING_NAMESPACE
