// Integrators by name. Studies and solvers never name a class: they ask the factory.
// A new integrator is added by implementing Integrator and calling RegisterIntegrator once.
#ifndef MULTIPHASE_INTEGRATORS_INTEGRATOR_FACTORY_H_
#define MULTIPHASE_INTEGRATORS_INTEGRATOR_FACTORY_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "integrators/integrator.h"

namespace multiphase {

using IntegratorMaker = std::function<std::unique_ptr<Integrator>(const IntegratorOptions&)>;

// Built in: "euler", "rk4", "implicit_euler", "radau5", "cvodes_bdf", "cvodes_adams". Throws
// std::invalid_argument on an unknown name (listing the known ones) or on invalid options.
std::unique_ptr<Integrator> MakeIntegrator(const std::string& name,
                                           const IntegratorOptions& options = {});

// Adds (or replaces) a named integrator. Thread-safe.
void RegisterIntegrator(const std::string& name, IntegratorMaker maker);

// The known names, sorted.
std::vector<std::string> IntegratorNames();

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_INTEGRATOR_FACTORY_H_
