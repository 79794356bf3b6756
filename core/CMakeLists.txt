multiphase_library(core
  SOURCES
    validation.cc
  PUBLIC_LIBS
    Eigen3::Eigen)
