// Loads an exported model, prints its mass matrix's size and total mass, then re-solves one
// mission (40 m straight ahead over a ground plane) from three initial speeds with one persistent
// Solver: built once, each re-solve starting from the previous solution.
#include <cstdio>
#include <exception>

#include "morphdrone/model_file.hpp"
#include "morphdrone/solver.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s MODEL_FILE\n", argv[0]);
    return 2;
  }
  try {
    morphdrone::ModelFile file = morphdrone::load_model_file(argv[1]);
    morphdrone::Data data(file.model);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(file.model.nq());
    q[3] = 1.0;
    Eigen::MatrixXd M = morphdrone::mass_matrix(file.model, data, q);
    std::printf("%s: nv %d, total mass %.4f kg\n", file.name.c_str(), file.model.nv(), M(0, 0));
    if (!(M(0, 0) > 0)) return 1;

    morphdrone::Scenario scenario;
    scenario.name = "straight";
    scenario.knots = 40;
    morphdrone::Checkpoint end;
    end.knot = 40;
    morphdrone::Target at;
    at.value = Eigen::Vector3d(40, 0, 0);
    at.tolerance = Eigen::Vector3d::Constant(0.1);
    end.position = at;
    scenario.checkpoints = {end};
    morphdrone::Obstacle ground;
    ground.kind = morphdrone::Obstacle::Kind::HalfSpace;
    ground.offset = -2.0;
    scenario.obstacles = {ground};
    morphdrone::SolveOptions options;
    options.controller_weight = file.controller_weight;

    morphdrone::Solver solver(file.model, scenario, file.limits, options);
    bool all = true;
    for (double speed : {9.0, 10.0, 11.0}) {
      morphdrone::InitialState initial = scenario.initial;
      initial.velocity = Eigen::Vector3d(speed, 0, 0);
      solver.set_initial_state(initial);
      const morphdrone::Trajectory t = solver.solve();  // from the previous solution
      std::printf("  from %4.1f m/s: %s after %d iterations; mission time %.3f s, energy %.2f J\n",
                  speed, t.status_text.c_str(), t.iterations, t.mission_time, t.energy);
      all = all && t.success;
    }
    return all ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
