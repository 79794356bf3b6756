multiphase_library(models
  SOURCES
    linear_switching.cc
  PUBLIC_LIBS
    Multiphase::integrators)
