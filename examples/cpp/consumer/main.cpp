// Loads an exported model and prints its mass matrix's size and total mass.
#include <cstdio>

#include "morphdrone/model_file.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  morphdrone::ModelFile file = morphdrone::load_model_file(argv[1]);
  morphdrone::Data data(file.model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(file.model.nq());
  q[3] = 1.0;
  Eigen::MatrixXd M = morphdrone::mass_matrix(file.model, data, q);
  std::printf("%s: nv %d, total mass %.4f kg\n", file.name.c_str(), file.model.nv(), M(0, 0));
  return M(0, 0) > 0 ? 0 : 1;
}
