file(GLOB HYBRID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
multiphase_library(hybrid
  SOURCES ${HYBRID_SOURCES}
  PUBLIC_LIBS Multiphase::core Multiphase::integrators)
