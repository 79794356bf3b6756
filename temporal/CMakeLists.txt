file(GLOB TEMPORAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
multiphase_library(temporal
  SOURCES ${TEMPORAL_SOURCES}
  PUBLIC_LIBS Multiphase::core Multiphase::hybrid Ceres::ceres)
