// The lane kernels (lanes/lane_kernel.hpp) against the laws they vectorise: lane_kernel<Hertz> and
// lane_kernel<CoulombFriction> give, lane by lane, what evaluate() gives contact by contact,
// over sequences of steps that visit every branch (apart, touching, sticking, sliding, tensile
// load under both TensileSliding rules, a turning normal, a = 0, out of contact resets); and
// lane_kernel<ElasticPlasticAdhesive> gives evaluate() to the bit over random loading, unloading,
// snaps and re-touch; ContactModel::evaluate_lanes with the adhesive law, through its kernel or
// (the displacement-consistent variant, which has none) lane by lane, matches the per-contact
// model through loading, adhesive unloading and detachment. Lanes beyond `size` are neither read nor written. And a law
// of the user's, outside the library, gets its own kernel by specialising lane_kernel in this
// file; ContactModel uses it and gives its evaluate() to the bit.

#include <catch2/catch.hpp>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/lanes/lane_kernel.hpp"
#include "powdem/contact/lanes/lane_math.hpp"
#include "plastic_set_spring.hpp"
// The user's kernel must be seen before ContactModel<PlasticSetSpring, ...> is named (below).
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/pair_properties.hpp"

using namespace powdem;

namespace {

using Lanes = ContactLanes<double>;
constexpr int width = Lanes::width;

// A pair(k) or history(k) a kernel must not call (Hertz keeps no history and reads only columns).
struct NotCalled {
    bool* called;
    template <class... A>
    NoHistory& operator()(A...) const {
        *called = true;
        static NoHistory none;
        return none;
    }
};

PairProperties<double> pair_of(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> radius(0.5e-4, 2e-4);
    return make_pair_properties(fig3_material<double>(), radius(rng), radius(rng));
}

// Lane k's unit normal and tangential increment.
void set_kinematics(Lanes& c, int k, const Vector3<double>& normal, const Vector3<double>& increment) {
    c.normal_x[k] = normal[0];
    c.normal_y[k] = normal[1];
    c.normal_z[k] = normal[2];
    c.increment_x[k] = increment[0];
    c.increment_y[k] = increment[1];
    c.increment_z[k] = increment[2];
}

Vector3<double> unit(std::mt19937_64& rng) {
    std::normal_distribution<double> g;
    Vector3<double> n(g(rng), g(rng), g(rng));
    return n.normalized();
}

}  // namespace

// The user's lane kernel for their own law, outside the library: a specialisation of powdem's
// trait in the user's code. Its per-lane inputs beyond the standard columns are the deepest overlap
// (history(k), written back) and whether the pair can yield (pair(k)), gathered into columns of its
// own; each lane runs the law's own force(), so lanes and evaluate() agree to the bit.
namespace user_law {
inline int kernel_calls = 0;  // how often ContactModel ran the kernel (the test checks it did)
}  // namespace user_law

template <>
struct powdem::lane_kernel<user_law::PlasticSetSpring<double>> {
    using Law = user_law::PlasticSetSpring<double>;
    template <class HistoryOf, class PairOf>
    static void evaluate(const Law& law, ContactLanes<double>& c, HistoryOf&& history, PairOf&& pair) noexcept {
        ++user_law::kernel_calls;
        constexpr int w = ContactLanes<double>::width;
        LaneColumn<double> deepest{}, unloading, radius2;
        unloading.fill(law.loading_stiffness);  // lanes beyond size: a separated pair, any stiffness
        for (int k = 0; k < c.size; ++k) {
            deepest[k] = history(k).max_overlap;
            unloading[k] = law.unloading_for(pair(k).is_elastic());
        }
        for (int k = 0; k < w; ++k) {
            const double n = law.force(c.overlap[k], deepest[k], unloading[k]);
            const bool touching = n > 0.0;
            c.normal_force[k] = lane_select(touching, n, 0.0);
            c.touching[k] = lane_select(touching, 1.0, 0.0);
            radius2[k] = lane_select(touching, c.effective_radius[k] * c.overlap[k], 0.0);
        }
        sqrt_lanes<double>(radius2);
        c.contact_radius = radius2;
        for (int k = 0; k < c.size; ++k) history(k).max_overlap = deepest[k];
    }
};

TEST_CASE("Hertz lanes give evaluate() of every lane to the bit", "[contact][lanes]") {
    std::mt19937_64 rng(3);
    Lanes c;
    c.size = width;
    std::vector<PairProperties<double>> pairs;
    for (int k = 0; k < width; ++k) {
        pairs.push_back(pair_of(rng));
        c.set_pair(k, pairs[k]);
        // Separated, exactly touching, light and deep overlaps, and one NaN.
        c.overlap[k] = k % 8 == 0 ? -1e-6 : k % 8 == 1 ? 0.0 : 1e-9 * std::pow(10.0, k % 5) * (1 + k % 3);
    }
    c.overlap[17] = std::numeric_limits<double>::quiet_NaN();
    const Hertz<double> law;
    STATIC_REQUIRE(LaneKernel<Hertz<double>>);
    bool called = false;
    lane_kernel<Hertz<double>>::evaluate(law, c, NotCalled{&called}, NotCalled{&called});
    REQUIRE_FALSE(called);
    for (int k = 0; k < width; ++k) {
        NoHistory none;
        const NormalResponse<double> r = law.evaluate(c.overlap[k], pairs[k], none);
        INFO("lane " << k << ", h = " << c.overlap[k]);
        if (std::isnan(r.force)) {
            // A NaN overlap must give a NaN force, never a plausible 0 (hertz.hpp).
            CHECK(std::isnan(c.normal_force[k]));
            continue;
        }
        // Only products and a square root, the same in both: no contraction can differ.
        CHECK(c.normal_force[k] == r.force);
        CHECK(c.contact_radius[k] == r.contact_radius);
        CHECK((c.touching[k] > 0) == in_contact(r.state));
    }
}

namespace {

// sticking_only: every lane stays under its bound (tiny increments, compressive loads of at least
// half the scale), so each step's block takes the kernel's path without the sliding arithmetic.
void check_coulomb_lanes(bool sticking_only) {
    for (const TensileSliding rule : {TensileSliding::absolute_load, TensileSliding::free}) {
        const CoulombFriction<double> law(0.3, 0.8, rule);
        std::mt19937_64 rng(rule == TensileSliding::free ? 5 : 7);
        std::uniform_real_distribution<double> uniform(0.0, 1.0);
        const int size = width - 5;  // a part-filled set of lanes: the last five are not contacts
        std::vector<TangentialSpring<double>> lane_springs(size), scalar_springs(size);
        std::vector<Vector3<double>> normals(size);
        for (int k = 0; k < size; ++k) normals[k] = unit(rng);
        const PairProperties<double> pair = pair_of(rng);
        std::size_t sliding = 0, sticking = 0, resets = 0, tensile = 0;
        double worst_force = 0.0, worst_spring = 0.0;
        for (int step = 0; step < 40; ++step) {
            Lanes c;
            c.size = size;
            c.effective_radius.fill(pair.effective_radius);
            c.effective_modulus.fill(pair.effective_modulus);
            std::vector<NormalResponse<double>> normal(size);
            std::vector<Vector3<double>> increment(size);
            for (int k = 0; k < size; ++k) {
                // The normal turns a little every step (the spring is rotated into the new plane).
                normals[k] = (normals[k] + 0.05 * unit(rng)).normalized();
                const double a = k % 11 == 3 ? 0.0 : 2e-6 * (0.5 + uniform(rng));  // a = 0: no resistance
                // Some adhesive (tensile) loads, unless every lane must stick.
                const double n = sticking_only ? 1e-2 * (0.5 + uniform(rng)) : (k % 4 == 0 ? -0.3 : 1.0) * 1e-2 * uniform(rng);
                const bool touching = !(k % 13 == 5 && step % 7 == 6);              // occasional loss of contact
                normal[k] = {n, a, touching ? NormalState::unloading : NormalState::detached};
                // Increments from sticking (tiny) to sliding (large) scales.
                increment[k] = (sticking_only ? 1e-12 : k % 3 == 0 ? 1e-7 : 1e-10) * unit(rng);
                set_kinematics(c, k, normals[k], increment[k]);
                c.normal_force[k] = n;
                c.contact_radius[k] = a;
                c.touching[k] = touching ? 1.0 : 0.0;
            }
            bool out_of_range = false;
            lane_kernel<CoulombFriction<double>>::evaluate(
                law, c,
                [&](int k) -> TangentialSpring<double>& {
                    if (k >= size) out_of_range = true;
                    return lane_springs[static_cast<std::size_t>(k < size ? k : 0)];
                },
                [&](int) { return pair; });
            REQUIRE_FALSE(out_of_range);
            for (int k = 0; k < size; ++k) {
                const Vector3<double> expected = law.evaluate(normals[k], increment[k], normal[k], pair, scalar_springs[k]);
                const Vector3<double> got(c.tangential_x[k], c.tangential_y[k], c.tangential_z[k]);
                const double limit = law.sliding_limit(normal[k].force);
                const double scale = std::max(limit, 1e-12);
                worst_force = std::max(worst_force, (got - expected).norm() / scale);
                const double spring_scale = std::max(scalar_springs[k].vector().norm(), 1e-12);
                worst_spring = std::max(worst_spring, (lane_springs[k].vector() - scalar_springs[k].vector()).norm() / spring_scale);
                if (!in_contact(normal[k].state) || normal[k].contact_radius == 0.0) {
                    ++resets;
                    CHECK(got.isZero(0.0));
                    CHECK_FALSE(lane_springs[k].active());
                } else if (expected.norm() >= limit * (1 - 1e-12)) {
                    ++sliding;
                } else {
                    ++sticking;
                }
                tensile += normal[k].force < 0;
            }
        }
        INFO("rule " << (rule == TensileSliding::free ? "free" : "absolute_load") << ": sliding " << sliding << ", sticking "
                     << sticking << ", resets " << resets << ", tensile " << tensile << "; worst force error "
                     << worst_force << ", spring " << worst_spring);
        // Every branch was visited many times, or the agreement would prove little.
        if (sticking_only) {
            REQUIRE(sliding == 0);  // no lane of any step slid: every block took the sticking path
        } else {
            REQUIRE(sliding > 100);
            REQUIRE(tensile > 100);
        }
        REQUIRE(sticking > 100);
        REQUIRE(resets > 40);
        // One arithmetic for both (detail/coulomb_step.hpp), and the project builds without FMA
        // contraction (-ffp-contract=off with POWDEM_ARCH): equal to the bit.
        CHECK(worst_force == 0.0);
        CHECK(worst_spring == 0.0);
    }
}

}  // namespace

TEST_CASE("Coulomb lanes follow evaluate() through sticking, sliding, tension and resets", "[contact][lanes]") {
    check_coulomb_lanes(false);
}

TEST_CASE("Coulomb lanes follow evaluate() in blocks where no lane slides, resets included", "[contact][lanes]") {
    check_coulomb_lanes(true);
}

// The paper's law through its kernel; the displacement-consistent variant, which has none, lane by
// lane inside evaluate_lanes.
TEMPLATE_TEST_CASE("ContactModel::evaluate_lanes with the adhesive law, with and without its kernel, is evaluate()",
                   "[contact][lanes]", (ElasticPlasticAdhesive<double>),
                   (ElasticPlasticAdhesive<double, AdhesionModel::displacement_consistent>)) {
    using Model = ContactModel<TestType, CoulombFriction<double>>;
    STATIC_REQUIRE(Model::has_lane_kernel);
    STATIC_REQUIRE(LaneKernel<TestType> == (TestType::adhesion_model == AdhesionModel::paper));
    const Model model(TestType{}, CoulombFriction<double>{0.3});
    std::mt19937_64 rng(9);
    const int size = width;
    std::vector<PairProperties<double>> pairs;
    std::vector<double> peak;  // each contact is loaded to its own peak overlap, then unloaded
    for (int k = 0; k < size; ++k) {
        pairs.push_back(pair_of(rng));
        peak.push_back(pairs[k].effective_radius * (0.01 + 0.05 * k / size));
    }
    std::vector<typename Model::history_type> lane_histories(size), scalar_histories(size);
    std::vector<Vector3<double>> normals(size);
    for (int k = 0; k < size; ++k) normals[k] = unit(rng);
    std::size_t plastic = 0, unloading = 0, detached = 0;
    double worst = 0.0;
    constexpr int steps = 60;
    for (int step = 0; step < steps; ++step) {
        Lanes c;
        c.size = size;
        std::vector<double> overlap(size);
        std::vector<Vector3<double>> increment(size);
        for (int k = 0; k < size; ++k) {
            // Up to the peak in 20 steps, then down past zero (adhesive unloading, then the snap).
            const double t = step < 20 ? step / 20.0 : 1.0 - 1.3 * (step - 20) / 40.0;
            overlap[k] = peak[k] * t - (k % 9 == 0 ? 1e-6 : 0.0);  // some pairs never touch
            increment[k] = 1e-9 * unit(rng);
            c.overlap[k] = overlap[k];
            set_kinematics(c, k, normals[k], increment[k]);
            c.set_pair(k, pairs[k]);
        }
        model.evaluate_lanes(c, [&](int k) -> typename Model::history_type& { return lane_histories[k]; },
                             [&](int k) { return pairs[k]; });
        for (int k = 0; k < size; ++k) {
            ContactKinematics<double> kin{overlap[k], normals[k], increment[k]};
            const ContactForce<double> f = model.evaluate(kin, pairs[k], scalar_histories[k]);
            INFO("step " << step << ", lane " << k << ", state " << to_string(f.normal.state));
            // The normal law runs the same scalar code in both: equal to the bit.
            if (in_contact(f.normal.state)) REQUIRE(c.normal_force[k] == f.normal.force);
            REQUIRE((c.touching[k] > 0) == in_contact(f.normal.state));
            REQUIRE(lane_histories[k].normal.state == scalar_histories[k].normal.state);
            REQUIRE(lane_histories[k].normal.max_indentation == scalar_histories[k].normal.max_indentation);
            const Vector3<double> got(c.tangential_x[k], c.tangential_y[k], c.tangential_z[k]);
            worst = std::max(worst, (got - f.tangential).norm() / std::max(std::abs(f.normal.force), 1e-12));
            plastic += f.normal.state == NormalState::plastic;
            unloading += f.normal.state == NormalState::unloading;
            detached += f.normal.state == NormalState::detached;
        }
    }
    INFO("plastic " << plastic << ", unloading " << unloading << ", detached " << detached << ", worst tangential error "
                    << worst);
    REQUIRE(plastic > 400);
    REQUIRE(unloading > 400);
    REQUIRE(detached > 50);
    CHECK(worst == 0.0);  // Coulomb's kernel and evaluate() share their arithmetic (see above)
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive lanes give evaluate() to the bit: plastic loading, jittering unloading, "
                   "snaps, re-touch, a hard pair and a NaN",
                   "[contact][lanes]", (ElasticPlasticAdhesive<double>), (ElasticPlasticAdhesive<double, AdhesionModel::none>)) {
    using Law = TestType;
    STATIC_REQUIRE(LaneKernel<Law>);
    const Law law;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const int size = width - 3;  // the last three lanes are not contacts
    std::vector<PairProperties<double>> pairs;
    std::vector<double> peak;
    for (int k = 0; k < size; ++k) {
        pairs.push_back(pair_of(rng));
        peak.push_back(pairs[k].effective_radius * (0.002 + 0.02 * uniform(rng)));
    }
    pairs[5].yield_stress = std::numeric_limits<double>::infinity();  // a hard pair: Hertz throughout
    pairs[6].work_of_adhesion = 0.0;                                    // a soft pair without adhesion
    std::vector<typename Law::history_type> lane(size), scalar(size);
    std::array<std::size_t, 6> visits{};  // per NormalState
    std::size_t nan_lanes = 0;
    for (int step = 0; step < 400; ++step) {
        Lanes c;
        c.size = size;
        for (int k = 0; k < size; ++k) {
            const auto& h = scalar[k];
            double overlap;
            if (h.max_indentation == 0.0 || step < 10) {
                overlap = peak[k] * step / 10.0 - (k % 17 == 0 ? 2e-6 : 0.0);  // loading (a few never touch)
            } else {
                // Anywhere from below the snap to a little past h0: mostly the unloading branch,
                // with snaps, detached and re-formed contacts and plastic reloading among them.
                const UnloadingBranch<double> b = law.unloading_branch(pairs[k], h);
                const double span = h.max_indentation - b.detach_overlap;
                const double u = uniform(rng);
                overlap = u < 0.05   ? b.detach_overlap - 0.3 * span * uniform(rng)       // below the snap
                          : u < 0.15 ? h.max_indentation + 0.02 * span * uniform(rng)  // plastic reloading
                                     : b.detach_overlap + span * uniform(rng);         // on the branch
            }
            if (step == 200 && k == 9) overlap = std::numeric_limits<double>::quiet_NaN();
            c.overlap[k] = overlap;
            c.set_pair(k, pairs[k]);
        }
        bool out_of_range = false;
        lane_kernel<Law>::evaluate(
            law, c,
            [&](int k) -> typename Law::history_type& {
                if (k >= size) out_of_range = true;
                return lane[static_cast<std::size_t>(k < size ? k : 0)];
            },
            [&](int k) {
                if (k >= size) out_of_range = true;
                return pairs[static_cast<std::size_t>(k < size ? k : 0)];
            });
        REQUIRE_FALSE(out_of_range);
        for (int k = 0; k < width; ++k) {
            INFO("step " << step << ", lane " << k << ", h = " << c.overlap[k]);
            if (k >= size) {  // not contacts: no force, not touching
                REQUIRE(c.normal_force[k] == 0.0);
                REQUIRE(c.touching[k] == 0.0);
                continue;
            }
            auto& h = scalar[k];
            double force = 0.0, radius = 0.0;
            bool touching = false;
            if (pair_needs_evaluation(c.overlap[k], law.interaction_range(pairs[k]), h)) {
                const NormalResponse<double> r = law.evaluate(c.overlap[k], pairs[k], h);
                force = r.force;
                radius = r.contact_radius;
                touching = in_contact(r.state);
            }
            INFO("state " << to_string(h.state));
            if (std::isnan(force)) {
                ++nan_lanes;
                REQUIRE(std::isnan(c.normal_force[k]));
            } else {
                REQUIRE(c.normal_force[k] == force);
                REQUIRE(c.contact_radius[k] == radius);
            }
            REQUIRE((c.touching[k] > 0) == touching);
            REQUIRE(lane[k].state == h.state);
            REQUIRE(lane[k].max_indentation == h.max_indentation);
            REQUIRE(lane[k].adhesion_parameter == h.adhesion_parameter);
            REQUIRE(lane[k].detach_radius_ratio == h.detach_radius_ratio);
            REQUIRE(lane[k].touch_indentation == h.touch_indentation);
            REQUIRE(lane[k].detachment_exact == h.detachment_exact);
            ++visits[static_cast<std::size_t>(h.state)];
        }
    }
    INFO("separated " << visits[0] << ", elastic " << visits[1] << ", plastic " << visits[2] << ", unloading " << visits[3]
                      << ", detached " << visits[4] << ", reformed " << visits[5]);
    // Every branch is visited, the fast ones most (the path is drawn so).
    CHECK(visits[static_cast<std::size_t>(NormalState::unloading)] > 5000);
    CHECK(visits[static_cast<std::size_t>(NormalState::plastic)] > 500);
    CHECK(visits[static_cast<std::size_t>(NormalState::detached)] > 500);
    CHECK(visits[static_cast<std::size_t>(NormalState::reformed)] > 100);
    CHECK(visits[static_cast<std::size_t>(NormalState::elastic)] > 100);
    CHECK(nan_lanes == 1);
}

// The onset of unloading starts its branch in the kernel (begin_unloading_branch), then unloads in
// lanes. With strong adhesion the snap bound (9 (pi - 2) c / 4)^(1/3) lies above x = 1/2, so a
// plastic contact that falls below the bound in one step must still go to evaluate(), which
// settles the exact snap: the lanes must use the bound the onset just set, not the history's old
// ratio.
TEST_CASE("ElasticPlasticAdhesive lanes give evaluate() to the bit when an onset of unloading falls "
          "below the snap bound in one step", "[contact][lanes]") {
    using Law = ElasticPlasticAdhesive<double>;
    const Law law;
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<PairProperties<double>> pairs;
    std::vector<Law::history_type> lane(width), scalar(width);
    std::vector<double> peak, bound, target;
    for (int k = 0; k < width; ++k) {
        PairProperties<double> p = pair_of(rng);
        peak.push_back(p.effective_radius * (0.03 + 0.05 * uniform(rng)));  // past the yield indentation
        Law::history_type plastic;
        plastic.max_indentation = peak[k];
        const double a0 = law.plastic_contact_radius(p, plastic);
        // w for a c between 0.06 and 0.5 (Eq. 6 is linear in w): bounds from 0.54 to 1
        const double c_target = 0.06 + 0.44 * uniform(rng);
        p.work_of_adhesion = c_target / adhesion_parameter(1.0, p.effective_modulus, p.contact_pressure(), a0);
        pairs.push_back(p);
        bound.push_back(std::cbrt(9.0 * (std::numbers::pi - 2.0) / 4.0 * c_target));
    }
    int between = 0;  // onsets that land between x = 1/2 and the bound
    for (int step = 0; step < 2; ++step) {
        Lanes c;
        c.size = width;
        for (int k = 0; k < width; ++k) {
            double overlap = peak[k];  // step 0: plastic loading to h0
            if (step == 1) {
                // x from 0.4 to a little above the bound: h = h0 - h_u(0) sqrt(1 - x^2)
                const double x = std::min(0.4 + (bound[k] + 0.1 - 0.4) * uniform(rng), 1.0);
                const Law::history_type& h = scalar[k];
                const double a0 = law.plastic_contact_radius(pairs[k], h);
                const double full_recovery = 2.0 * pairs[k].contact_pressure() * a0 / pairs[k].effective_modulus;
                overlap = h.max_indentation - full_recovery * std::sqrt((1.0 - x) * (1.0 + x));
                between += x >= 0.5 && x <= bound[k];
            }
            c.overlap[k] = overlap;
            c.set_pair(k, pairs[k]);
        }
        lane_kernel<Law>::evaluate(
            law, c, [&](int k) -> Law::history_type& { return lane[static_cast<std::size_t>(k)]; },
            [&](int k) { return pairs[static_cast<std::size_t>(k)]; });
        for (int k = 0; k < width; ++k) {
            INFO("step " << step << ", lane " << k << ", h = " << c.overlap[k]);
            auto& h = scalar[k];
            const NormalState before = h.state;
            const NormalResponse<double> r = law.evaluate(c.overlap[k], pairs[k], h);
            if (step == 0) REQUIRE(h.state == NormalState::plastic);
            if (step == 1) REQUIRE(before == NormalState::plastic);
            REQUIRE(c.normal_force[k] == r.force);
            REQUIRE(c.contact_radius[k] == r.contact_radius);
            REQUIRE((c.touching[k] > 0) == in_contact(r.state));
            REQUIRE(lane[k].state == h.state);
            REQUIRE(lane[k].adhesion_parameter == h.adhesion_parameter);
            REQUIRE(lane[k].detach_radius_ratio == h.detach_radius_ratio);
            REQUIRE(lane[k].touch_indentation == h.touch_indentation);
            REQUIRE(lane[k].detachment_exact == h.detachment_exact);
        }
    }
    INFO("onsets between x = 1/2 and the bound: " << between);
    CHECK(between >= 10);
}

TEST_CASE("lane_select picks a or b to the bit, NaN and signed zeros included", "[contact][lanes]") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(lane_select(true, -0.0, 1.0) == 0.0);
    CHECK(std::signbit(lane_select(true, -0.0, 1.0)));
    CHECK(std::isnan(lane_select(false, 1.0, nan)));
    CHECK(lane_select(false, nan, 2.5) == 2.5);
    CHECK(lane_select(true, 1.5f, 3.0f) == 1.5f);
}

TEMPLATE_TEST_CASE("sqrt_lanes gives std::sqrt's bits in every lane, special values included", "[contact][lanes]", double,
                   float) {
    // The SIMD instruction of the build (AVX-512, AVX, SSE2 or none) against the scalar call: both are
    // IEEE's correctly rounded square root, so they must agree to the bit, over magnitudes from the
    // subnormals to the largest and through zeros, infinity and the NaN of a negative.
    using L = std::numeric_limits<TestType>;
    using Bits = std::conditional_t<sizeof(TestType) == 8, std::uint64_t, std::uint32_t>;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<TestType> mantissa(TestType(1), TestType(2));
    std::uniform_int_distribution<int> exponent(L::min_exponent - L::digits, L::max_exponent - 1);
    const std::array<TestType, 8> special{TestType(0), -TestType(0), L::infinity(), -TestType(1), L::denorm_min(), L::min(),
                                          L::max(), L::quiet_NaN()};
    for (int trial = 0; trial < 50; ++trial) {
        LaneColumn<TestType> in;
        for (int k = 0; k < lane_width; ++k) in[k] = std::ldexp(mantissa(rng), exponent(rng));
        if (trial == 0)
            for (std::size_t i = 0; i < special.size(); ++i) in[5 * i + 3] = special[i];  // spread over the vectors
        LaneColumn<TestType> out = in;
        sqrt_lanes<TestType>(out);
        for (int k = 0; k < lane_width; ++k) {
            const TestType expected = std::sqrt(in[k]);
            INFO("lane " << k << ", x = " << in[k]);
            if (std::isnan(expected)) {
                CHECK(std::isnan(out[k]));
            } else {
                CHECK(std::bit_cast<Bits>(out[k]) == std::bit_cast<Bits>(expected));
            }
        }
    }
}

TEMPLATE_TEST_CASE("lane_compress lists the flagged lanes in order, none to all", "[contact][lanes]", double, float) {
    // double takes the AVX-512 compress where the build has it, float the portable loop; both
    // must give the list a plain loop gives, for every density of flags (0 % to 100 %).
    std::mt19937_64 rng(11);
    for (int percent : {0, 3, 50, 97, 100}) {
        std::bernoulli_distribution flagged(percent / 100.0);
        for (int trial = 0; trial < 20; ++trial) {
            LaneColumn<TestType> flag;
            std::vector<int> expected;
            for (int k = 0; k < lane_width; ++k) {
                flag[k] = flagged(rng) ? TestType(1) : TestType(0);
                if (flag[k] > TestType(0)) expected.push_back(k);
            }
            std::array<int, lane_width + 8> out;
            out.fill(-1);
            const int n = lane_compress<TestType>(flag, out);
            INFO(percent << " % flagged, trial " << trial);
            REQUIRE(n == static_cast<int>(expected.size()));
            CHECK(std::vector<int>(out.begin(), out.begin() + n) == expected);
        }
    }
}

TEST_CASE("A user's law gets its own lane kernel by specialising lane_kernel; ContactModel uses it", "[contact][lanes]") {
    using Law = user_law::PlasticSetSpring<double>;
    using Model = ContactModel<Law, CoulombFriction<double>>;
    STATIC_REQUIRE(LaneKernel<Law>);
    STATIC_REQUIRE(Model::has_lane_kernel);
    const Law law{2e5, 8e5};
    const Model model(law, CoulombFriction<double>{0.3});
    std::mt19937_64 rng(11);
    const int size = width - 3;  // part-filled: lanes beyond size have no history or pair
    std::vector<PairProperties<double>> pairs;
    for (int k = 0; k < size; ++k) {
        PairProperties<double> p = pair_of(rng);
        if (k % 5 == 0) p.yield_stress = std::numeric_limits<double>::infinity();  // hard-hard: no plastic set
        pairs.push_back(p);
    }
    std::vector<typename Model::history_type> lane_histories(size), scalar_histories(size);
    std::vector<Vector3<double>> normals(size);
    for (int k = 0; k < size; ++k) normals[k] = unit(rng);
    std::size_t loading = 0, unloading = 0, open_with_set = 0, never = 0;
    const int calls_before = user_law::kernel_calls;
    constexpr int steps = 50;
    for (int step = 0; step < steps; ++step) {
        Lanes c;
        c.size = size;
        std::vector<double> overlap(size);
        std::vector<Vector3<double>> increment(size);
        for (int k = 0; k < size; ++k) {
            // Up to each pair's own peak in 20 steps, then back to a gap: load, unload, open on the set.
            const double peak = 1e-6 * (1.0 + k % 7);
            const double t = step < 20 ? step / 20.0 : 1.0 - 1.5 * (step - 20) / 30.0;
            overlap[k] = peak * t - (k % 9 == 4 ? 1e-5 : 0.0);  // some pairs never touch
            increment[k] = 1e-9 * unit(rng);
            c.overlap[k] = overlap[k];
            set_kinematics(c, k, normals[k], increment[k]);
            c.set_pair(k, pairs[k]);
        }
        for (int k = size; k < width; ++k) {  // as the engine fills unused lanes: a pair far apart
            c.overlap[k] = -1.0;
            set_kinematics(c, k, Vector3<double>::UnitX(), Vector3<double>::Zero());
            c.effective_radius[k] = c.effective_modulus[k] = 1.0;
        }
        bool out_of_range = false;
        model.evaluate_lanes(
            c,
            [&](int k) -> Model::history_type& {
                if (k >= size) out_of_range = true;
                return lane_histories[static_cast<std::size_t>(k < size ? k : 0)];
            },
            [&](int k) {
                if (k >= size) out_of_range = true;
                return pairs[static_cast<std::size_t>(k < size ? k : 0)];
            });
        REQUIRE_FALSE(out_of_range);
        for (int k = 0; k < size; ++k) {
            const ContactKinematics<double> kin{overlap[k], normals[k], increment[k]};
            const double before = scalar_histories[k].normal.max_overlap;
            const ContactForce<double> f = model.evaluate(kin, pairs[k], scalar_histories[k]);
            INFO("step " << step << ", lane " << k << ", h = " << overlap[k]);
            // The kernel runs the law's own force() per lane: equal to the bit, history included.
            REQUIRE(c.normal_force[k] == f.normal.force);
            REQUIRE(c.contact_radius[k] == f.normal.contact_radius);
            REQUIRE((c.touching[k] > 0) == in_contact(f.normal.state));
            REQUIRE(lane_histories[k].normal.max_overlap == scalar_histories[k].normal.max_overlap);
            REQUIRE(c.tangential_x[k] == f.tangential[0]);
            REQUIRE(c.tangential_y[k] == f.tangential[1]);
            REQUIRE(c.tangential_z[k] == f.tangential[2]);
            if (in_contact(f.normal.state)) (overlap[k] >= before ? loading : unloading) += 1;
            else (before > 0.0 ? open_with_set : never) += 1;
        }
        for (int k = size; k < width; ++k) {
            INFO("unused lane " << k);
            REQUIRE(c.normal_force[k] == 0.0);
            REQUIRE(c.touching[k] == 0.0);
        }
    }
    INFO("loading " << loading << ", unloading " << unloading << ", open on the set " << open_with_set << ", never touched "
                    << never);
    REQUIRE(user_law::kernel_calls - calls_before == steps);  // the kernel, not the lane-by-lane fallback
    REQUIRE(loading > 500);
    REQUIRE(unloading > 200);
    REQUIRE(open_with_set > 200);
    REQUIRE(never > 100);
}

TEST_CASE("Coulomb lanes with per-pair friction and stiffness ratios give evaluate() with each lane's pair", "[contact][lanes]") {
    const CoulombFriction<double> law(0.1, 1.0);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const int size = width;
    std::vector<TangentialSpring<double>> lane_springs(size), scalar_springs(size);
    std::vector<PairProperties<double>> pairs(size);
    for (int k = 0; k < size; ++k) {
        pairs[k] = pair_of(rng);
        // A third take the law's mu, a third set their own, a third set their own mu and ratio.
        if (k % 3 >= 1) pairs[k].friction_coefficient = 0.6 * uniform(rng);
        if (k % 3 == 2) pairs[k].tangential_stiffness_ratio = 0.2 + uniform(rng);
    }
    std::size_t sliding_own = 0, sliding_law = 0;
    for (int step = 0; step < 30; ++step) {
        Lanes c;
        c.size = size;
        std::vector<NormalResponse<double>> normal(size);
        std::vector<Vector3<double>> normals(size), increment(size);
        for (int k = 0; k < size; ++k) {
            c.set_pair(k, pairs[k]);
            normals[k] = unit(rng);
            normal[k] = {1e-2 * uniform(rng), 2e-6 * (0.5 + uniform(rng)), NormalState::unloading};
            increment[k] = (k % 2 == 0 ? 1e-7 : 1e-10) * unit(rng);
            set_kinematics(c, k, normals[k], increment[k]);
            c.normal_force[k] = normal[k].force;
            c.contact_radius[k] = normal[k].contact_radius;
            c.touching[k] = 1.0;
        }
        lane_kernel<CoulombFriction<double>>::evaluate(
            law, c, [&](int k) -> TangentialSpring<double>& { return lane_springs[static_cast<std::size_t>(k)]; },
            [&](int k) { return pairs[static_cast<std::size_t>(k)]; });
        for (int k = 0; k < size; ++k) {
            const Vector3<double> expected = law.evaluate(normals[k], increment[k], normal[k], pairs[k], scalar_springs[k]);
            const Vector3<double> got(c.tangential_x[k], c.tangential_y[k], c.tangential_z[k]);
            INFO("lane " << k << ", step " << step);
            CHECK((got - expected).norm() == 0.0);  // the same arithmetic with the same mu and ratio: to the bit
            CHECK((lane_springs[k].vector() - scalar_springs[k].vector()).norm() == 0.0);
            const double limit = law.sliding_limit(normal[k].force, pairs[k]);
            if (expected.norm() >= limit * (1 - 1e-12)) {
                // Sliding at the pair's mu, not the law's.
                CHECK(expected.norm() == Approx(law.friction_coefficient(pairs[k]) * normal[k].force).epsilon(1e-12));
                (k % 3 == 0 ? sliding_law : sliding_own) += 1;
            }
        }
    }
    CHECK(sliding_law > 50);  // both kinds of lane slid, or the check would prove little
    CHECK(sliding_own > 50);
}
