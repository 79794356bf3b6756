#include "integrators/integrator_factory.h"

#include <map>
#include <mutex>
#include <stdexcept>

#include "core/validation.h"
#include "integrators/cvodes_integrator.h"
#include "integrators/explicit_integrators.h"
#include "integrators/implicit_integrators.h"

namespace multiphase {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, IntegratorMaker> makers;

  Registry() {
    makers["euler"] = [](const IntegratorOptions& o) {
      return std::make_unique<EulerIntegrator>(o);
    };
    makers["rk4"] = [](const IntegratorOptions& o) { return std::make_unique<Rk4Integrator>(o); };
    makers["radau5"] = [](const IntegratorOptions& o) {
      return std::make_unique<Radau5Integrator>(o);
    };
    makers["implicit_euler"] = [](const IntegratorOptions& o) {
      return std::make_unique<ImplicitEulerIntegrator>(o);
    };
    makers["cvodes_bdf"] = [](const IntegratorOptions& o) {
      return std::make_unique<CvodesIntegrator>(CvodesIntegrator::Method::kBdf, o);
    };
    makers["cvodes_adams"] = [](const IntegratorOptions& o) {
      return std::make_unique<CvodesIntegrator>(CvodesIntegrator::Method::kAdams, o);
    };
  }
};

Registry& GetRegistry() {
  static Registry registry;
  return registry;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const auto& n : names) joined += (joined.empty() ? "" : ", ") + n;
  return joined;
}

}  // namespace

std::unique_ptr<Integrator> MakeIntegrator(const std::string& name,
                                           const IntegratorOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) {
    throw std::invalid_argument("integrator options: " + error);
  }
  IntegratorMaker maker;
  {
    Registry& registry = GetRegistry();
    std::lock_guard<std::mutex> lock(registry.mutex);
    auto it = registry.makers.find(name);
    if (it != registry.makers.end()) maker = it->second;
  }
  if (!maker) {
    throw std::invalid_argument("unknown integrator '" + name +
                                "'; known: " + JoinNames(IntegratorNames()));
  }
  std::unique_ptr<Integrator> integrator = maker(options);
  if (integrator->substeps() != options.substeps) {  // a maker that ignored the option
    throw std::invalid_argument(
        "integrator '" + name + "' does not take substeps = " + std::to_string(options.substeps) +
        " (it made one with " + std::to_string(integrator->substeps()) + ")");
  }
  if (integrator->substep_growth() != options.substep_growth) {
    throw std::invalid_argument("integrator '" + name + "' does not take substep_growth = " +
                                FormatNumber(options.substep_growth) + " (it made one with " +
                                FormatNumber(integrator->substep_growth()) + ")");
  }
  return integrator;
}

void RegisterIntegrator(const std::string& name, IntegratorMaker maker) {
  if (name.empty() || !maker) {
    throw std::invalid_argument("RegisterIntegrator: name and maker must be non-empty");
  }
  Registry& registry = GetRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  registry.makers[name] = std::move(maker);
}

std::vector<std::string> IntegratorNames() {
  Registry& registry = GetRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  std::vector<std::string> names;
  for (const auto& entry : registry.makers) names.push_back(entry.first);
  return names;
}

}  // namespace multiphase
