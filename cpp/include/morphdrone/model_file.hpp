// A drone's model and limits read from the text file that `morphdrone export-model` writes, for
// tools that embed the C++ core without Python.
#pragma once

#include <string>

#include "morphdrone/model.hpp"
#include "morphdrone/problem.hpp"

namespace morphdrone {

struct ModelFile {
  std::string name;
  Model model;
  Limits limits;
  double controller_weight = 20.0;
};

// Throws std::runtime_error naming the file, line and entry for anything it cannot read.
ModelFile load_model_file(const std::string& path);

}  // namespace morphdrone
