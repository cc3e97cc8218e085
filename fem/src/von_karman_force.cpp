#include <ssmkit/fem/von_karman_force.hpp>

#include "von_karman_composer.hpp"

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <complex>
#include <string>

namespace ssmkit::fem {

namespace {

// S(t1, t2): the symmetric bilinear form with S(t, t) = S(t) (element.hpp).
template <class T>
void slope_product(VonKarmanKind kind, const T* t1, const T* t2, T* out) {
  if (kind == VonKarmanKind::beam) {
    out[0] = t1[0] * t2[0];
  } else {
    out[0] = t1[0] * t2[0];
    out[1] = t1[1] * t2[1];
    out[2] = t1[0] * t2[1] + t1[1] * t2[0];
    if (kind == VonKarmanKind::plate_with_inplane_shear)
      out[2] += t1[2] * t2[3] + t1[3] * t2[2] + t1[4] * t2[5] + t1[5] * t2[4];
  }
}

// J(t)^T n with J(t) = d(S(t)/2)/dt.
template <class T>
void slope_jacobian_transpose(VonKarmanKind kind, const T* t, const T* n, T* out) {
  if (kind == VonKarmanKind::beam) {
    out[0] = t[0] * n[0];
  } else {
    out[0] = t[0] * n[0] + t[1] * n[2];
    out[1] = t[1] * n[1] + t[0] * n[2];
    if (kind == VonKarmanKind::plate_with_inplane_shear)
      for (int c = 2; c < 6; ++c) out[c] = t[c ^ 1] * n[2];  // pairs (2, 3), (4, 5)
  }
}

// d(S_k / 2)/dt_c at t (J(t), r x s, row-major into jm with row stride kMaxSlopes).
constexpr int kMaxSlopes = 6;
void slope_jacobian(VonKarmanKind kind, const double* t, double (*jm)[kMaxSlopes]) {
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < kMaxSlopes; ++c) jm[k][c] = 0;
  if (kind == VonKarmanKind::beam) {
    jm[0][0] = t[0];
    return;
  }
  jm[0][0] = t[0], jm[1][1] = t[1], jm[2][0] = t[1], jm[2][1] = t[0];
  if (kind == VonKarmanKind::plate_with_inplane_shear)
    for (int c = 2; c < 6; ++c) jm[2][c] = t[c ^ 1];
}

// sum_k n_k d^2(S_k / 2)/dt_c dt_d (constant in t).
double slope_hessian(VonKarmanKind kind, const double* n, int c, int d) {
  if (kind == VonKarmanKind::beam) return n[0];
  if (c == d) return c < 2 ? n[c] : 0.0;
  return (c ^ 1) == d ? n[2] : 0.0;  // (0, 1), and for plate_with_inplane_shear (2, 3), (4, 5)
}

template <class T>
void weighted(const double* w, int r, const T* v, T* out) {
  for (int i = 0; i < r; ++i) {
    out[i] = T(0);
    for (int j = 0; j < r; ++j) out[i] += w[i * r + j] * v[j];
  }
}

using RowMatrix = VonKarmanForce::RowMatrix;

Eigen::VectorXcd multiply(const RowMatrix& a, const Eigen::Ref<const Eigen::VectorXcd>& x) {
  const Eigen::VectorXd re = a * x.real(), im = a * x.imag();
  Eigen::VectorXcd y(re.size());
  y.real() = re;
  y.imag() = im;
  return y;
}

Eigen::VectorXcd multiply_transpose(const RowMatrix& a, const Eigen::VectorXcd& x) {
  const Eigen::VectorXd re = a.transpose() * x.real(), im = a.transpose() * x.imag();
  Eigen::VectorXcd y(re.size());
  y.real() = re;
  y.imag() = im;
  return y;
}

}  // namespace

VonKarmanForce::VonKarmanForce(VonKarmanKind kind, RowMatrix Bm, RowMatrix G, std::vector<double> weighted_dm)
    : kind_(kind), r_(kind == VonKarmanKind::beam ? 1 : 3),
      s_(kind == VonKarmanKind::beam ? 1 : kind == VonKarmanKind::plate ? 2 : kMaxSlopes),
      Bm_(std::move(Bm)), G_(std::move(G)), W_(std::move(weighted_dm)) {
  require(Bm_.cols() > 0 && Bm_.cols() == G_.cols(), "VonKarmanForce columns",
          std::to_string(Bm_.cols()) + " (Bm) vs " + std::to_string(G_.cols()) + " (G)", "need Bm and G with N > 0 columns each");
  require(Bm_.rows() % r_ == 0 && G_.rows() % s_ == 0 && Bm_.rows() / r_ == G_.rows() / s_, "VonKarmanForce rows",
          std::to_string(Bm_.rows()) + " (Bm) vs " + std::to_string(G_.rows()) + " (G)",
          "need r P rows in Bm and s P rows in G for the same point count P");
  require(static_cast<Eigen::Index>(W_.size()) == Bm_.rows() / r_ * r_ * r_, "VonKarmanForce weighted_dm.size", W_.size(),
          "need P r^2 values");
  Bm_.makeCompressed();
  G_.makeCompressed();
}

void VonKarmanForce::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const {
  require(x.size() == dof(), "VonKarmanForce.evaluate x.size", x.size(), "need dof = " + std::to_string(dof()));
  const Eigen::VectorXd a = Bm_ * x, t = G_ * x;
  Eigen::VectorXd m(a.size()), g(t.size());
  const Eigen::Index points = point_count();
  double sv[3], half_plus_a[3], n[3];
  for (Eigen::Index p = 0; p < points; ++p) {
    const double* w = W_.data() + p * r_ * r_;
    slope_product(kind_, t.data() + p * s_, t.data() + p * s_, sv);
    for (int i = 0; i < r_; ++i) sv[i] *= 0.5, half_plus_a[i] = sv[i] + a[p * r_ + i];
    weighted(w, r_, sv, m.data() + p * r_);
    weighted(w, r_, half_plus_a, n);
    slope_jacobian_transpose(kind_, t.data() + p * s_, n, g.data() + p * s_);
  }
  f.noalias() = Bm_.transpose() * m;
  f.noalias() += G_.transpose() * g;
}

void VonKarmanForce::point_columns(Eigen::Index p, std::vector<int>& columns) const {
  columns.clear();
  for (int i = 0; i < r_; ++i)
    for (RowMatrix::InnerIterator it(Bm_, p * r_ + i); it; ++it) columns.push_back(static_cast<int>(it.col()));
  for (int i = 0; i < s_; ++i)
    for (RowMatrix::InnerIterator it(G_, p * s_ + i); it; ++it) columns.push_back(static_cast<int>(it.col()));
  std::sort(columns.begin(), columns.end());
  columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
}

Eigen::SparseMatrix<double> VonKarmanForce::tangent(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  require(x.size() == dof(), "VonKarmanForce.tangent x.size", x.size(), "need dof = " + std::to_string(dof()));
  std::call_once(pattern_->once, [this] {
    std::vector<std::vector<int>> rows(dof());
    std::vector<int> cols;
    for (Eigen::Index p = 0; p < point_count(); ++p) {
      point_columns(p, cols);
      for (int c : cols) rows[c].insert(rows[c].end(), cols.begin(), cols.end());
    }
    Eigen::SparseMatrix<double>& m = pattern_->matrix;
    m.resize(dof(), dof());
    std::vector<int> outer(dof() + 1, 0);
    for (Eigen::Index c = 0; c < dof(); ++c) {
      std::sort(rows[c].begin(), rows[c].end());
      rows[c].erase(std::unique(rows[c].begin(), rows[c].end()), rows[c].end());
      outer[c + 1] = outer[c] + static_cast<int>(rows[c].size());
    }
    m.resizeNonZeros(outer.back());
    std::copy(outer.begin(), outer.end(), m.outerIndexPtr());
    for (Eigen::Index c = 0; c < dof(); ++c) std::copy(rows[c].begin(), rows[c].end(), m.innerIndexPtr() + outer[c]);
    std::fill(m.valuePtr(), m.valuePtr() + outer.back(), 0.0);
  });
  // Per point, with A = [Bm_p; G_p] on the point's columns:
  //   K_t,p = A^T [[0, H], [H^T, Q]] A,  H = W_p J_p,  Q = J_p^T W_p J_p + [N_p],  N_p = W_p eps_p,
  // the derivative of Bm^T W S/2 + G^T J^T N (von_karman_force.hpp), scattered into the pattern.
  Eigen::SparseMatrix<double> kt = pattern_->matrix;
  double* values = kt.valuePtr();
  const int* outer = kt.outerIndexPtr();
  const int* inner = kt.innerIndexPtr();
  const Eigen::VectorXd a = Bm_ * x, t = G_ * x;
  std::vector<int> cols;
  Eigen::MatrixXd op, xm, xop, local;
  double sv[3], eps[3], n[3], jm[3][kMaxSlopes];
  const int m = r_ + s_;
  for (Eigen::Index p = 0; p < point_count(); ++p) {
    point_columns(p, cols);
    const int nl = static_cast<int>(cols.size());
    op.setZero(m, nl);
    for (int i = 0; i < r_; ++i)
      for (RowMatrix::InnerIterator it(Bm_, p * r_ + i); it; ++it)
        op(i, std::lower_bound(cols.begin(), cols.end(), static_cast<int>(it.col())) - cols.begin()) += it.value();
    for (int i = 0; i < s_; ++i)
      for (RowMatrix::InnerIterator it(G_, p * s_ + i); it; ++it)
        op(r_ + i, std::lower_bound(cols.begin(), cols.end(), static_cast<int>(it.col())) - cols.begin()) += it.value();
    const double* w = W_.data() + p * r_ * r_;
    const double* tp = t.data() + p * s_;
    slope_product(kind_, tp, tp, sv);
    for (int i = 0; i < r_; ++i) eps[i] = a[p * r_ + i] + 0.5 * sv[i];
    weighted(w, r_, eps, n);
    slope_jacobian(kind_, tp, jm);
    xm.setZero(m, m);
    for (int i = 0; i < r_; ++i)
      for (int c = 0; c < s_; ++c) {
        double h = 0;
        for (int k = 0; k < r_; ++k) h += w[i * r_ + k] * jm[k][c];
        xm(i, r_ + c) = xm(r_ + c, i) = h;
      }
    for (int c = 0; c < s_; ++c)
      for (int d = 0; d < s_; ++d) {
        double q = 0;
        for (int k = 0; k < r_; ++k) q += jm[k][c] * xm(k, r_ + d);
        q += slope_hessian(kind_, n, c, d);
        xm(r_ + c, r_ + d) = q;
      }
    xop.noalias() = xm * op;
    local.noalias() = op.transpose() * xop;
    for (int j = 0; j < nl; ++j) {  // merge the sorted local rows into the sorted column
      int pos = outer[cols[j]];
      for (int i = 0; i < nl; ++i) {
        while (inner[pos] < cols[i]) ++pos;
        values[pos] += local(i, j);
      }
    }
  }
  return kt;
}

void VonKarmanForce::quadratic(const Eigen::Ref<const Eigen::VectorXcd>& x, const Eigen::Ref<const Eigen::VectorXcd>& y,
                               Eigen::Ref<Eigen::VectorXcd> out) const {
  using C = std::complex<double>;
  const Eigen::VectorXcd ax = multiply(Bm_, x), ay = multiply(Bm_, y), tx = multiply(G_, x), ty = multiply(G_, y);
  Eigen::VectorXcd m(ax.size()), g(tx.size());
  C sv[3], wa[3], j1[kMaxSlopes], j2[kMaxSlopes];
  for (Eigen::Index p = 0; p < point_count(); ++p) {
    const double* w = W_.data() + p * r_ * r_;
    slope_product(kind_, tx.data() + p * s_, ty.data() + p * s_, sv);
    for (int i = 0; i < r_; ++i) sv[i] *= 0.5;
    weighted(w, r_, sv, m.data() + p * r_);
    weighted(w, r_, ay.data() + p * r_, wa);
    slope_jacobian_transpose(kind_, tx.data() + p * s_, wa, j1);
    weighted(w, r_, ax.data() + p * r_, wa);
    slope_jacobian_transpose(kind_, ty.data() + p * s_, wa, j2);
    for (int c = 0; c < s_; ++c) g[p * s_ + c] = 0.5 * (j1[c] + j2[c]);
  }
  out = multiply_transpose(Bm_, m) + multiply_transpose(G_, g);
}

void VonKarmanForce::cubic(const Eigen::Ref<const Eigen::VectorXcd>& x, const Eigen::Ref<const Eigen::VectorXcd>& y,
                           const Eigen::Ref<const Eigen::VectorXcd>& z, Eigen::Ref<Eigen::VectorXcd> out) const {
  using C = std::complex<double>;
  const Eigen::VectorXcd tx = multiply(G_, x), ty = multiply(G_, y), tz = multiply(G_, z);
  Eigen::VectorXcd g(tx.size());
  C sv[3], ws[3], jj[kMaxSlopes];
  const C* t[3] = {tx.data(), ty.data(), tz.data()};
  for (Eigen::Index p = 0; p < point_count(); ++p) {
    const double* w = W_.data() + p * r_ * r_;
    for (int c = 0; c < s_; ++c) g[p * s_ + c] = 0;
    for (int k = 0; k < 3; ++k) {  // 1/6 sum over the three pairings J(t_k)^T W S(t_other, t_other')
      slope_product(kind_, t[(k + 1) % 3] + p * s_, t[(k + 2) % 3] + p * s_, sv);
      weighted(w, r_, sv, ws);
      slope_jacobian_transpose(kind_, t[k] + p * s_, ws, jj);
      for (int c = 0; c < s_; ++c) g[p * s_ + c] += jj[c] / 6.0;
    }
  }
  out = multiply_transpose(G_, g);
}

double VonKarmanForce::energy(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  require(x.size() == dof(), "VonKarmanForce.energy x.size", x.size(), "need dof = " + std::to_string(dof()));
  const Eigen::VectorXd a = Bm_ * x, t = G_ * x;
  double e = 0, sv[3], eps[3], n[3], na[3];
  for (Eigen::Index p = 0; p < point_count(); ++p) {
    const double* w = W_.data() + p * r_ * r_;
    slope_product(kind_, t.data() + p * s_, t.data() + p * s_, sv);
    for (int i = 0; i < r_; ++i) eps[i] = a[p * r_ + i] + 0.5 * sv[i];
    weighted(w, r_, eps, n);
    weighted(w, r_, a.data() + p * r_, na);
    for (int i = 0; i < r_; ++i) e += 0.5 * (eps[i] * n[i] - a[p * r_ + i] * na[i]);
  }
  return e;
}

std::unique_ptr<ForceComposer> VonKarmanForce::make_composer() const { return make_von_karman_composer(*this); }

std::size_t VonKarmanForce::memory_bytes() const {
  const auto bytes = [](const RowMatrix& a) {
    return static_cast<std::size_t>(a.nonZeros()) * (sizeof(double) + sizeof(int)) + (a.rows() + 1) * sizeof(int);
  };
  return bytes(Bm_) + bytes(G_) + W_.size() * sizeof(double);
}

TensorForce VonKarmanForce::to_tensor_force() const {
  // T2(i,j,k) = f2(e_j, e_k)_i and T3(i,j,k,l) = f3(e_j, e_k, e_l)_i, point by point on the
  // point's local columns; TensorForce merges the contributions of all points.
  std::vector<QuadraticEntry> quadratic;
  std::vector<CubicEntry> cubic;
  std::vector<int> cols, slope_cols;
  for (Eigen::Index p = 0; p < point_count(); ++p) {
    cols.clear();
    slope_cols.clear();
    for (int i = 0; i < r_; ++i)
      for (RowMatrix::InnerIterator it(Bm_, p * r_ + i); it; ++it) cols.push_back(it.col());
    for (int i = 0; i < s_; ++i)
      for (RowMatrix::InnerIterator it(G_, p * s_ + i); it; ++it) cols.push_back(it.col()), slope_cols.push_back(it.col());
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    std::sort(slope_cols.begin(), slope_cols.end());
    slope_cols.erase(std::unique(slope_cols.begin(), slope_cols.end()), slope_cols.end());
    const int nl = static_cast<int>(cols.size());
    Eigen::MatrixXd bl = Eigen::MatrixXd::Zero(r_, nl), gl = Eigen::MatrixXd::Zero(s_, nl);
    const auto local = [&](int col) { return static_cast<int>(std::lower_bound(cols.begin(), cols.end(), col) - cols.begin()); };
    for (int i = 0; i < r_; ++i)
      for (RowMatrix::InnerIterator it(Bm_, p * r_ + i); it; ++it) bl(i, local(it.col())) += it.value();
    for (int i = 0; i < s_; ++i)
      for (RowMatrix::InnerIterator it(G_, p * s_ + i); it; ++it) gl(i, local(it.col())) += it.value();
    const double* w = W_.data() + p * r_ * r_;
    double sv[3], wa[3], j1[kMaxSlopes], j2[kMaxSlopes], m[3], g[kMaxSlopes];
    for (int j = 0; j < nl; ++j)
      for (int k = j; k < nl; ++k) {
        const Eigen::VectorXd tj = gl.col(j), tk = gl.col(k), aj = bl.col(j), ak = bl.col(k);
        slope_product(kind_, tj.data(), tk.data(), sv);
        for (int i = 0; i < r_; ++i) sv[i] *= 0.5;
        weighted(w, r_, sv, m);
        weighted(w, r_, ak.data(), wa);
        slope_jacobian_transpose(kind_, tj.data(), wa, j1);
        weighted(w, r_, aj.data(), wa);
        slope_jacobian_transpose(kind_, tk.data(), wa, j2);
        for (int c = 0; c < s_; ++c) g[c] = 0.5 * (j1[c] + j2[c]);
        const Eigen::VectorXd v = bl.transpose() * Eigen::Map<Eigen::VectorXd>(m, r_) + gl.transpose() * Eigen::Map<Eigen::VectorXd>(g, s_);
        for (int i = 0; i < nl; ++i)
          if (v[i] != 0) quadratic.push_back({cols[i], cols[j], cols[k], v[i]});
      }
    const int ns = static_cast<int>(slope_cols.size());
    for (int j = 0; j < ns; ++j)
      for (int k = j; k < ns; ++k)
        for (int l = k; l < ns; ++l) {
          const int idx[3] = {local(slope_cols[j]), local(slope_cols[k]), local(slope_cols[l])};
          double gsum[kMaxSlopes] = {}, ws[3], jj[kMaxSlopes];
          for (int q = 0; q < 3; ++q) {
            const Eigen::VectorXd t0 = gl.col(idx[q]), t1 = gl.col(idx[(q + 1) % 3]), t2 = gl.col(idx[(q + 2) % 3]);
            slope_product(kind_, t1.data(), t2.data(), sv);
            weighted(w, r_, sv, ws);
            slope_jacobian_transpose(kind_, t0.data(), ws, jj);
            for (int c = 0; c < s_; ++c) gsum[c] += jj[c] / 6.0;
          }
          const Eigen::VectorXd v = gl.transpose() * Eigen::Map<Eigen::VectorXd>(gsum, s_);
          for (int i = 0; i < nl; ++i)
            if (v[i] != 0) cubic.push_back({cols[i], slope_cols[j], slope_cols[k], slope_cols[l], v[i]});
        }
  }
  return TensorForce(dof(), std::move(quadratic), std::move(cubic));
}

}  // namespace ssmkit::fem
