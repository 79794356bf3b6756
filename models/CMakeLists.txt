file(GLOB MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
multiphase_library(models
  SOURCES ${MODEL_SOURCES}
  PUBLIC_LIBS Multiphase::hybrid Multiphase::temporal)
