#include <ssmkit/core/nonlinear_force.hpp>

#include <ssmkit/core/error.hpp>

#include <string>
#include <vector>

namespace ssmkit {
namespace {

// The generic composer: keeps every added coefficient and sums the multilinear forms, one
// unordered pair or triple at a time (the forms are symmetric, so each ordered permutation
// class is evaluated once and weighted by its multiplicity).
class GenericComposer final : public ForceComposer {
 public:
  explicit GenericComposer(const NonlinearForce& force) : force_(force), term_(force.dof()) {}

  void add(Eigen::Index m, const Eigen::Ref<const Eigen::VectorXcd>& x) override {
    require(x.size() == force_.dof(), "ForceComposer::add coefficient length", x.size(),
            "need the force's N = " + std::to_string(force_.dof()));
    if (m >= static_cast<Eigen::Index>(x_.size())) x_.resize(static_cast<std::size_t>(m) + 1);
    x_[static_cast<std::size_t>(m)] = x;
  }

  void add_conjugate(Eigen::Index m, Eigen::Index, const Eigen::Ref<const Eigen::VectorXcd>& x,
                     std::span<const std::array<Eigen::Index, 2>>, std::span<const std::array<Eigen::Index, 3>>) override {
    add(m, x);  // nothing but x is kept
  }

  void compose(Eigen::Index, std::span<const std::array<Eigen::Index, 2>> pairs,
               std::span<const std::array<Eigen::Index, 3>> triples, Eigen::Ref<Eigen::VectorXcd> out) override {
    out.setZero();
    for (const auto& [a, b] : pairs) {
      if (a > b) continue;  // (b, a) counted with (a, b)
      force_.quadratic(at(a), at(b), term_);
      out += (a == b ? 1.0 : 2.0) * term_;
    }
    for (const auto& [a, b, c] : triples) {
      if (a > b || b > c) continue;  // the sorted representative of each permutation class
      force_.cubic(at(a), at(b), at(c), term_);
      const double permutations = (a == b && b == c) ? 1.0 : (a == b || b == c) ? 3.0 : 6.0;
      out += permutations * term_;
    }
  }

  std::size_t bytes_per_index() const override { return static_cast<std::size_t>(force_.dof()) * sizeof(std::complex<double>); }
  std::size_t bytes() const override {
    std::size_t total = 0;
    for (const auto& x : x_) total += static_cast<std::size_t>(x.size()) * sizeof(std::complex<double>);
    return total;
  }

 private:
  const Eigen::VectorXcd& at(Eigen::Index k) const {
    require(k >= 0 && k < static_cast<Eigen::Index>(x_.size()) && x_[static_cast<std::size_t>(k)].size() > 0,
            "ForceComposer index", k, "an index added before it is used in a splitting");
    return x_[static_cast<std::size_t>(k)];
  }

  const NonlinearForce& force_;
  std::vector<Eigen::VectorXcd> x_;
  Eigen::VectorXcd term_;
};

}  // namespace

std::unique_ptr<ForceComposer> NonlinearForce::make_composer() const { return std::make_unique<GenericComposer>(*this); }

Eigen::VectorXcd composition_coefficient(const NonlinearForce& force, const Eigen::Ref<const Eigen::MatrixXcd>& coefficients,
                                         std::span<const std::array<int, 2>> pairs,
                                         std::span<const std::array<int, 3>> triples) {
  const Eigen::Index n = force.dof();
  require(coefficients.rows() == n, "composition_coefficient.coefficients.rows", coefficients.rows(),
          "need the force's N = " + std::to_string(n));
  const auto check = [&](int k) {
    require(k >= 0 && k < coefficients.cols(), "composition_coefficient index", k,
            "need a column of coefficients in [0, " + std::to_string(coefficients.cols()) + ")");
  };
  Eigen::VectorXcd sum = Eigen::VectorXcd::Zero(n), term(n);
  for (const auto& [a, b] : pairs) {
    check(a), check(b);
    force.quadratic(coefficients.col(a), coefficients.col(b), term);
    sum += term;
  }
  for (const auto& [a, b, c] : triples) {
    check(a), check(b), check(c);
    force.cubic(coefficients.col(a), coefficients.col(b), coefficients.col(c), term);
    sum += term;
  }
  return sum;
}

}  // namespace ssmkit
