#include "core/discretisation.hpp"

#include <algorithm>

namespace fctlab {

std::vector<FieldRange> Discretisation::fields_named(
    std::initializer_list<std::string_view> names) const {
  std::vector<FieldRange> out;
  for (FieldRange& f : fields()) {
    if (std::find(names.begin(), names.end(), f.name) != names.end()) out.push_back(std::move(f));
  }
  return out;
}

Registry<DiscretisationFactory>& discretisations() {
  static Registry<DiscretisationFactory> reg("discretisation");
  return reg;
}

std::map<std::string, std::string>& preferred_integrators() {
  static std::map<std::string, std::string> map;
  return map;
}

}  // namespace fctlab
