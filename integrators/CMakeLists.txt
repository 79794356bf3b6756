multiphase_library(integrators
  SOURCES
    cvodes_integrator.cc
    dynamics.cc
    explicit_integrators.cc
    implicit_integrators.cc
    integrator.cc
    integrator_factory.cc
    linear_dynamics.cc
    step_equations.cc
    sundials_support.cc
  PUBLIC_LIBS
    Multiphase::core Eigen3::Eigen Ceres::ceres SUNDIALS::cvodes SUNDIALS::nvecserial Threads::Threads)
