multiphase_library(integrators
  SOURCES
    cvodes_integrator.cc
    explicit_integrators.cc
    integrator.cc
    integrator_factory.cc
    step_equations.cc
    sundials_support.cc
    validation.cc
  PUBLIC_LIBS
    Eigen3::Eigen Ceres::ceres SUNDIALS::cvodes SUNDIALS::nvecserial Threads::Threads)
target_link_libraries(multiphase_integrators PRIVATE Boost::boost)
