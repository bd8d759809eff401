// The one Catch2 main of the test binary (v2 or v3: tests/catch_compat.hpp).
#ifdef GALLOP_CATCH2_V3
#include <catch2/catch_session.hpp>
int main(int argc, char* argv[]) { return Catch::Session().run(argc, argv); }
#else
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
#endif
