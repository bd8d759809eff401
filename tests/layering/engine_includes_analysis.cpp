// Must NOT compile: the engine layer may not see the analysis layer above it
// (CTest layering_upward_include_fails builds it against gallop_engine and expects
// the compiler to miss this header).
#include "gallop/analysis/simulate.hpp"

int layering_probe_upward() { return 0; }
