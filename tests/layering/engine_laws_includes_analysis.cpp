// Must NOT compile: a contact law (include/gallop/engine/laws/, src/engine/laws/) may not
// see the analysis layer (CTest layering_engine_laws_upward_include_fails).
#include "gallop/engine/laws/coulomb.hpp"
#include "gallop/analysis/simulate.hpp"

int layering_probe_laws_upward() { return 0; }
