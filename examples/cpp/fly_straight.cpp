// Embedding the C++ core without Python: load a model exported with
//   morphdrone export-model DESIGN -o drone.model
// fly 40 m straight ahead at 10 m/s and print the result.
#include <cstdio>
#include <exception>

#include "morphdrone/model_file.hpp"
#include "morphdrone/problem.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s MODEL_FILE\n", argv[0]);
    return 2;
  }
  try {
    morphdrone::ModelFile file = morphdrone::load_model_file(argv[1]);
    morphdrone::Scenario scenario;
    scenario.name = "straight";
    scenario.knots = 40;
    scenario.initial.velocity = Eigen::Vector3d(10, 0, 0);
    morphdrone::Checkpoint end;
    end.knot = 40;
    morphdrone::Target at;
    at.value = Eigen::Vector3d(40, 0, 0);
    at.tolerance = Eigen::Vector3d::Constant(0.1);
    end.position = at;
    scenario.checkpoints = {end};
    morphdrone::Obstacle ground;
    ground.kind = morphdrone::Obstacle::Kind::HalfSpace;
    ground.normal = Eigen::Vector3d::UnitZ();
    ground.offset = -2.0;
    scenario.obstacles = {ground};
    morphdrone::SolveOptions options;
    options.controller_weight = file.controller_weight;
    morphdrone::Trajectory t = morphdrone::solve(file.model, scenario, file.limits, options);
    std::printf("%s: %s after %d iterations, %.3f s; mission time %.3f s, energy %.2f J\n",
                file.name.c_str(), t.status_text.c_str(), t.iterations, t.solve_time,
                t.mission_time, t.energy);
    return t.success ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
