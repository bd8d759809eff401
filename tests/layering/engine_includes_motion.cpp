// Must compile: the control for the layering_*upward_include_fails tests (the same build
// of a probe against gallop_engine, including headers of its own layer, its subfolders
// laws/ and rigid/, and below).
#include "../../src/engine/rigid/modes.hpp"
#include "gallop/engine/laws/coulomb.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/motion/motion.hpp"

int layering_probe_downward() { return 0; }
