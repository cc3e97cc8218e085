// Composition of the St. Venant-Kirchhoff force with x(p) = sum_m x_m p^m at the quadrature
// points (solid_force.hpp). With H(p) = sum_m H_m p^m the Green strain's series is
// E_m = sym H_m + Q_m, Q_m = 1/2 sum_{(a,b)} H_a^T H_b, and P = S + H S gives
//     [P - P_lin]_m = S(Q_m) + sum_{(a,b)} H_a S_b        (ordered pairs, |a|, |b| >= 1),
// S_b = S(sym H_b + Q_b) of an added index. Per index the composer keeps H_m (9 components) and
// S_m (6; Q_m in its place until add() turns it into S_m), split into real and imaginary parts
// (a conjugate index keeps none: it reads its source's, imaginary parts negated),
// component-major, so the pair loop runs over contiguous point ranges in blocks whose
// accumulators stay in L1. Each unordered pair {a, b} is visited once: both orders summed,
//     Q += w (H_a^T H_b + H_b^T H_a) / 2,  T += w (H_a S_b + H_b S_a),  w = 1 (a != b), 1/2 (a = b).
#include "solid_composer.hpp"

#include "point_slots.hpp"

#include <ssmkit/core/error.hpp>
#include "solid_point.hpp"

#include <algorithm>
#include <complex>
#include <string>
#include <vector>

namespace ssmkit::fem {
namespace {

using Index = Eigen::Index;

#if defined(__GNUC__) && !defined(__clang__)
#define SSMKIT_IVDEP _Pragma("GCC ivdep")
#else
#define SSMKIT_IVDEP
#endif

constexpr Index kBlock = 96;  // points per block: accumulators 30 x 96 doubles = 23 KB
constexpr int kH = 9, kS = 6;  // H components (3 i + J), symmetric S components
// Symmetric component of (J, L): xx, yy, zz, yz, xz, xy.
constexpr int kSym[3][3] = {{0, 5, 4}, {5, 1, 3}, {4, 3, 2}};
constexpr int kRow[6] = {0, 1, 2, 1, 0, 0}, kCol[6] = {0, 1, 2, 2, 2, 1};

using detail::PairTerm;

struct Accumulators {
  double q_re[kS][kBlock], q_im[kS][kBlock], t_re[kH][kBlock], t_im[kH][kBlock];
  void zero(Index n) {
    for (int c = 0; c < kS; ++c) std::fill_n(q_re[c], n, 0.0), std::fill_n(q_im[c], n, 0.0);
    for (int c = 0; c < kH; ++c) std::fill_n(t_re[c], n, 0.0), std::fill_n(t_im[c], n, 0.0);
  }
};

// A stored index: [H_re (9 P) | H_im (9 P) | S_re (6 P) | S_im (6 P)], component c of point p at c P + p.
// SA, SB = -1: that side is a conjugate index read from its source's values (imaginary parts negated).
template <int SA, int SB>
void signed_pair_kernel(const PairTerm& pair, Index points, Index p0, Index n, Accumulators& acc) {
  constexpr double sa = SA, sb = SB;
  const auto h_re = [&](const double* s, int c) { return s + c * points + p0; };
  const auto h_im = [&](const double* s, int c) { return s + (kH + c) * points + p0; };
  const auto s_re = [&](const double* s, int c) { return s + (2 * kH + c) * points + p0; };
  const auto s_im = [&](const double* s, int c) { return s + (2 * kH + kS + c) * points + p0; };
  const double half = pair.weight / 2, w = pair.weight;
  // Q_JL += w/2 sum_i (Ha_iJ Hb_iL + Hb_iJ Ha_iL)
  for (int c = 0; c < kS; ++c) {
    const int J = kRow[c], L = kCol[c];
    double* __restrict qr = acc.q_re[c];
    double* __restrict qi = acc.q_im[c];
    for (int i = 0; i < 3; ++i) {
      const double* __restrict aJr = h_re(pair.a, 3 * i + J);
      const double* __restrict aJi = h_im(pair.a, 3 * i + J);
      const double* __restrict aLr = h_re(pair.a, 3 * i + L);
      const double* __restrict aLi = h_im(pair.a, 3 * i + L);
      const double* __restrict bJr = h_re(pair.b, 3 * i + J);
      const double* __restrict bJi = h_im(pair.b, 3 * i + J);
      const double* __restrict bLr = h_re(pair.b, 3 * i + L);
      const double* __restrict bLi = h_im(pair.b, 3 * i + L);
      SSMKIT_IVDEP
      for (Index q = 0; q < n; ++q) {
        const double aJi_q = sa * aJi[q], aLi_q = sa * aLi[q], bJi_q = sb * bJi[q], bLi_q = sb * bLi[q];
        qr[q] += half * (aJr[q] * bLr[q] - aJi_q * bLi_q + bJr[q] * aLr[q] - bJi_q * aLi_q);
        qi[q] += half * (aJr[q] * bLi_q + aJi_q * bLr[q] + bJr[q] * aLi_q + bJi_q * aLr[q]);
      }
    }
  }
  // T_iJ += w sum_K (Ha_iK Sb_KJ + Hb_iK Sa_KJ)
  for (int i = 0; i < 3; ++i)
    for (int J = 0; J < 3; ++J) {
      double* __restrict tr = acc.t_re[3 * i + J];
      double* __restrict ti = acc.t_im[3 * i + J];
      for (int K = 0; K < 3; ++K) {
        const int c = kSym[K][J];
        const double* __restrict ar = h_re(pair.a, 3 * i + K);
        const double* __restrict ai = h_im(pair.a, 3 * i + K);
        const double* __restrict br = h_re(pair.b, 3 * i + K);
        const double* __restrict bi = h_im(pair.b, 3 * i + K);
        const double* __restrict sar = s_re(pair.a, c);
        const double* __restrict sai = s_im(pair.a, c);
        const double* __restrict sbr = s_re(pair.b, c);
        const double* __restrict sbi = s_im(pair.b, c);
        SSMKIT_IVDEP
        for (Index q = 0; q < n; ++q) {
          const double ai_q = sa * ai[q], sai_q = sa * sai[q], bi_q = sb * bi[q], sbi_q = sb * sbi[q];
          tr[q] += w * (ar[q] * sbr[q] - ai_q * sbi_q + br[q] * sar[q] - bi_q * sai_q);
          ti[q] += w * (ar[q] * sbi_q + ai_q * sbr[q] + br[q] * sai_q + bi_q * sar[q]);
        }
      }
    }
}

void pair_kernel(const PairTerm& pair, Index points, Index p0, Index n, Accumulators& acc) {
  detail::with_conjugation_signs(pair, [&](auto sa, auto sb) { signed_pair_kernel<decltype(sa)::value, decltype(sb)::value>(pair, points, p0, n, acc); });
}

class SolidComposer final : public ForceComposer {
 public:
  explicit SolidComposer(const SolidForce& force)
      : force_(force),
        points_(force.point_count()),
        slots_(static_cast<std::size_t>(2 * (kH + kS) * points_), force.dof()),
        acc_(std::make_unique<Accumulators>()) {}

  void add(Index m, const Eigen::Ref<const Eigen::VectorXcd>& x) override {
    double* d = slots_.for_add(m, x.size(), "add");  // a linear index: Q_m = 0
    const LameConstants& l = force_.data().lame;
    const std::complex<double>* xs = x.data();
    const int per_element = force_.points_per_element();
    for (Index e = 0; e < force_.element_count(); ++e)
      for (int g = 0; g < per_element; ++g) {
        const Index p = e * per_element + g;
        const Eigen::Matrix3cd H = detail::solid_gradient<std::complex<double>>(force_, e, g, xs);
        for (int c = 0; c < kH; ++c) {
          d[c * points_ + p] = H(c / 3, c % 3).real();
          d[(kH + c) * points_ + p] = H(c / 3, c % 3).imag();
        }
        std::complex<double> E[kS];  // sym H + Q_m
        for (int c = 0; c < kS; ++c)
          E[c] = (H(kRow[c], kCol[c]) + H(kCol[c], kRow[c])) / 2.0 +
                 std::complex<double>(d[(2 * kH + c) * points_ + p], d[(2 * kH + kS + c) * points_ + p]);
        const std::complex<double> trace = E[0] + E[1] + E[2];
        for (int c = 0; c < kS; ++c) {
          const std::complex<double> s = 2 * l.mu * E[c] + (c < 3 ? l.lambda * trace : 0.0);
          d[(2 * kH + c) * points_ + p] = s.real();
          d[(2 * kH + kS + c) * points_ + p] = s.imag();
        }
      }
    slots_.added(m);
  }

  void add_conjugate(Index m, Index source, const Eigen::Ref<const Eigen::VectorXcd>& x,
                     std::span<const std::array<Index, 2>>, std::span<const std::array<Index, 3>>) override {
    // H and S are real-linear in x (Q of the conjugate splittings is conj Q): m's values are
    // source's with the imaginary parts negated, read so by the pair kernel, not stored again.
    slots_.alias_conjugate(m, source, x.size());
  }

  void compose(Index m, std::span<const std::array<Index, 2>> pairs, std::span<const std::array<Index, 3>>,
               Eigen::Ref<Eigen::VectorXcd> out) override {
    double* pending = slots_.for_compose(m, pairs, out.size(), terms_) + 2 * kH * points_;  // Q_m until add(m)
    const LameConstants& l = force_.data().lame;
    const int per_element = force_.points_per_element();
    std::complex<double>* o = out.data();
    out.setZero();
    Accumulators& acc = *acc_;
    for (Index p0 = 0; p0 < points_; p0 += kBlock) {
      const Index n = std::min(kBlock, points_ - p0);
      acc.zero(n);
      for (const PairTerm& term : terms_) pair_kernel(term, points_, p0, n, acc);
      for (Index q = 0; q < n; ++q) {
        const Index p = p0 + q;
        std::complex<double> Q[kS];
        for (int c = 0; c < kS; ++c) {
          pending[c * points_ + p] = acc.q_re[c][q];
          pending[(kS + c) * points_ + p] = acc.q_im[c][q];
          Q[c] = {acc.q_re[c][q], acc.q_im[c][q]};
        }
        const std::complex<double> trace = Q[0] + Q[1] + Q[2];
        Eigen::Matrix3cd P;
        for (int i = 0; i < 3; ++i)
          for (int J = 0; J < 3; ++J) {
            const int c = kSym[i][J];
            P(i, J) = std::complex<double>(acc.t_re[3 * i + J][q], acc.t_im[3 * i + J][q]) + 2 * l.mu * Q[c] +
                      (i == J ? l.lambda * trace : 0.0);
          }
        detail::solid_scatter<std::complex<double>>(force_, p / per_element, static_cast<int>(p % per_element), P, o);
      }
    }
  }

  std::size_t bytes_per_index() const override { return slots_.bytes_per_index(); }
  std::size_t bytes_per_conjugate_index() const override { return 0; }  // an alias
  std::size_t bytes() const override { return slots_.bytes(); }

 private:
  const SolidForce& force_;
  Index points_;
  detail::PointSlots slots_;
  std::vector<PairTerm> terms_;
  std::unique_ptr<Accumulators> acc_;
};

}  // namespace

std::unique_ptr<ForceComposer> make_solid_composer(const SolidForce& force) { return std::make_unique<SolidComposer>(force); }

}  // namespace ssmkit::fem
