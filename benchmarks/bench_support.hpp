// Helpers shared by the benchmarks (benchmarks/*.cpp): command-line options, the shipped models
// and test matrices (timers and memory: ssmkit/core/timing.hpp, ssmkit/core/process_usage.hpp).
#pragma once

#include <Eigen/SparseCore>
#include <unsupported/Eigen/KroneckerProduct>

#include <ssmkit/core/process_usage.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <complex>

#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace ssmkit::bench {

using ssmkit::peak_rss_mb;

/// A benchmark's `--key value` options, each of `keys`; a key without a value or one not in
/// `keys` ends the program with exit status 2, saying so and listing the keys it takes.
class Options {
 public:
  Options(const std::string& program, int argc, char** argv, const std::vector<std::string>& keys) {
    std::string list;
    for (const std::string& k : keys) list += (list.empty() ? "" : ", ") + k;
    for (int i = 1; i < argc; i += 2) {
      const std::string key = argv[i];
      bool known = false;
      for (const std::string& k : keys) known = known || k == key;
      if (!known) fail(program + ": unknown option " + key + " (" + list + ")");
      if (i + 1 >= argc) fail(program + ": " + key + " needs a value");
      values_[key] = argv[i + 1];
    }
  }
  [[nodiscard]] std::string text(const std::string& key, const std::string& fallback) const {
    const auto it = values_.find(key);
    return it == values_.end() ? fallback : it->second;
  }
  [[nodiscard]] long integer(const std::string& key, long fallback) const {
    const auto it = values_.find(key);
    return it == values_.end() ? fallback : std::stol(it->second);
  }

 private:
  [[noreturn]] static void fail(const std::string& message) {
    std::cerr << message << '\n';
    std::exit(2);
  }
  std::map<std::string, std::string> values_;
};

/// A shipped config's model (data/configs/<file>, with --set style overrides), built without the
/// positive-definiteness check (the benchmarks' sizes make it slow), and its slowest eigenvalue
/// (shift-invert Lanczos with the config's Rayleigh damping).
struct ShippedModel {
  fem::ModelConfig config;
  fem::FemModel model;
  std::complex<double> lambda_1;
};

inline ShippedModel shipped_model(const std::string& file, const std::vector<std::string>& overrides) {
  fem::ModelConfig config = fem::load_model_config(std::string(SSMKIT_SOURCE_DIR) + "/data/configs/" + file, overrides);
  fem::BuildOptions build;
  build.check_positive_definite = false;
  fem::FemModel model = fem::build_model(config, build);
  ssm::MechanicalSpectrumOptions so;
  so.count = 2;
  so.bound_fastest_decay = false;
  so.rayleigh = ssm::RayleighDamping{config.damping.alpha, config.damping.beta};
  const std::complex<double> lambda_1 = ssm::mechanical_spectrum(model.system, so).eigenvalues(0);
  return {std::move(config), std::move(model), lambda_1};
}

/// The n x n tridiagonal matrix with constant diagonal and off-diagonal.
inline Eigen::SparseMatrix<double> tridiagonal(int n, double diagonal, double off) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, diagonal);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, off);
      t.emplace_back(i + 1, i, off);
    }
  }
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

/// Stiffness and consistent mass of the Laplacian on the unit square, bilinear (Q1) elements on
/// an n x n grid of interior nodes (Dirichlet boundary): K = K1 (x) M1 + M1 (x) K1, M = M1 (x) M1
/// from the 1-D linear-element matrices, both compressed.
struct Q1Laplacian {
  Eigen::SparseMatrix<double> K, M;
};

inline Q1Laplacian q1_laplacian(int n) {
  const double h = 1.0 / (n + 1);
  const Eigen::SparseMatrix<double> k1 = tridiagonal(n, 2 / h, -1 / h), m1 = tridiagonal(n, 4 * h / 6, h / 6);
  Q1Laplacian q;
  q.K = Eigen::kroneckerProduct(k1, m1).eval() + Eigen::kroneckerProduct(m1, k1).eval();
  q.M = Eigen::kroneckerProduct(m1, m1).eval();
  q.K.makeCompressed();
  q.M.makeCompressed();
  return q;
}

}  // namespace ssmkit::bench
