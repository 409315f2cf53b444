// The yes/no fields of the plain-data states a checkpoint stores are bytes (0 or 1), and
// restoring a state with any other byte is refused: found by fuzz_checkpoint, where a crafted
// checkpoint's byte 2 became an invalid bool (undefined behaviour) in these restores.
#include <catch2/catch.hpp>

#include <vector>

#include "fake_simulation.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;

TEST_CASE("State flags: 0 and 1 restore, any other byte is refused", "[control][checkpoint]") {
    NonProportionalUnloading<double> unloading(1.0);
    unloading.restore({0});
    REQUIRE_FALSE(unloading.axial_phase);
    unloading.restore({1});
    REQUIRE(unloading.axial_phase);
    REQUIRE_THROWS_AS(unloading.restore({2}), invalid_parameter);

    PassPressureMinimum<double> minimum;
    PressureMinimumState<double> s;
    s.started = 1;
    minimum.restore(s);
    REQUIRE(minimum.started);
    s.started = 7;
    REQUIRE_THROWS_AS(minimum.restore(s), invalid_parameter);
}
