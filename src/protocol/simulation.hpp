// One simulated sample: grains, boundary, neighbor list and integrator, assembled once.
#pragma once

#include <utility>

#include "contact/normal_contact.hpp"
#include "core/particles.hpp"
#include "integrate/sllod_leapfrog.hpp"
#include "neighbor/verlet_list.hpp"
#include "observe/contacts.hpp"
#include "observe/stress.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo::protocol {

template <int D>
struct Simulation {
  using Law = contact::SpringDashpot;

  Simulation(Particles<D> grains, LeesEdwards<D> lees_edwards, Law law, double dt, double skin,
             int velocity_corrections = 1)
      : particles(std::move(grains)),
        boundary(std::move(lees_edwards)),
        list(2.0 * particles.max_radius(), skin),
        integrator(dt, law, velocity_corrections) {
    boundary.set_time(0.0);
    list.build(particles, boundary);
  }

  // Advances one step; step_observed also returns the observables at t_n.
  void step(Step n) { integrator.step(particles, boundary, list, n); }

  StressSample step_observed(Step n) {
    integrator.step(particles, boundary, list, n, &observables);
    return reduce_stress<D>(observables, particles.size(), boundary.box().volume());
  }

  Particles<D> particles;
  LeesEdwards<D> boundary;
  VerletList<D> list;
  SllodLeapfrog<D, Law> integrator;
  StepObservables observables;
};

}  // namespace granrheo::protocol
