#include "edmd/observers/scalars.hpp"

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/h5md_writer.hpp"
#include "edmd/simulation.hpp"

namespace edmd {

ScalarsObserver::ScalarsObserver(const Box& box, std::size_t n, double t_start, std::uint64_t block_collisions,
                                 std::uint64_t block_samples)
    : box_(box), n_(static_cast<double>(n)), volume_(box.volume()), block_start_(t_start),
      block_collisions_(block_collisions), block_samples_(block_samples), sums_(kNumSums) {}

void ScalarsObserver::on_collision(const Collision& c) {
  sums_[kCollisions] += 1.0;
  sums_[kDissipation] += c.dE;
  // r_ij (x) dp_i with r_ij = r n: the momentum flux carried through the contact.
  const double r[3] = {c.n[0] * c.r, c.n[1] * c.r, c.n[2] * c.r};
  sums_[kVirXX] += r[0] * c.dp[0];
  sums_[kVirYY] += r[1] * c.dp[1];
  sums_[kVirZZ] += r[2] * c.dp[2];
  sums_[kVirXY] += r[0] * c.dp[1];
  sums_[kVirXZ] += r[0] * c.dp[2];
  sums_[kVirYZ] += r[1] * c.dp[2];
  if (block_samples_ == 0 && ++in_block_collisions_ >= block_collisions_) close_block(c.t);
}

void ScalarsObserver::on_sample(const Simulation& sim) {
  double k[6] = {0, 0, 0, 0, 0, 0};
  for (const Particle& a : sim.records()) {  // sums: any order
    const double cx = peculiar_vx(box_, a), cy = a.vy, cz = a.vz;
    k[0] += cx * cx;
    k[1] += cy * cy;
    k[2] += cz * cz;
    k[3] += cx * cy;
    k[4] += cx * cz;
    k[5] += cy * cz;
  }
  sums_[kSamples] += 1.0;
  for (int q = 0; q < 6; ++q) sums_[kKinXX + q] += k[q];
  sums_[kKinSq] += k[0] + k[1] + k[2];
  sample_time_.push_back(sim.time());
  sample_temperature_.push_back((k[0] + k[1] + k[2]) / (3.0 * n_));
  for (const double kq : k) sample_kinetic_.push_back(kq / volume_);
  if (block_samples_ != 0 && ++in_block_samples_ >= block_samples_) close_block(sim.time());
}

void ScalarsObserver::close_block(double t) {
  sums_[kTime] = t - block_start_;
  sums_.close_block();
  block_end_.push_back(t);
  block_start_ = t;
  in_block_collisions_ = 0;
  in_block_samples_ = 0;
}

void ScalarsObserver::finish(double t_end) {
  if (sums_.current(kCollisions) > 0.0 || sums_.current(kSamples) > 0.0) close_block(t_end);
}

double ScalarsObserver::temperature(const double* s) const { return s[kKinSq] / (3.0 * n_ * s[kSamples]); }

double ScalarsObserver::stress(const double* s, int a, int b) const {
  if (a > b) std::swap(a, b);
  static constexpr int idx[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
  // cppcheck-suppress [arrayIndexOutOfBoundsCond, negativeIndex] ; a, b are axes 0..2 (callers)
  const int q = idx[a][b];
  return (s[kKinXX + q] / s[kSamples] + s[kVirXX + q] / s[kTime]) / volume_;
}

double ScalarsObserver::dissipation_rate(const double* s) const { return s[kDissipation] / (volume_ * s[kTime]); }

double ScalarsObserver::collision_frequency(const double* s) const { return 2.0 * s[kCollisions] / (n_ * s[kTime]); }

std::vector<NamedEstimate> ScalarsObserver::results() const {
  const std::string ustress = "m sigma^-1 gammadot^2";
  auto st = [this](int a, int b) { return [this, a, b](const double* s) { return stress(s, a, b); }; };
  auto normal = [this](const double* s) { return (stress(s, 0, 0) + stress(s, 1, 1) + stress(s, 2, 2)) / 3.0; };
  std::vector<NamedEstimate> r;
  r.push_back({"temperature", sums_.estimate([this](const double* s) { return temperature(s); }), "m sigma^2 gammadot^2",
               "granular temperature (1/3N) sum |c - u|^2, time average"});
  r.push_back({"pressure_xx", sums_.estimate(st(0, 0)), ustress, "stress tensor Sigma_xx (kinetic + collisional)"});
  r.push_back({"pressure_yy", sums_.estimate(st(1, 1)), ustress, "stress tensor Sigma_yy"});
  r.push_back({"pressure_zz", sums_.estimate(st(2, 2)), ustress, "stress tensor Sigma_zz"});
  r.push_back({"pressure_xy", sums_.estimate(st(0, 1)), ustress, "stress tensor Sigma_xy"});
  r.push_back({"pressure_xz", sums_.estimate(st(0, 2)), ustress, "stress tensor Sigma_xz (negative under shear u = gammadot z x)"});
  r.push_back({"pressure_yz", sums_.estimate(st(1, 2)), ustress, "stress tensor Sigma_yz"});
  r.push_back({"normal_stress", sums_.estimate(normal), ustress, "N = (Sigma_xx + Sigma_yy + Sigma_zz)/3"});
  r.push_back({"shear_stress", sums_.estimate([this](const double* s) { return -stress(s, 0, 2); }), ustress,
               "S = -Sigma_xz"});
  r.push_back({"stress_ratio", sums_.estimate([this, normal](const double* s) { return -stress(s, 0, 2) / normal(s); }), "1",
               "S/N"});
  r.push_back({"dissipation_rate", sums_.estimate([this](const double* s) { return dissipation_rate(s); }),
               "m sigma^-1 gammadot^3", "Gamma = sum dE / (V t)"});
  r.push_back({"collision_frequency", sums_.estimate([this](const double* s) { return collision_frequency(s); }),
               "gammadot", "omega0 = 2 N_coll / (N t)"});
  r.push_back({"energy_balance", sums_.estimate([this](const double* s) {
                 return -stress(s, 0, 2) * box_.shear_rate - dissipation_rate(s);
               }),
               "m sigma^-1 gammadot^3", "S gammadot - Gamma (zero in a steady state)"});
  return r;
}

void ScalarsObserver::write(io::H5Writer& w, const std::string& prefix, bool with_results) const {
  const std::size_t ns = sample_time_.size();
  std::vector<std::int64_t> step(ns);
  for (std::size_t k = 0; k < ns; ++k) step[k] = static_cast<std::int64_t>(k);
  w.write_time_series(prefix + "/temperature", step, sample_time_, sample_temperature_);
  w.write_time_series(prefix + "/kinetic_stress", step, sample_time_, sample_kinetic_, 6);
  w.set_attr(prefix + "/kinetic_stress", "columns", std::string("xx yy zz xy xz yz"));

  const std::size_t nb = sums_.blocks();
  std::vector<std::int64_t> bstep(nb);
  for (std::size_t k = 0; k < nb; ++k) bstep[k] = static_cast<std::int64_t>(k);
  w.write_time_series(prefix + "/block_temperature", bstep, block_end_,
                      sums_.per_block([this](const double* s) { return temperature(s); }));
  std::vector<double> tensor;
  tensor.reserve(6 * nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const double* s = sums_.block(b);
    for (auto [a, c] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}) tensor.push_back(stress(s, a, c));
  }
  w.write_time_series(prefix + "/block_pressure", bstep, block_end_, tensor, 6);
  w.set_attr(prefix + "/block_pressure", "columns", std::string("xx yy zz xy xz yz"));
  w.write_time_series(prefix + "/block_dissipation_rate", bstep, block_end_,
                      sums_.per_block([this](const double* s) { return dissipation_rate(s); }));
  w.write_time_series(prefix + "/block_collision_frequency", bstep, block_end_,
                      sums_.per_block([this](const double* s) { return collision_frequency(s); }));
  w.write(prefix + "/block_sums", sums_.raw(), {nb, static_cast<std::size_t>(kNumSums)});

  if (!with_results) return;
  for (const auto& r : results()) {
    const std::string path = "/results/" + r.name;
    w.write_scalar(path, r.estimate.value);
    w.set_attr(path, "error", r.estimate.error);
    w.set_attr(path, "batches", static_cast<std::int64_t>(r.estimate.batches));
    w.set_attr(path, "batch_autocorrelation", r.estimate.batch_autocorrelation);
    w.set_attr(path, "unit", r.unit);
    w.set_attr(path, "description", r.description);
  }
}

void ScalarsObserver::save_state(ckpt::Writer& w, const std::string& prefix) const {
  sums_.save(w, prefix);
  w.put(prefix + "block_end", block_end_);
  w.value(prefix + "block_start", block_start_);
  w.value(prefix + "in_block_collisions", in_block_collisions_);
  w.value(prefix + "in_block_samples", in_block_samples_);
  w.put(prefix + "sample_time", sample_time_);
  w.put(prefix + "sample_temperature", sample_temperature_);
  w.put(prefix + "sample_kinetic", sample_kinetic_);
}

void ScalarsObserver::load_state(const ckpt::Reader& r, const std::string& prefix) {
  sums_.load(r, prefix);
  block_end_ = r.get<double>(prefix + "block_end");
  block_start_ = r.value<double>(prefix + "block_start");
  in_block_collisions_ = r.value<std::uint64_t>(prefix + "in_block_collisions");
  in_block_samples_ = r.value<std::uint64_t>(prefix + "in_block_samples");
  sample_time_ = r.get<double>(prefix + "sample_time");
  sample_temperature_ = r.get<double>(prefix + "sample_temperature");
  sample_kinetic_ = r.get<double>(prefix + "sample_kinetic");
}

}  // namespace edmd
