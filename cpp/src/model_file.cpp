#include "morphdrone/model_file.hpp"

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace morphdrone {

ModelFile load_model_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the model file");
  std::string line;
  if (!std::getline(in, line) || line != "morphdrone-model/1")
    throw std::runtime_error(path + ": not a morphdrone-model/1 file (first line '" + line + "')");
  std::map<std::string, std::vector<double>> entries;
  std::map<std::string, std::string> kinds;
  ModelFile out;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream s(line);
    std::string key;
    if (!(s >> key)) continue;
    if (key == "name") {
      std::getline(s >> std::ws, out.name);
      continue;
    }
    if (key == "kind") {
      s >> kinds[key];
      continue;
    }
    std::vector<double> values;
    std::string token;
    while (s >> token) {
      try {
        values.push_back(std::stod(token));
      } catch (const std::exception&) {
        throw std::runtime_error(path + ":" + std::to_string(number) + ": entry '" + key +
                                 "' has a value that is not a number: '" + token + "'");
      }
    }
    entries[key] = values;
  }
  auto get = [&](const std::string& key, int size) -> const std::vector<double>& {
    auto it = entries.find(key);
    if (it == entries.end()) throw std::runtime_error(path + ": missing entry '" + key + "'");
    if (size >= 0 && static_cast<int>(it->second.size()) != size)
      throw std::runtime_error(path + ": entry '" + key + "' needs " + std::to_string(size) +
                               " values, has " + std::to_string(it->second.size()));
    return it->second;
  };
  auto vec = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  };
  // `kind fixed_wing` selects the fixed-wing variant; files without `kind` are morphing drones.
  ModelKind kind = ModelKind::morphing;
  if (auto it = kinds.find("kind"); it != kinds.end()) {
    if (it->second == "fixed_wing")
      kind = ModelKind::fixed_wing;
    else if (it->second != "morphing")
      throw std::runtime_error(path + ": entry 'kind' is '" + it->second +
                               "'; allowed are morphing and fixed_wing");
  }
  const int n = kind == ModelKind::fixed_wing ? 0 : static_cast<int>(get("joints_per_wing", 1)[0]);
  const auto& p = get("parameters", -1);
  out.model = Model(kind, vec(p), n);  // checks the parameter count for the variant
  out.controller_weight = get("controller_weight", 1)[0];
  const int nj = out.model.n_joints();
  Limits& l = out.limits;
  l.joint_position_lower = vec(get("joint_position_lower", nj));
  l.joint_position_upper = vec(get("joint_position_upper", nj));
  l.joint_velocity = vec(get("joint_velocity", nj));
  l.joint_acceleration = vec(get("joint_acceleration", nj));
  l.joint_torque = vec(get("joint_torque", nj));
  l.joint_torque_rate = vec(get("joint_torque_rate", nj));
  l.thrust = get("thrust", 1)[0];
  l.thrust_rate = get("thrust_rate", 1)[0];
  const auto& a = get("alpha", 6);
  const auto& b = get("beta", 6);
  for (int i = 0; i < 3; ++i) {
    l.alpha(i, 0) = a[2 * i];
    l.alpha(i, 1) = a[2 * i + 1];
    l.beta(i, 0) = b[2 * i];
    l.beta(i, 1) = b[2 * i + 1];
  }
  l.speed = get("speed", 1)[0];
  l.angular_rate = get("angular_rate", 1)[0];
  l.angular_acceleration = get("angular_acceleration", 1)[0];
  return out;
}

}  // namespace morphdrone
