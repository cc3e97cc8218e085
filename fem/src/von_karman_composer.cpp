// Composition of the von Kármán force with x(p) = sum_m x_m p^m at the quadrature points
// (von_karman_force.hpp). With t(p) = G x(p), a(p) = Bm x(p) and, per index m,
//     S_m = sum_{(a,b)} S(t_a, t_b),   N_m = W (a_m + S_m / 2),
// the series of S(t(p)) and N(p) = W (a(p) + S(t(p))/2) are sum_m S_m p^m and sum_m N_m p^m, so
//     [f∘x]_m = Bm^T W S_m / 2 + G^T sum_{(a,b)} J(t_a)^T N_b        (ordered pairs, |a|, |b| >= 1).
// N_b of a linear index is W a_b; the cubic part of f enters through S_b of the composed b.
// Per index the composer keeps t_m and N_m (S_m until add() turns it into N_m), split into real
// and imaginary parts and stored component-major, so the pair loop runs over contiguous point
// ranges; the points are processed in blocks whose accumulators stay in L1. Each unordered pair
// {a, b} is visited once: S(t_a, t_b) is symmetric and J(t_a)^T N_b + J(t_b)^T N_a is the
// contribution of both orders. A conjugate index holds nothing: it reads its source's values,
// the kernels negating the imaginary parts.
#include "von_karman_composer.hpp"

#include "point_slots.hpp"

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/von_karman_force.hpp>

#include <algorithm>
#include <complex>
#include <string>
#include <vector>

namespace ssmkit::fem {
namespace {

using Index = Eigen::Index;
using RowMatrix = VonKarmanForce::RowMatrix;

// GCC does not vectorise the plate kernel on its own (too many streams for its alias analysis);
// the __restrict pointers below make the promise that ivdep states.
#if defined(__GNUC__) && !defined(__clang__)
#define SSMKIT_IVDEP _Pragma("GCC ivdep")
#else
#define SSMKIT_IVDEP
#endif

constexpr Index kBlock = 256;  // points per block: plate accumulators 10 x 256 doubles = 20 KB

// One unordered pair {a, b} of stored indices with the weight of its ordered pairs: 1 for
// a != b (both orders summed inside the kernel), 1/2 for a == b.
using detail::PairTerm;

// Accumulators of one block: S (r components) and g = sum J(t_a)^T N_b (s components), real and
// imaginary parts, component-major with stride kBlock.
template <int R, int S>
struct Accumulators {
  double s_re[R][kBlock], s_im[R][kBlock], g_re[S][kBlock], g_im[S][kBlock];
  void zero(Index n) {
    for (int i = 0; i < R; ++i) std::fill_n(s_re[i], n, 0.0), std::fill_n(s_im[i], n, 0.0);
    for (int c = 0; c < S; ++c) std::fill_n(g_re[c], n, 0.0), std::fill_n(g_im[c], n, 0.0);
  }
};

// Kernels: add the pair's S and g to the accumulators for points [p0, p0 + n). A stored index
// is [t_re (S P) | t_im (S P) | N_re (R P) | N_im (R P)], component c of point p at c P + p.
// SA, SB = -1: that side is a conjugate index read from its source's values (imaginary parts negated).
template <int SA, int SB>
void beam_pair(const PairTerm& pair, Index points, Index p0, Index n, Accumulators<1, 1>& acc) {
  constexpr double sa = SA, sb = SB;
  const double* __restrict ar = pair.a + p0;
  const double* __restrict ai = pair.a + points + p0;
  const double* __restrict nar = pair.a + 2 * points + p0;
  const double* __restrict nai = pair.a + 3 * points + p0;
  const double* __restrict br = pair.b + p0;
  const double* __restrict bi = pair.b + points + p0;
  const double* __restrict nbr = pair.b + 2 * points + p0;
  const double* __restrict nbi = pair.b + 3 * points + p0;
  double* __restrict sr = acc.s_re[0];
  double* __restrict si = acc.s_im[0];
  double* __restrict gr = acc.g_re[0];
  double* __restrict gi = acc.g_im[0];
  const double w = pair.weight, w2 = 2 * pair.weight;
  SSMKIT_IVDEP
  for (Index q = 0; q < n; ++q) {
    const double ai_q = sa * ai[q], nai_q = sa * nai[q], bi_q = sb * bi[q], nbi_q = sb * nbi[q];
    // S = t_a t_b; J(t)^T n = t n
    sr[q] += w2 * (ar[q] * br[q] - ai_q * bi_q);
    si[q] += w2 * (ar[q] * bi_q + ai_q * br[q]);
    gr[q] += w * (ar[q] * nbr[q] - ai_q * nbi_q + br[q] * nar[q] - bi_q * nai_q);
    gi[q] += w * (ar[q] * nbi_q + ai_q * nbr[q] + br[q] * nai_q + bi_q * nar[q]);
  }
}

template <int SA, int SB>
void plate_pair(const PairTerm& pair, Index points, Index p0, Index n, Accumulators<3, 2>& acc) {
  constexpr double sa = SA, sb = SB;
  // t = (t0, t1) = (w_x, w_y); S(t, u) = (t0 u0, t1 u1, t0 u1 + t1 u0);
  // J(t)^T n = (t0 n0 + t1 n2, t1 n1 + t0 n2)
  const double* __restrict a0r = pair.a + p0;
  const double* __restrict a1r = pair.a + points + p0;
  const double* __restrict a0i = pair.a + 2 * points + p0;
  const double* __restrict a1i = pair.a + 3 * points + p0;
  const double* __restrict na0r = pair.a + 4 * points + p0;
  const double* __restrict na1r = pair.a + 5 * points + p0;
  const double* __restrict na2r = pair.a + 6 * points + p0;
  const double* __restrict na0i = pair.a + 7 * points + p0;
  const double* __restrict na1i = pair.a + 8 * points + p0;
  const double* __restrict na2i = pair.a + 9 * points + p0;
  const double* __restrict b0r = pair.b + p0;
  const double* __restrict b1r = pair.b + points + p0;
  const double* __restrict b0i = pair.b + 2 * points + p0;
  const double* __restrict b1i = pair.b + 3 * points + p0;
  const double* __restrict nb0r = pair.b + 4 * points + p0;
  const double* __restrict nb1r = pair.b + 5 * points + p0;
  const double* __restrict nb2r = pair.b + 6 * points + p0;
  const double* __restrict nb0i = pair.b + 7 * points + p0;
  const double* __restrict nb1i = pair.b + 8 * points + p0;
  const double* __restrict nb2i = pair.b + 9 * points + p0;
  double* __restrict s0r = acc.s_re[0];
  double* __restrict s1r = acc.s_re[1];
  double* __restrict s2r = acc.s_re[2];
  double* __restrict s0i = acc.s_im[0];
  double* __restrict s1i = acc.s_im[1];
  double* __restrict s2i = acc.s_im[2];
  double* __restrict g0r = acc.g_re[0];
  double* __restrict g1r = acc.g_re[1];
  double* __restrict g0i = acc.g_im[0];
  double* __restrict g1i = acc.g_im[1];
  const double w = pair.weight, w2 = 2 * pair.weight;
  SSMKIT_IVDEP
  for (Index q = 0; q < n; ++q) {
    const double a0i_q = sa * a0i[q], a1i_q = sa * a1i[q], na0i_q = sa * na0i[q], na1i_q = sa * na1i[q], na2i_q = sa * na2i[q];
    const double b0i_q = sb * b0i[q], b1i_q = sb * b1i[q], nb0i_q = sb * nb0i[q], nb1i_q = sb * nb1i[q], nb2i_q = sb * nb2i[q];
    s0r[q] += w2 * (a0r[q] * b0r[q] - a0i_q * b0i_q);
    s0i[q] += w2 * (a0r[q] * b0i_q + a0i_q * b0r[q]);
    s1r[q] += w2 * (a1r[q] * b1r[q] - a1i_q * b1i_q);
    s1i[q] += w2 * (a1r[q] * b1i_q + a1i_q * b1r[q]);
    s2r[q] += w2 * (a0r[q] * b1r[q] - a0i_q * b1i_q + a1r[q] * b0r[q] - a1i_q * b0i_q);
    s2i[q] += w2 * (a0r[q] * b1i_q + a0i_q * b1r[q] + a1r[q] * b0i_q + a1i_q * b0r[q]);
    // J(t_a)^T N_b + J(t_b)^T N_a
    g0r[q] += w * (a0r[q] * nb0r[q] - a0i_q * nb0i_q + a1r[q] * nb2r[q] - a1i_q * nb2i_q +
                   b0r[q] * na0r[q] - b0i_q * na0i_q + b1r[q] * na2r[q] - b1i_q * na2i_q);
    g0i[q] += w * (a0r[q] * nb0i_q + a0i_q * nb0r[q] + a1r[q] * nb2i_q + a1i_q * nb2r[q] +
                   b0r[q] * na0i_q + b0i_q * na0r[q] + b1r[q] * na2i_q + b1i_q * na2r[q]);
    g1r[q] += w * (a1r[q] * nb1r[q] - a1i_q * nb1i_q + a0r[q] * nb2r[q] - a0i_q * nb2i_q +
                   b1r[q] * na1r[q] - b1i_q * na1i_q + b0r[q] * na2r[q] - b0i_q * na2i_q);
    g1i[q] += w * (a1r[q] * nb1i_q + a1i_q * nb1r[q] + a0r[q] * nb2i_q + a0i_q * nb2r[q] +
                   b1r[q] * na1i_q + b1i_q * na1r[q] + b0r[q] * na2i_q + b0i_q * na2r[q]);
  }
}

template <int R, int S>
void pair_kernel(const PairTerm& pair, Index points, Index p0, Index n, Accumulators<R, S>& acc) {
  detail::with_conjugation_signs(pair, [&](auto sa, auto sb) {
    if constexpr (R == 1)
      beam_pair<decltype(sa)::value, decltype(sb)::value>(pair, points, p0, n, acc);
    else
      plate_pair<decltype(sa)::value, decltype(sb)::value>(pair, points, p0, n, acc);
  });
}

// Row `row` of a compressed row-major matrix times x (complex).
std::complex<double> row_times(const RowMatrix& a, Index row, const std::complex<double>* x) {
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* value = a.valuePtr();
  std::complex<double> sum = 0;
  for (int k = outer[row]; k < outer[row + 1]; ++k) sum += value[k] * x[inner[k]];
  return sum;
}

// out += v * (row `row` of a)^T.
void scatter_row(const RowMatrix& a, Index row, std::complex<double> v, std::complex<double>* out) {
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* value = a.valuePtr();
  for (int k = outer[row]; k < outer[row + 1]; ++k) out[inner[k]] += value[k] * v;
}

template <int R, int S>
class VonKarmanComposer final : public ForceComposer {
 public:
  explicit VonKarmanComposer(const VonKarmanForce& force)
      : force_(force),
        points_(force.point_count()),
        slots_(static_cast<std::size_t>(2 * (R + S) * points_), force.dof()),
        acc_(std::make_unique<Accumulators<R, S>>()) {}

  // A slot: t (re, im), then N (re, im); S_m in N's place while composed.
  void add(Index m, const Eigen::Ref<const Eigen::VectorXcd>& x) override {
    double* t = slots_.for_add(m, x.size(), "add");  // a linear index: S_m = 0
    const RowMatrix& bm = force_.membrane_operator();
    const RowMatrix& g = force_.slope_operator();
    const double* weights = force_.weighted_dm().data();
    const std::complex<double>* xs = x.data();
    double* nn = t + 2 * S * points_;
    for (Index p = 0; p < points_; ++p) {
      for (int c = 0; c < S; ++c) {
        const std::complex<double> tc = row_times(g, p * S + c, xs);
        t[c * points_ + p] = tc.real();
        t[(S + c) * points_ + p] = tc.imag();
      }
      std::complex<double> eps[R];  // a_m + S_m / 2
      for (int i = 0; i < R; ++i)
        eps[i] = row_times(bm, p * R + i, xs) + 0.5 * std::complex<double>(nn[i * points_ + p], nn[(R + i) * points_ + p]);
      const double* w = weights + p * R * R;
      for (int i = 0; i < R; ++i) {
        std::complex<double> ni = 0;
        for (int j = 0; j < R; ++j) ni += w[i * R + j] * eps[j];
        nn[i * points_ + p] = ni.real();
        nn[(R + i) * points_ + p] = ni.imag();
      }
    }
    slots_.added(m);
  }

  // t = G x and N = W (a + S / 2) are real-linear in x (the conjugate's splittings give conj S):
  // the conjugate index reads the source's values with the imaginary parts negated, nothing
  // composed or stored for it.
  void add_conjugate(Index m, Index source, const Eigen::Ref<const Eigen::VectorXcd>& x, std::span<const std::array<Index, 2>>,
                     std::span<const std::array<Index, 3>>) override {
    slots_.alias_conjugate(m, source, x.size());
  }

  void compose(Index m, std::span<const std::array<Index, 2>> pairs, std::span<const std::array<Index, 3>>,
               Eigen::Ref<Eigen::VectorXcd> out) override {
    double* pending = slots_.for_compose(m, pairs, out.size(), terms_) + 2 * S * points_;  // S_m until add(m)
    const RowMatrix& bm = force_.membrane_operator();
    const RowMatrix& g = force_.slope_operator();
    const double* weights = force_.weighted_dm().data();
    std::complex<double>* o = out.data();
    out.setZero();
    Accumulators<R, S>& acc = *acc_;
    for (Index p0 = 0; p0 < points_; p0 += kBlock) {
      const Index n = std::min(kBlock, points_ - p0);
      acc.zero(n);
      for (const PairTerm& term : terms_) pair_kernel<R, S>(term, points_, p0, n, acc);
      for (Index q = 0; q < n; ++q) {
        const Index p = p0 + q;
        std::complex<double> half_s[R];
        for (int i = 0; i < R; ++i) {
          pending[i * points_ + p] = acc.s_re[i][q];
          pending[(R + i) * points_ + p] = acc.s_im[i][q];
          half_s[i] = 0.5 * std::complex<double>(acc.s_re[i][q], acc.s_im[i][q]);
        }
        const double* w = weights + p * R * R;
        for (int i = 0; i < R; ++i) {
          std::complex<double> mi = 0;  // (W S_m / 2)_i
          for (int j = 0; j < R; ++j) mi += w[i * R + j] * half_s[j];
          scatter_row(bm, p * R + i, mi, o);
        }
        for (int c = 0; c < S; ++c) scatter_row(g, p * S + c, {acc.g_re[c][q], acc.g_im[c][q]}, o);
      }
    }
  }

  std::size_t bytes_per_index() const override { return slots_.bytes_per_index(); }
  std::size_t bytes_per_conjugate_index() const override { return 0; }  // an alias
  std::size_t bytes() const override { return slots_.bytes(); }

 private:
  const VonKarmanForce& force_;
  Index points_;
  detail::PointSlots slots_;
  std::vector<PairTerm> terms_;
  std::unique_ptr<Accumulators<R, S>> acc_;
};

}  // namespace

std::unique_ptr<ForceComposer> make_von_karman_composer(const VonKarmanForce& force) {
  switch (force.kind()) {
    case VonKarmanKind::beam: return std::make_unique<VonKarmanComposer<1, 1>>(force);
    case VonKarmanKind::plate: return std::make_unique<VonKarmanComposer<3, 2>>(force);
    default:
      // TriShellElement's strain (6 slopes, the extra in-plane shear product) has no point kernel
      // yet: the generic composer (one quadratic/cubic evaluation per pair/triple) is exact.
      return force.NonlinearForce::make_composer();
  }
}

}  // namespace ssmkit::fem
