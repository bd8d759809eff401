// Must compile: the control for layering_upward_include_fails (the same build of a
// probe against gallop_engine, including headers of its own layer and below).
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/motion/motion.hpp"

int layering_probe_downward() { return 0; }
