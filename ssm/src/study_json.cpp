// The study's results as JSON (study.hpp): the one place that names results.json's keys for the
// spectrum, the SSM, the reduced dynamics and the full-model checks.
#include <ssmkit/ssm/study.hpp>

#include <ssmkit/core/mpi_ranks.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>

namespace ssmkit::ssm {
namespace {

using nlohmann::json;
using cd = std::complex<double>;

json complex_json(cd z) { return {{"re", z.real()}, {"im", z.imag()}}; }

json complex_list(const Eigen::VectorXcd& v) {
  json list = json::array();
  for (const auto& z : v) list.push_back(complex_json(z));
  return list;
}

std::vector<double> values(const Eigen::VectorXd& v, Eigen::Index count) { return {v.data(), v.data() + count}; }

std::string text(const json& j) { return j.dump(); }

/// Per output row: the harmonics C(r, h) as {re, im} and their amplitudes |C(r, h)|.
void add_harmonics(json& point, const Eigen::MatrixXcd& C) {
  if (C.size() == 0) return;
  json complex_rows = json::array(), amplitude_rows = json::array();
  for (Eigen::Index r = 0; r < C.rows(); ++r) {
    complex_rows.push_back(complex_list(C.row(r).transpose()));
    std::vector<double> a;
    for (Eigen::Index h = 0; h < C.cols(); ++h) a.push_back(std::abs(C(r, h)));
    amplitude_rows.push_back(a);
  }
  point["harmonics"] = complex_rows;
  point["harmonic_amplitudes"] = amplitude_rows;
}

std::vector<double> magnitudes(const Eigen::VectorXcd& c) {
  std::vector<double> a;
  for (const cd& z : c) a.push_back(std::abs(z));
  return a;
}

}  // namespace

std::string StudySpectrum::to_json() const {
  json j;
  j["eigenvalues"] = complex_list(spectrum.eigenvalues);
  j["natural_frequencies_rad_s"] = values(spectrum.frequencies, spectrum.mode_count());
  j["damping_ratios"] = values(spectrum.damping_ratios, spectrum.mode_count());
  j["timings"] = {{"spectrum_s", seconds}};
  return text(j);
}

std::string SsmStudy::to_json(const StudySpectrum& spectrum) const {
  json j;
  j["spectral_quotient"] = {{"value", ssm.spectral_quotient()},
                            {"ratio", ssm.quotient_ratio()},
                            {"fastest_decay_bound", spectrum.spectrum.fastest_decay_bound},
                            {"method", spectrum.spectrum.fastest_decay_method}};
  json mm = json::array();
  for (std::size_t k = 0; k < spectrum.master.size(); ++k)
    mm.push_back({{"mode", spectrum.master_modes[k / 2] + 1}, {"eigenvalue", complex_json(ssm.master_eigenvalues()(static_cast<Eigen::Index>(k)))}});
  j["master_modes"] = mm;
  j["order"] = ssm.order();
  json res = json::array();
  for (const auto& i : resonances.outer.items)
    res.push_back({{"kind", "outer"}, {"multi_index", i.multi_index}, {"eigenvalue_index", i.eigenvalue},
                   {"combination", complex_json(i.combination)}, {"eigenvalue", complex_json(i.target)},
                   {"relative_distance", i.relative_distance}, {"small_divisor", std::abs(i.combination - i.target)},
                   {"violation", i.violation}});
  for (const auto& i : resonances.inner)
    res.push_back({{"kind", "inner"}, {"multi_index", i.multi_index}, {"eigenvalue_index", i.eigenvalue},
                   {"combination", complex_json(i.combination)}, {"eigenvalue", complex_json(i.target)},
                   {"relative_distance", i.relative_distance}, {"small_divisor", std::abs(i.combination - i.target)},
                   {"kept_in_reduced_dynamics", normal_form}});
  j["resonances"] = {{"items", res},
                     {"outer_check_complete", resonances.complete},
                     {"covered_frequency_rad_s", resonances.covered_frequency},
                     {"needed_frequency_rad_s", resonances.needed_frequency},
                     {"min_outer_relative_distance", resonances.outer.min_relative_distance}};
  json per_order = json::array();
  long factorizations = 0, solves = 0;
  for (const auto& st : ssm.statistics()) {
    factorizations += st.factorizations;
    solves += st.solves;
    per_order.push_back({{"order", st.order}, {"coefficients", st.coefficients}, {"solved", st.solved}, {"shifts", st.shifts},
                         {"factorizations", st.factorizations}, {"solves", st.solves}, {"rhs_columns", st.rhs_columns},
                         {"seconds", st.seconds}, {"factor_s", st.factor_seconds}, {"solve_s", st.solve_seconds},
                         {"nonlinearity_s", st.nonlinearity_seconds}, {"overhead_ratio", st.overhead_ratio()},
                         {"max_backward_error", st.max_backward_error}, {"memory_mb", st.memory_mb},
                         {"force_calls", st.force_calls >= 0 ? json(st.force_calls) : json(nullptr)}});
  }
  j["timings"] = {{"per_order", per_order}, {"ssm_s", seconds}};
  j["factorizations"] = factorizations;
  j["solves"] = solves;
  j["solver"] = {{"backend", ssmkit::to_string(backend)}, {"ranks", factorization_ranks()}};
  // What factorised the shifts (automatic resolves per shift), and automatic's measured choice.
  std::map<std::string, long> used;
  for (const ShiftAccuracy& r : builder->shift_records()) ++used[ssmkit::to_string(r.backend)];
  j["solver"]["shifts_by_backend"] = used;
  json probes = json::array();
  for (const bool complex_shifts : {true, false})
    if (const auto c = builder->solver().auto_choice(complex_shifts))
      probes.push_back({{"complex_shifts", c->complex_shifts}, {"shift", complex_json(c->shift)},
                        {"chosen", ssmkit::to_string(c->backend)}, {"umfpack_s", c->umfpack_seconds}, {"mumps_s", c->mumps_seconds},
                        {"umfpack_cpu_s", c->umfpack_cpu_seconds}, {"mumps_cpu_s", c->mumps_cpu_seconds},
                        {"by_cpu_time", c->by_cpu_time}, {"umfpack_mb", c->umfpack_mb}, {"mumps_mb", c->mumps_mb},
                        {"by_memory", c->by_memory}, {"failure", c->failure}, {"reason", ssmkit::to_string(c->reason)},
                        {"umfpack_estimate_mb", c->umfpack_estimate_mb}, {"mumps_estimate_mb", c->mumps_estimate_mb},
                        {"umfpack_index_overflow", c->umfpack_index_overflow}, {"memory_limit_mb", c->memory_limit_mb}});
  j["solver"]["auto_probes"] = probes;
  json worst = json::array();
  for (const auto& w : ssm.worst_solves())
    worst.push_back({{"shift", complex_json(w.shift)}, {"multi_index", w.multi_index}, {"kept", w.kept},
                     {"backward_error", w.backward_error}, {"schur_rcond", w.schur_rcond}});
  j["worst_solves"] = worst;
  return text(j);
}

std::string ReducedDynamicsStudy::to_json() const {
  json j;
  // The SSM's coefficients a run can be compared by: W's at the output row (Y_m = h^T w_m, every
  // multi-index in the order of the SSM's multi-index set) and the normal form's gamma_k.
  j["output_coefficients"] = complex_list(output_coefficients.transpose());
  json monomials = json::array();
  for (const auto& m : reduced_dynamics)
    monomials.push_back({{"row", m.row}, {"exponents", m.exponents}, {"coefficient", complex_json(m.coefficient)}});
  j["reduced_dynamics"] = monomials;
  json ratios = json::array();
  for (const auto& q : inner_resonances)
    ratios.push_back({{"modes", {q.mode_a, q.mode_b}}, {"ratio", q.label()}, {"detuning", q.detuning}});
  j["inner_resonances"] = ratios;
  if (polar)
    j["normal_form_gamma"] = complex_list(Eigen::Map<const Eigen::VectorXcd>(gamma.data(), static_cast<Eigen::Index>(gamma.size())));
  json backbones = json::object(), frcs = json::object(), residual_list = json::array();
  if (polar) {
    for (int o : orders) {
      json bj = json::array();
      for (const auto& b : backbone)
        if (b.order == o) bj.push_back({{"amplitude", b.amplitude}, {"frequency_rad_s", b.frequency}, {"damping", b.damping}, {"rho", b.rho}});
      backbones[std::to_string(o)] = bj;
      if (load) {
        json fj = json::array();
        for (const auto& f : frc)
          if (f.order == o) {
            json p = {{"omega_rad_s", f.omega}, {"amplitude", f.amplitude}, {"stable", f.stable}, {"branch", f.branch},
                      {"rho", f.rho}, {"trusted", f.trusted}};
            add_harmonics(p, f.harmonics);
            fj.push_back(std::move(p));
          }
        frcs[std::to_string(o)] = fj;
      }
    }
    for (const auto& r : residuals)
      residual_list.push_back({{"order", r.order}, {"rho", r.rho}, {"amplitude", r.amplitude}, {"relative_residual", r.relative_residual}});
  }
  if (forced_cost) {
    // The O(eps) part: its order K per reported order and what it cost, against the autonomous SSM's time.
    const ForcedPartCost& c = *forced_cost;
    json by_order = json::object();
    for (std::size_t k = 0; k < orders.size() && k < c.nonautonomous_orders.size(); ++k)
      by_order[std::to_string(orders[k])] = c.nonautonomous_orders[k];
    const std::string top_key = std::to_string(order);
    json sweeps = json::object();
    for (std::size_t k = 0; k < orders.size() && k < c.sweep_seconds.size(); ++k) sweeps[std::to_string(orders[k])] = c.sweep_seconds[k];
    const double top_sweep = sweeps.contains(top_key) ? sweeps[top_key].get<double>() : 0.0;
    j["forced_part"] = {{"nonautonomous_order", by_order.contains(top_key) ? by_order[top_key] : json(nullptr)},
                        {"nonautonomous_order_by_order", by_order},
                        {"method", c.level_set ? "level set of the p^0 polar normal form" : "continuation in Omega of the rotated model"},
                        {"omega_samples", c.omega_samples},
                        {"factorizations", c.factorizations},
                        {"solves", c.solves},
                        {"nearby_solves", c.nearby_solves},
                        {"nearby_iterations", c.nearby_iterations},
                        {"nearby_fallbacks", c.nearby_fallbacks},
                        {"force_calls", c.force_calls >= 0 ? json(c.force_calls) : json(nullptr)},
                        {"seconds", c.seconds},
                        {"per_omega_sample_s", c.seconds_per_omega},
                        {"sweep_by_order_s", sweeps},
                        {"per_sweep_s", c.seconds + top_sweep},
                        {"autonomous_ssm_seconds", c.autonomous_ssm_seconds},
                        {"time_ratio_to_autonomous_ssm", c.autonomous_ssm_seconds > 0 ? json(c.seconds / c.autonomous_ssm_seconds) : json(nullptr)},
                        {"interpolation_forcing_tail", c.forcing_tail >= 0 ? json(c.forcing_tail) : json(nullptr)},
                        {"interpolation_output_tail", c.output_tail >= 0 ? json(c.output_tail) : json(nullptr)}};
  }
  if (superharmonic) {
    const SuperharmonicResponse& s = *superharmonic;
    json points = json::array();
    for (const auto& p : s.points)
      points.push_back({{"omega_rad_s", p.omega}, {"harmonic", p.harmonic}, {"amplitude", p.amplitude}, {"q", p.q}, {"stable", p.stable}});
    j["superharmonic"] = {{"k", s.k},
                          {"order_in_eps", s.order_in_eps},
                          {"order", s.order},
                          {"peak_omega_rad_s", s.peak_omega},
                          {"peak_harmonic", s.peak_harmonic},
                          {"invariance_residual_at_peak", s.residual_at_peak},
                          {"points", points},
                          {"omega_nodes", s.statistics.nodes},
                          {"factorizations", s.statistics.factorizations},
                          {"per_omega_node_s", s.statistics.seconds_per_node},
                          {"omega_nodes_s", s.statistics.seconds},
                          {"sweep_s", s.sweep_seconds},
                          {"interpolation_forcing_tail", s.statistics.forcing_tail},
                          {"interpolation_output_tail", s.statistics.output_tail},
                          {"max_backward_error", s.statistics.max_backward_error},
                          {"continuation", s.message}};
  }
  if (polar && !bifurcations.empty()) {
    json bif = json::array();
    for (const auto& b : bifurcations)
      bif.push_back({{"type", to_string(b.type)}, {"omega_rad_s", b.omega}, {"amplitude", b.amplitude}, {"order", b.order}, {"branch", b.branch}});
    j["bifurcations"] = bif;
  }
  if (multimode) {
    // Every output row and master pair per point; orders keyed as in the polar path.
    j["frc_outputs"] = output_names;
    j["frc_master_modes"] = pair_modes;
    const auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
    for (int o : orders) {
      if (load) {
        json fj = json::array();
        for (const auto& f : multi_frc)
          if (f.order == o) {
            json p = {{"omega_rad_s", f.omega}, {"amplitude", f.outputs(output_row)}, {"stable", f.stable}, {"branch", f.branch},
                      {"amplitudes", vec(f.outputs)}, {"master_amplitudes", vec(f.masters)}, {"modal_amplitudes", vec(f.modal)}};
            add_harmonics(p, f.harmonics);
            fj.push_back(std::move(p));
          }
        frcs[std::to_string(o)] = fj;
      }
      json bj = json::array();
      for (const auto& b : multi_backbone)
        if (b.order == o)
          bj.push_back({{"frequency_rad_s", b.frequency}, {"amplitude", b.outputs(output_row)}, {"branch", b.branch}, {"family", b.family},
                        {"amplitudes", vec(b.outputs)}, {"master_amplitudes", vec(b.masters)}});
      backbones[std::to_string(o)] = bj;
    }
    json bif = json::array();
    for (const auto& b : bifurcations) {
      json e = {{"type", to_string(b.type)}, {"omega_rad_s", b.omega}, {"amplitude", b.amplitude}, {"order", b.order}, {"branch", b.branch}};
      if (b.type == BifurcationType::hopf) e["frequency_rad_s"] = b.frequency;
      bif.push_back(e);
    }
    j["bifurcations"] = bif;
  }
  if (load && forcing) {
    // What the load is and which of its O(eps) terms the reduced dynamics keeps (the rest enters W1 only).
    const StudyForcing& f = *forcing;
    json kept = json::array(), w1_only = json::array();
    if (forced_model)
      for (const ForcingMonomial& t : forced_model->form().forcing)
        kept.push_back({{"pair", t.row + 1}, {"exponents", t.exponents}, {"harmonic", t.harmonic}});
    for (int k : load->harmonics)
      if (forced_model && std::none_of(forced_model->form().forcing.begin(), forced_model->form().forcing.end(),
                                       [&](const ForcingMonomial& t) { return std::abs(t.harmonic) == k; }))
        w1_only.push_back(k);
    j["forced_load"] = {{"type", f.base ? "base" : "load"},
                    {"load_harmonics", load->harmonics},
                    {"output", f.base && f.base->absolute ? "absolute" : "relative"},
                    {"output_harmonics", forced_model ? json(study_output_harmonics(f)) : json(nullptr)},
                    {"kept_in_reduced_dynamics", forced_model ? kept : json(nullptr)},
                    {"harmonics_in_w1_only", forced_model ? w1_only : json(nullptr)}};
    if (f.base) j["forced_load"]["base"] = {{"direction", f.base->direction}, {"acceleration", f.eps}};
  }
  if (!amplitude_curves.empty()) {
    // Response-vs-amplitude curves at fixed Omega, every reported order: points, bifurcations in eps, and the fixed
    // points where the curve crosses the study's eps.
    const auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
    const auto point = [&](const AmplitudePoint& p) {
      return json{{"eps", p.eps}, {"amplitude", p.outputs.size() > output_row ? p.outputs(output_row) : 0.0}, {"stable", p.stable},
                  {"branch", p.branch}, {"decay_rate", p.decay}, {"amplitudes", vec(p.outputs)}, {"master_amplitudes", vec(p.masters)},
                  {"modal_amplitudes", vec(p.modal)}};
    };
    json curves = json::array();
    for (const AmplitudeResponse& c : amplitude_curves) {
      json points = json::array(), events = json::array(), crossings = json::array();
      for (const AmplitudePoint& p : c.points) points.push_back(point(p));
      for (const AmplitudePoint& p : c.at_study_eps) crossings.push_back(point(p));
      for (const AmplitudeBifurcation& b : c.bifurcations) {
        json e = {{"type", to_string(b.type)}, {"eps", b.eps}, {"amplitude", b.amplitude}, {"branch", b.branch}, {"located", b.located}};
        if (b.type == BifurcationType::hopf) e["frequency_rad_s"] = b.frequency;
        events.push_back(std::move(e));
      }
      curves.push_back({{"order", c.order}, {"curve", c.curve}, {"omega_rad_s", c.omega},
                        {"omega_ratio", master_frequency > 0 ? json(c.omega / master_frequency) : json(nullptr)}, {"eps_max", c.eps_max},
                        {"points", points}, {"bifurcations", events}, {"at_study_eps", crossings}, {"warnings", c.warnings}});
    }
    j["amplitude_curves"] = curves;
  }
  const std::string top = std::to_string(order);
  j["rho_convergence_estimate"] = rho_convergence;
  j["rho_trusted"] = rho_trusted;
  j["backbone"] = backbones.contains(top) ? backbones[top] : json::array();
  j["backbone_by_order"] = backbones;
  j["frc"] = frcs.contains(top) ? frcs[top] : json::array();
  j["frc_by_order"] = frcs;
  j["invariance_residual"] = residual_list;
  j["timings"] = {{"reduced_dynamics_s", seconds}};
  if (forced_part_seconds >= 0) j["timings"]["forced_part_s"] = forced_part_seconds;
  return text(j);
}

std::string FullModelCheck::to_json() const {
  json forced_checks = json::array();
  for (const auto& f : forced)
    forced_checks.push_back({{"omega_rad_s", f.omega}, {"amplitude_rom", f.amplitude_rom}, {"amplitude_full", f.amplitude_full},
                             {"relative_error", f.relative_error}, {"rho", f.rho}, {"inside_trusted_domain", f.inside_trusted_domain},
                             {"periods", f.periods}, {"seconds", f.seconds},
                             {"integrator_success", f.integrator_success}, {"integrator_message", f.integrator_message},
                             {"shooting", f.shooting}, {"periodicity_defect", f.periodicity_defect}, {"newton_steps", f.newton_steps},
                             {"gmres_iterations", f.gmres_iterations}, {"extrapolations", f.extrapolations}});
  for (std::size_t k = 0; k < forced.size(); ++k)
    if (forced[k].harmonics_full.size()) {
      forced_checks[k]["harmonics_rom"] = complex_list(forced[k].harmonics_rom);
      forced_checks[k]["harmonics_full"] = complex_list(forced[k].harmonics_full);
      forced_checks[k]["harmonic_amplitudes_rom"] = magnitudes(forced[k].harmonics_rom);
      forced_checks[k]["harmonic_amplitudes_full"] = magnitudes(forced[k].harmonics_full);
    }
  const auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  for (const auto& f : multi_forced) {
    json by_order = json::array();
    for (std::size_t k = 0; k < f.orders.size(); ++k)
      by_order.push_back({{"order", f.orders[k]}, {"amplitudes_rom", vec(f.amplitude_rom.col(static_cast<Eigen::Index>(k)))},
                          {"relative_errors", vec(f.relative_error.col(static_cast<Eigen::Index>(k)))}});
    forced_checks.push_back({{"omega_rad_s", f.omega}, {"branch", f.branch}, {"amplitudes_full", vec(f.amplitude_full)},
                             {"rom_by_order", by_order}, {"periods", f.periods}, {"shooting", f.shooting},
                             {"newton_steps", f.newton_steps}, {"gmres_iterations", f.gmres_iterations},
                             {"periodicity_defect", f.periodicity_defect},
                             {"decay_rate", f.decay}, {"seconds", f.seconds}, {"integrator_success", f.integrator_success},
                             {"integrator_message", f.integrator_message}});
  }
  json validation = json::object();
  validation["forced_steady_states"] = forced_checks;
  if (!superharmonic.empty()) {
    json sh = json::array();
    for (const auto& c : superharmonic)
      sh.push_back({{"omega_rad_s", c.omega}, {"harmonic_rom", c.harmonic_rom}, {"harmonic_full", c.harmonic_full},
                    {"relative_error", c.relative_error}, {"periodicity_defect", c.periodicity_defect}, {"converged", c.converged},
                    {"newton_steps", c.newton_steps}, {"seconds", c.seconds}, {"message", c.message}});
    validation["superharmonic_steady_states"] = sh;
  }
  if (!output_names.empty()) validation["outputs"] = output_names;
  if (modulated) {
    validation["past_hopf"] = {{"omega_rad_s", modulated->omega}, {"hopf_omega_rad_s", modulated->hopf_omega},
                               {"modulation_frequency_rad_s", modulated->modulation_frequency},
                               {"amplitude_min", modulated->amplitude_min}, {"amplitude_max", modulated->amplitude_max},
                               {"rom_fixed_point_amplitude", modulated->rom_fixed_point_amplitude}, {"periods", modulated->periods},
                               {"seconds", modulated->seconds}, {"integrator_success", modulated->integrator_success},
                               {"rom_cycle", modulated->rom_cycle}, {"rom_amplitude_min", modulated->rom_amplitude_min},
                               {"rom_amplitude_max", modulated->rom_amplitude_max},
                               {"rom_modulation_period_s", modulated->rom_modulation_period},
                               {"modulation_period_s", modulated->modulation_period}};
    if (!modulated->rom_message.empty()) validation["past_hopf"]["rom_message"] = modulated->rom_message;
  }
  if (free_decay)
    validation["free_decay"] = {{"rho0", free_decay->rho0}, {"periods", free_decay->periods},
                                {"relative_rms_error", free_decay->relative_rms_error}, {"seconds", free_decay->seconds},
                                {"integrator_success", free_decay->integrator_success}};
  json j;
  j["validation"] = validation;
  j["timings"] = {{"validation_s", seconds}};
  return text(j);
}

}  // namespace ssmkit::ssm
