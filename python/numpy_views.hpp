// Results handed to numpy: large matrices as read-only views onto the C++ object that owns them
// (no copy; the array's base is that object's Python handle, so the owner lives while any view
// does), and tables of structs as numpy columns.
#pragma once

#include <ssmkit/core/error.hpp>

#include <Eigen/Core>
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <complex>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace ssmkit::python {

namespace py = pybind11;

/// A read-only numpy view of a column-major Eigen matrix (rows x cols; a vector: 1-D) that lives
/// inside the C++ object `owner` wraps: the array's base is `owner`, which it keeps alive.
template <class Derived>
py::array view_of(const Eigen::PlainObjectBase<Derived>& m, py::handle owner) {
  using Scalar = typename Derived::Scalar;
  static_assert(!Derived::IsRowMajor || Derived::ColsAtCompileTime == 1, "column-major matrices only");
  const auto size = static_cast<py::ssize_t>(sizeof(Scalar));
  py::array a = Derived::ColsAtCompileTime == 1
                    ? py::array(py::dtype::of<Scalar>(), {static_cast<py::ssize_t>(m.rows())}, {size}, m.data(), owner)
                    : py::array(py::dtype::of<Scalar>(), {static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())},
                                {size, size * static_cast<py::ssize_t>(m.rows())}, m.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// One field of every row as a 1-D numpy array (a copy: tables are small).
template <class Row, class Field>
auto column(const std::vector<Row>& rows, Field field) {
  using Value = std::decay_t<decltype(field(rows.front()))>;
  py::array_t<Value> a(static_cast<py::ssize_t>(rows.size()));
  auto* out = a.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) out[i] = field(rows[i]);
  return a;
}

/// A vector field of every row as a rows x length array (a copy); `length` is what every row holds
/// (an ssmkit::Error otherwise: a table is rectangular).
template <class Row, class Field>
py::array_t<double> matrix_column(const std::vector<Row>& rows, Field field, Eigen::Index length, const std::string& name) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(length)});
  auto out = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Eigen::VectorXd& v = field(rows[i]);
    require(v.size() == length, name + " row " + std::to_string(i), v.size(), "values for " + std::to_string(length) + " columns");
    for (Eigen::Index k = 0; k < length; ++k) out(static_cast<py::ssize_t>(i), k) = v(k);
  }
  return a;
}

/// A complex matrix field of every row (outputs x harmonics) as a rows x outputs x harmonics array (a copy), each
/// row's matrix at the front of its slice; NaN where a row holds fewer (a row without any: the whole slice NaN).
template <class Row, class Field>
py::array_t<std::complex<double>> complex_matrix_column(const std::vector<Row>& rows, Field field) {
  Eigen::Index n_rows = 0, n_cols = 0;
  for (const Row& r : rows) {
    n_rows = std::max(n_rows, field(r).rows());
    n_cols = std::max(n_cols, field(r).cols());
  }
  py::array_t<std::complex<double>> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(n_rows), static_cast<py::ssize_t>(n_cols)});
  auto out = a.mutable_unchecked<3>();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Eigen::MatrixXcd& C = field(rows[i]);
    for (Eigen::Index r = 0; r < n_rows; ++r)
      for (Eigen::Index k = 0; k < n_cols; ++k)
        out(static_cast<py::ssize_t>(i), r, k) = r < C.rows() && k < C.cols() ? C(r, k) : std::complex<double>(nan, nan);
  }
  return a;
}

/// Strings of every row as a list.
template <class Row, class Field>
py::list string_column(const std::vector<Row>& rows, Field field) {
  py::list l;
  for (const Row& r : rows) l.append(std::string(field(r)));
  return l;
}

}  // namespace ssmkit::python
