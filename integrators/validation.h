// The input checks moved to core/validation.h (they are shared by every library); this header
// is kept so that existing includes keep working.
#ifndef MULTIPHASE_INTEGRATORS_VALIDATION_H_
#define MULTIPHASE_INTEGRATORS_VALIDATION_H_

#include "core/validation.h"

#endif  // MULTIPHASE_INTEGRATORS_VALIDATION_H_
