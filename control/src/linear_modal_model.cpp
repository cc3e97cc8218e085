#include <ssmkit/control/linear_modal_model.hpp>

#include <ssmkit/core/error.hpp>

#include <Eigen/QR>

#include <algorithm>
#include <complex>
#include <string>

namespace ssmkit::control {
namespace {

void check_ports(const ssm::MechanicalControlPorts& ports, Eigen::Index n, const PeriodicFeedbackLaw& law) {
  Violations v;
  const auto rows_of = [&](const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
    return std::max(a.rows(), b.rows());
  };
  v.require(ports.inputs.rows() == n && ports.inputs.cols() == law.inputs, "ports.inputs",
            std::to_string(ports.inputs.rows()) + " x " + std::to_string(ports.inputs.cols()),
            "N x inputs = " + std::to_string(n) + " x " + std::to_string(law.inputs));
  v.require(ports.inputs.allFinite(), "ports.inputs", "non-finite", "finite entries");
  const auto check_pair = [&](const char* name, const Eigen::SparseMatrix<double>& x, const Eigen::SparseMatrix<double>& u,
                              Eigen::Index rows) {
    for (const auto* m : {&x, &u}) {
      if (m->rows() == 0 && m->cols() == 0) continue;
      v.require(m->rows() == rows && m->cols() == n, std::string("ports.") + name + (m == &x ? "x" : "v"),
                std::to_string(m->rows()) + " x " + std::to_string(m->cols()),
                std::to_string(rows) + " x " + std::to_string(n) + " or empty");
      bool finite = true;
      for (int k = 0; k < m->outerSize(); ++k)
        for (Eigen::SparseMatrix<double>::InnerIterator it(*m, k); it; ++it) finite = finite && std::isfinite(it.value());
      v.require(finite, std::string("ports.") + name, "non-finite", "finite entries");
    }
  };
  v.require(rows_of(ports.Hx, ports.Hv) == law.outputs, "ports.Hx/Hv rows", rows_of(ports.Hx, ports.Hv),
            "the law's " + std::to_string(law.outputs) + " outputs");
  check_pair("H", ports.Hx, ports.Hv, law.outputs);
  check_pair("O", ports.Ox, ports.Ov, rows_of(ports.Ox, ports.Ov));
  v.throw_if_any("MechanicalControlPorts");
}

/// rows x N block times a dense N x d basis; an empty (0 x 0) block is zero.
Eigen::MatrixXd times(const Eigen::SparseMatrix<double>& a, const Eigen::MatrixXd& basis, Eigen::Index rows) {
  if (a.rows() == 0) return Eigen::MatrixXd::Zero(rows, basis.cols());
  return a * basis;
}

}  // namespace

LinearModalModel linear_modal_model(const ssm::MechanicalSpectrum& spectrum, const std::vector<int>& master,
                                    const PeriodicFeedbackLaw& law, const ssm::MechanicalControlPorts& ports) {
  law.validate();
  const Eigen::Index n = spectrum.dof();
  const int count = static_cast<int>(spectrum.eigenvalues.size());
  require(!master.empty(), "master", "(empty)", "at least one eigenvalue index");
  for (std::size_t a = 0; a < master.size(); ++a) {
    require(master[a] >= 0 && master[a] < count, "master[" + std::to_string(a) + "]", master[a],
            "an eigenvalue index 0.." + std::to_string(count - 1));
    for (std::size_t b = 0; b < a; ++b) require(master[a] != master[b], "master", master[a], "distinct eigenvalue indices");
  }
  check_ports(ports, n, law);

  // One or two real columns per master mode, in the order of `master`.
  std::vector<Eigen::VectorXd> phi_cols, psi_rows;  // Phi columns; rows of Psi^T (length N)
  std::vector<std::vector<double>> lambda_rows;
  std::vector<std::complex<double>> lambdas;
  std::vector<bool> done(master.size(), false);
  for (std::size_t a = 0; a < master.size(); ++a) {
    if (done[a]) continue;
    const int j = master[a];
    const std::complex<double> l = spectrum.eigenvalues(j);
    const Eigen::VectorXcd phi = spectrum.vectors.col(j);
    if (l.imag() != 0) {
      // Its conjugate must be a master too.
      std::size_t partner = master.size();
      for (std::size_t b = 0; b < master.size(); ++b)
        if (b != a && !done[b] && spectrum.mode_of[static_cast<std::size_t>(master[b])] == spectrum.mode_of[static_cast<std::size_t>(j)] &&
            std::abs(spectrum.eigenvalues(master[b]) - std::conj(l)) <= 1e-12 * std::abs(l))
          partner = b;
      require(partner < master.size(), "master", j, "a complex eigenvalue together with its conjugate (a pair split)");
      done[a] = done[partner] = true;
      const bool upper = l.imag() > 0;  // q belongs to the value with Im lambda > 0
      const std::complex<double> lq = upper ? l : std::conj(l);
      const Eigen::VectorXcd fq = upper ? phi : Eigen::VectorXcd(phi.conjugate());
      lambdas.push_back(lq);
      phi_cols.push_back(2 * fq.real());
      phi_cols.push_back(-2 * fq.imag());
      psi_rows.push_back(fq.real());
      psi_rows.push_back(fq.imag());
      lambda_rows.push_back({lq.real(), -lq.imag()});
      lambda_rows.push_back({lq.imag(), lq.real()});
    } else {
      // x = r p with r real, phi = c r: p' = lambda p + c phi^T g (c^2 = 1 / r^T (C + 2 lambda M) r is real).
      done[a] = true;
      const Eigen::VectorXd r = phi.real().norm() >= phi.imag().norm() ? Eigen::VectorXd(phi.real()) : Eigen::VectorXd(phi.imag());
      const std::complex<double> c = phi.dot(r.cast<std::complex<double>>()) / r.squaredNorm();  // conj(phi)^T r / |r|^2
      const std::complex<double> scale = std::conj(c);                                           // phi = scale r
      lambdas.push_back(l);
      phi_cols.push_back(r);
      psi_rows.push_back((scale * phi).real());
      lambda_rows.push_back({l.real()});
    }
  }

  LinearModalModel m;
  m.d_ = static_cast<int>(phi_cols.size());
  m.o_ = law.outputs;
  m.law_ = law;
  const int d = m.d_;
  m.phi_.resize(n, d);
  Eigen::MatrixXd psi(n, d);
  for (int j = 0; j < d; ++j) {
    m.phi_.col(j) = phi_cols[static_cast<std::size_t>(j)];
    psi.col(j) = psi_rows[static_cast<std::size_t>(j)];
  }
  m.lambda_ = Eigen::MatrixXd::Zero(d, d);
  for (int i = 0, col = 0; i < static_cast<int>(lambdas.size()); ++i) {
    if (lambdas[static_cast<std::size_t>(i)].imag() != 0) {
      m.lambda_.block(col, col, 2, 2) << lambda_rows[static_cast<std::size_t>(col)][0], lambda_rows[static_cast<std::size_t>(col)][1],
          lambda_rows[static_cast<std::size_t>(col + 1)][0], lambda_rows[static_cast<std::size_t>(col + 1)][1];
      col += 2;
    } else {
      m.lambda_(col, col) = lambda_rows[static_cast<std::size_t>(col)][0];
      col += 1;
    }
  }
  m.input_ = psi.transpose() * ports.inputs;
  const Eigen::MatrixXd velocity_basis = m.phi_ * m.lambda_;
  const Eigen::Index o = law.outputs, r = std::max(ports.Ox.rows(), ports.Ov.rows());
  m.outputs_.resize(o + r, d);
  m.outputs_.topRows(o) = times(ports.Hx, m.phi_, o) + times(ports.Hv, velocity_basis, o);
  m.outputs_.bottomRows(r) = times(ports.Ox, m.phi_, r) + times(ports.Ov, velocity_basis, r);
  return m;
}

Eigen::VectorXd LinearModalModel::reduce(const Eigen::VectorXd& z0, double /*phi*/, const Eigen::VectorXd& /*D*/) const {
  require(z0.size() == full_dimension(), "z0.size()", z0.size(),
          "the model's " + std::to_string(full_dimension()) + " stored outputs [y; observed]");
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(outputs_);
  require(qr.rank() == d_, "rank of the outputs' linear part", qr.rank(),
          "the reduced dimension " + std::to_string(d_) + " (the outputs must see every reduced coordinate)");
  return qr.solve(z0);
}

}  // namespace ssmkit::control
