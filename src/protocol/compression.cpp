#include "protocol/compression.hpp"

#include <cmath>
#include <stdexcept>

#include "protocol/duties.hpp"

namespace granrheo::protocol {

namespace {

// Scales the box and every position by `factor` (< 1 compresses).
template <int D>
void scale_affinely(Simulation<D>& simulation, double factor) {
  Particles<D>& particles = simulation.particles;
  for (int d = 0; d < D; ++d) {
    for (double& x : particles.position[d]) x *= factor;
  }
  Box<D> box = simulation.boundary.box();
  for (int d = 0; d < D; ++d) box.length[d] *= factor;
  simulation.boundary = LeesEdwards<D>::periodic(box);
  simulation.list.record_scaling(factor);
}

template <int D>
void apply_drag(Particles<D>& particles, double factor) {
  for (int d = 0; d < D; ++d) {
    for (double& v : particles.velocity[d]) v *= factor;
  }
  if (particles.rotates()) {
    for (auto& component : particles.spin) {
      for (double& w : component) w *= factor;
    }
  }
}

void check_options(const CompressionOptions& options) {
  if (!(options.rate > 0.0) || !(options.drag >= 0.0) || !(options.target_pressure > 0.0) ||
      !(options.kinetic_tolerance > 0.0) || options.observe_every < 1) {
    throw std::invalid_argument(
        "compression: rate, target pressure and kinetic tolerance must be > 0, drag >= 0, "
        "observe_every >= 1");
  }
}

}  // namespace

const char* outcome_name(CompressionOutcome outcome) {
  switch (outcome) {
    case CompressionOutcome::jammed:
      return "jammed";
    case CompressionOutcome::interrupted:
      return "interrupted";
    case CompressionOutcome::phi_limit:
      return "phi_limit";
    case CompressionOutcome::step_limit:
      return "step_limit";
  }
  return "unknown";
}

template <int D>
CompressionResult compress_to_pressure(Simulation<D>& simulation, double phi,
                                       const CompressionOptions& options,
                                       const std::function<void(const CompressionRow&)>& on_row) {
  check_options(options);
  if (simulation.boundary.strain() != 0.0 || simulation.boundary.strain_rate() != 0.0) {
    throw std::invalid_argument("compression: the box must be at rest (no shear strain or rate)");
  }
  const double dt = simulation.dt();
  const double drag_factor = std::exp(-options.drag * dt);
  const double phi_increment = options.rate * dt;
  const std::size_t grains = simulation.particles.size();
  ContactScratch contact_scratch;
  CompressionResult result;
  bool compressing = true;
  Step n = 0;
  simulation.with_integrator([&](auto& integrator) {
    Particles<D>& particles = simulation.particles;
    while (true) {
      if (n % options.observe_every != 0) {
        integrator.step(particles, simulation.boundary, simulation.list, n);
      } else {
        integrator.step(particles, simulation.boundary, simulation.list, n,
                        &simulation.observables);
        CompressionRow row;
        row.step = n;
        row.t = time_at(n, dt);
        row.phi = phi;
        row.compressing = compressing;
        row.stress = simulation.observed();
        row.network = analyse_contacts<D>(grains, integrator.contacts(), contact_scratch,
                                          stable_contacts<D>(integrator.law()));
        check_blow_up(row.step, row.t, row.stress);
        on_row(row);
        result.last = row;
        // The decisions, on the state just observed; they apply from this step's drift on.
        const double kinetic_per_grain = row.stress.kinetic_energy / static_cast<double>(grains);
        if (compressing && row.stress.pressure >= options.target_pressure) {
          compressing = false;
          ++result.relaxations;
        } else if (!compressing && kinetic_per_grain < options.kinetic_tolerance) {
          if (row.stress.pressure >= 0.5 * options.target_pressure) {
            result.outcome = CompressionOutcome::jammed;
            ++n;
            break;
          }
          compressing = true;  // the packing relaxed below the target: it was not yet jammed
        }
        if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed) != 0) {
          result.outcome = CompressionOutcome::interrupted;
          ++n;
          break;
        }
      }
      apply_drag(particles, drag_factor);
      if (compressing) {
        const double next_phi = phi + phi_increment;
        scale_affinely(simulation, std::pow(phi / next_phi, 1.0 / D));
        phi = next_phi;
      }
      ++n;
      if (phi > options.max_phi) {
        result.outcome = CompressionOutcome::phi_limit;
        break;
      }
      if (n >= options.max_steps) {
        result.outcome = CompressionOutcome::step_limit;
        break;
      }
    }
  });
  result.steps = n;
  return result;
}

template CompressionResult compress_to_pressure<2>(
    Simulation<2>&, double, const CompressionOptions&,
    const std::function<void(const CompressionRow&)>&);
template CompressionResult compress_to_pressure<3>(
    Simulation<3>&, double, const CompressionOptions&,
    const std::function<void(const CompressionRow&)>&);

}  // namespace granrheo::protocol
