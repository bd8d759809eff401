// Must NOT compile: a part of the rigid engine (src/engine/rigid/, built into the engine
// layer) may not see the analysis layer (CTest layering_engine_rigid_upward_include_fails).
#include "../../src/engine/rigid/modes.hpp"
#include "gallop/analysis/simulate.hpp"

int layering_probe_rigid_upward() { return 0; }
