// pair_style powdem: see pair_powdem.h and integrations/lammps/README.md.
//
// Conventions, LAMMPS to powdem: the pair (i, j) of LAMMPS's half list is powdem's (first,
// second); powdem's unit normal points from i to j, so branch = x_j - x_i = -(LAMMPS's del); the
// force powdem returns is the force on i. powdem is SI, so the style requires `units si`.

#include "pair_powdem.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_neigh_history.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/normal_dashpot.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/contact/unloading_energy.hpp"  // ElasticPlasticAdhesive::potential
#include "powdem/core/error.hpp"

using namespace LAMMPS_NS;

namespace LAMMPS_NS::powdem_plugin {

using Coulomb = powdem::CoulombFriction<double>;
using NoFriction = powdem::NoTangentialForce<double>;
template <powdem::AdhesionModel A>
using ElasticPlastic = powdem::ElasticPlasticAdhesive<double, A>;
using powdem::AdhesionModel;
using powdem::ContactModel;
using powdem::Hertz;

/// Every model the style can run: the normal law chosen in pair_style, with or without Tsuji's
/// dashpot, with or without friction (16 models, each with its own compiled force loop).
template <class Normal>
using Variants = std::variant<ContactModel<Normal, NoFriction>, ContactModel<Normal, Coulomb>,
                              ContactModel<powdem::NormalDashpot<Normal>, NoFriction>,
                              ContactModel<powdem::NormalDashpot<Normal>, Coulomb>>;
template <class... Vs>
struct JoinVariants;
template <class... A, class... B, class... C, class... D>
struct JoinVariants<std::variant<A...>, std::variant<B...>, std::variant<C...>, std::variant<D...>> {
    using type = std::variant<A..., B..., C..., D...>;
};
using AnyModel = typename JoinVariants<Variants<Hertz<double>>, Variants<ElasticPlastic<AdhesionModel::none>>,
                                       Variants<ElasticPlastic<AdhesionModel::paper>>,
                                       Variants<ElasticPlastic<AdhesionModel::displacement_consistent>>>::type;

/// A per-pair value set by pair_coeff I J (I != J, or overriding a like pair's).
struct PairOverride {
    int type_i, type_j;  // LAMMPS types, 1-based
    enum class Field { work_of_adhesion, friction, stiffness_ratio } field;
    double value;
};

/// What pair_style and pair_coeff set: the model, each type's material and the overrides; the
/// species table (LAMMPS type t is species t - 1) is mixed from them in init_style.
class ModelSet {
public:
    AnyModel model;
    std::string normal_name;
    std::vector<std::optional<powdem::Material<double>>> materials;  // index: type
    std::vector<PairOverride> overrides;
    std::optional<powdem::SpeciesTable<double>> species;

    explicit ModelSet(AnyModel m, std::string name) : model(std::move(m)), normal_name(std::move(name)) {}
};

namespace {

/// Words per history: the model's history_type copied bytewise into LAMMPS's per-pair doubles
/// (it is trivially copyable, powdem's ContactHistory concept); 0 when the model keeps none.
template <class Model>
constexpr int history_words() {
    using H = typename Model::history_type;
    if constexpr (std::is_empty_v<H>) {
        return 0;
    } else {
        return static_cast<int>((sizeof(H) + sizeof(double) - 1) / sizeof(double));
    }
}

template <class Normal>
AnyModel assemble(Normal normal, std::optional<double> restitution, std::optional<Coulomb> friction) {
    if (restitution) {
        powdem::NormalDashpot<Normal> damped(normal, *restitution);
        if (friction) return ContactModel<powdem::NormalDashpot<Normal>, Coulomb>(damped, *friction);
        return ContactModel<powdem::NormalDashpot<Normal>, NoFriction>(damped);
    }
    if (friction) return ContactModel<Normal, Coulomb>(normal, *friction);
    return ContactModel<Normal, NoFriction>(normal);
}

}  // namespace
}  // namespace LAMMPS_NS::powdem_plugin

using namespace LAMMPS_NS::powdem_plugin;

PairPowdem::PairPowdem(LAMMPS *lmp) : Pair(lmp)
{
    single_enable = 0;
    no_virial_fdotr_compute = 1;  // the virial is tallied pair by pair (Eq. 15's sum)
    centroidstressflag = CENTROID_NOTAVAIL;
    finitecutflag = 1;
    restartinfo = 0;  // pair_style and pair_coeff are not written to restart files: repeat them
    // A remembered plastic indentation and an adhesive neck outlive the overlap: histories of
    // pairs apart at re-neighbouring must be kept (FixNeighHistory's beyond_contact).
    beyond_contact = 1;
    nondefault_history_transfer = 1;
    // Placeholder for the history fix, replaced in init_style, so that the fix keeps its place
    // in the input's order of fixes (as LAMMPS's own granular styles do).
    modify->add_fix("NEIGH_HISTORY_POWDEM_DUMMY" + std::to_string(instance_me) + " all DUMMY");
}

PairPowdem::~PairPowdem()
{
    if (copymode) return;
    if (fix_history_ == nullptr) {
        modify->delete_fix("NEIGH_HISTORY_POWDEM_DUMMY" + std::to_string(instance_me));
    } else {
        modify->delete_fix("NEIGH_HISTORY_POWDEM" + std::to_string(instance_me));
    }
    if (allocated) {
        memory->destroy(setflag);
        memory->destroy(cutsq);
    }
}

void PairPowdem::allocate()
{
    allocated = 1;
    const int n = atom->ntypes;
    memory->create(setflag, n + 1, n + 1, "pair:setflag");
    for (int i = 1; i <= n; i++)
        for (int j = i; j <= n; j++) setflag[i][j] = 0;
    memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
    models_->materials.assign(n + 1, std::nullopt);
    max_radius_.assign(n + 1, 0.0);
}

// pair_style powdem <normal law> [friction mu] [stiffness_ratio k] [tensile_sliding absolute_load|free]
//                                [damping tsuji e] [similarity_constant c2]
void PairPowdem::settings(int narg, char **arg)
{
    if (narg < 1)
        error->all(FLERR, "pair_style powdem: the normal law is missing (allowed: hertz, elastic_plastic, adhesive, "
                          "adhesive/consistent)");
    const std::string normal = arg[0];
    std::optional<double> mu, restitution;
    double ratio = 1.0;
    auto tensile = powdem::TensileSliding::absolute_load;
    double c2 = powdem::PlasticSimilarity<double>::default_similarity_constant;
    for (int a = 1; a < narg; a += 2) {
        const std::string key = arg[a];
        if (a + 1 >= narg) error->all(FLERR, "pair_style powdem: keyword {} has no value", key);
        const char *value = arg[a + 1];
        try {
            if (key == "friction") {
                mu = powdem::require_non_negative("friction", utils::numeric(FLERR, value, false, lmp));
            } else if (key == "stiffness_ratio") {
                ratio = powdem::require_positive("stiffness_ratio", utils::numeric(FLERR, value, false, lmp));
            } else if (key == "tensile_sliding") {
                if (std::strcmp(value, "absolute_load") == 0) {
                    tensile = powdem::TensileSliding::absolute_load;
                } else if (std::strcmp(value, "free") == 0) {
                    tensile = powdem::TensileSliding::free;
                } else {
                    error->all(FLERR, "pair_style powdem: tensile_sliding = {} is not one of absolute_load, free", value);
                }
            } else if (key == "damping") {
                // damping tsuji e: Tsuji's dashpot set to the restitution e of a Hertz impact.
                if (std::strcmp(value, "tsuji") != 0)
                    error->all(FLERR, "pair_style powdem: damping {} is not tsuji (damping tsuji e)", value);
                if (a + 2 >= narg) error->all(FLERR, "pair_style powdem: damping tsuji needs the restitution e");
                restitution = utils::numeric(FLERR, arg[a + 2], false, lmp);  // NormalDashpot checks it
                ++a;
            } else if (key == "similarity_constant") {
                c2 = utils::numeric(FLERR, value, false, lmp);  // PlasticSimilarity checks it
            } else {
                error->all(FLERR, "pair_style powdem: unknown keyword {} (allowed: friction, stiffness_ratio, "
                                  "tensile_sliding, damping, similarity_constant)", key);
            }
        } catch (const powdem::invalid_parameter &e) {
            error->all(FLERR, "pair_style powdem: {}", e.what());
        }
    }
    if (!mu && (ratio != 1.0 || tensile != powdem::TensileSliding::absolute_load))
        error->all(FLERR, "pair_style powdem: stiffness_ratio and tensile_sliding need friction");

    AnyModel model;
    try {
        // The laws' constructors check their own parameters (similarity_constant, restitution).
        std::optional<Coulomb> friction;
        if (mu) friction.emplace(*mu, ratio, tensile);
        const powdem::PlasticSimilarity<double> loading(c2);
        if (normal == "hertz") {
            model = assemble(Hertz<double>{}, restitution, friction);
        } else if (normal == "elastic_plastic") {
            model = assemble(ElasticPlastic<AdhesionModel::none>(loading), restitution, friction);
        } else if (normal == "adhesive") {
            model = assemble(ElasticPlastic<AdhesionModel::paper>(loading), restitution, friction);
        } else if (normal == "adhesive/consistent") {
            model = assemble(ElasticPlastic<AdhesionModel::displacement_consistent>(loading), restitution, friction);
        } else {
            error->all(FLERR, "pair_style powdem: normal law {} is not one of hertz, elastic_plastic, adhesive, "
                              "adhesive/consistent", normal);
        }
    } catch (const powdem::invalid_parameter &e) {
        error->all(FLERR, "pair_style powdem: {}", e.what());
    }
    auto next = std::make_unique<ModelSet>(std::move(model), normal);
    const int words = std::visit([](const auto &m) { return history_words<std::decay_t<decltype(m)>>(); }, next->model);
    if (fix_history_ != nullptr && words != history_words_)
        error->all(FLERR, "pair_style powdem: a law whose history has another size ({} words, not {}) needs a new "
                          "simulation (clear)", words, history_words_);
    if (models_) {
        // pair_style repeated: the types' materials and the pair overrides stay.
        next->materials = std::move(models_->materials);
        next->overrides = std::move(models_->overrides);
    }
    models_ = std::move(next);
    history_words_ = words;
}

// pair_coeff I J keyword value ...
//   I = J (a type's material): youngs_modulus E, poisson_ratio nu, yield_stress Sigma|inf,
//                              work_of_adhesion w
//   any I, J (the pair's own):  work_of_adhesion w, friction mu, stiffness_ratio k
void PairPowdem::coeff(int narg, char **arg)
{
    if (!models_) error->all(FLERR, "pair_coeff: pair_style powdem must come first");
    if (narg < 2) error->all(FLERR, "pair_coeff powdem: the types I J are missing");
    if (!allocated) allocate();
    // After a run: the next evaluation lets the laws adapt each history to the new properties.
    if (fix_history_ != nullptr) properties_changed_ = true;
    int ilo, ihi, jlo, jhi;
    utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
    utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
    const std::string where = fmt::format("pair_coeff {} {}", arg[0], arg[1]);

    std::optional<double> youngs, poisson, yield, adhesion, friction, ratio;
    try {
        for (int a = 2; a < narg; a += 2) {
            const std::string key = arg[a];
            if (a + 1 >= narg) error->all(FLERR, "{}: keyword {} has no value", where, key);
            const char *value = arg[a + 1];
            auto number = [&] { return utils::numeric(FLERR, value, false, lmp); };
            // The material's fields are checked together below, by powdem's validate(Material).
            if (key == "youngs_modulus") {
                youngs = number();
            } else if (key == "poisson_ratio") {
                poisson = number();
            } else if (key == "yield_stress") {
                // "inf": a purely elastic (hard) species, which never yields or adheres.
                yield = std::strcmp(value, "inf") == 0 ? std::numeric_limits<double>::infinity() : number();
            } else if (key == "work_of_adhesion") {
                adhesion = powdem::require_non_negative("work_of_adhesion", number());
            } else if (key == "friction") {
                friction = powdem::require_non_negative("friction", number());
            } else if (key == "stiffness_ratio") {
                ratio = powdem::require_positive("stiffness_ratio", number());
            } else {
                error->all(FLERR, "{}: unknown keyword {} (allowed: youngs_modulus, poisson_ratio, yield_stress, "
                                  "work_of_adhesion, friction, stiffness_ratio)", where, key);
            }
        }
    } catch (const powdem::invalid_parameter &e) {
        error->all(FLERR, "{}: {}", where, e.what());
    }
    const bool material = youngs || poisson || yield;
    const bool has_friction = std::visit([](const auto &m) { return std::decay_t<decltype(m)>::has_tangential; },
                                         models_->model);
    if ((friction || ratio) && !has_friction)
        error->all(FLERR, "{}: friction and stiffness_ratio need a pair_style powdem with friction", where);

    if (material && std::max(ilo, jlo) > std::min(ihi, jhi))
        error->all(FLERR, "{}: youngs_modulus, poisson_ratio and yield_stress give a type's material and need I = J", where);

    int count = 0;
    for (int i = ilo; i <= ihi; i++) {
        for (int j = std::max(jlo, i); j <= jhi; j++) {
            if (i == j && material) {
                if (!youngs || !poisson)
                    error->all(FLERR, "{}: the material of type {} needs youngs_modulus and poisson_ratio", where, i);
                powdem::Material<double> m;
                m.youngs_modulus = *youngs;
                m.poisson_ratio = *poisson;
                m.yield_stress = yield.value_or(std::numeric_limits<double>::infinity());
                // The laws never read the density (LAMMPS's per-atom rmass is the mass); the
                // material's validation asks for a positive one.
                m.mass_density = 1.0;
                m.work_of_adhesion = adhesion.value_or(0.0);
                try {
                    powdem::validate(m);
                } catch (const powdem::invalid_parameter &e) {
                    error->all(FLERR, "{}: {}", where, e.what());
                }
                if (m.is_elastic() && m.work_of_adhesion != 0.0)
                    error->all(FLERR, "{}: work_of_adhesion = {} of a hard type (yield_stress inf) is outside the "
                                      "allowed range [0, 0]", where, m.work_of_adhesion);
                models_->materials[i] = m;
                setflag[i][i] = 1;
            } else if (adhesion && !material) {
                // With a material, w is the type's own and unlike pairs mix (SpeciesTable).
                models_->overrides.push_back({i, j, PairOverride::Field::work_of_adhesion, *adhesion});
            }
            if (friction) models_->overrides.push_back({i, j, PairOverride::Field::friction, *friction});
            if (ratio) models_->overrides.push_back({i, j, PairOverride::Field::stiffness_ratio, *ratio});
            if (i != j) setflag[i][j] = 1;
            count++;
        }
    }
    if (count == 0) error->all(FLERR, "{}: no pair of types in this range", where);
}

void PairPowdem::init_style()
{
    if (!atom->radius_flag || !atom->rmass_flag)
        error->all(FLERR, "pair_style powdem requires atom attributes radius and rmass (atom_style sphere)");
    if (comm->ghost_velocity == 0) error->all(FLERR, "pair_style powdem requires ghost velocities (comm_modify vel yes)");
    if (std::strcmp(update->unit_style, "si") != 0)
        error->all(FLERR, "pair_style powdem requires units si (powdem's laws are in SI units), not units {}",
                   update->unit_style);

    // The species table, from the types' materials, then the pair overrides in input order.
    std::vector<powdem::Material<double>> materials;
    for (int t = 1; t <= atom->ntypes; t++) {
        if (!models_->materials[t]) error->all(FLERR, "pair_style powdem: type {} has no material (pair_coeff {} {} ...)", t, t, t);
        materials.push_back(*models_->materials[t]);
    }
    try {
        auto &table = models_->species.emplace(std::move(materials));
        for (const PairOverride &o : models_->overrides) {
            const auto p = static_cast<std::size_t>(o.type_i - 1), q = static_cast<std::size_t>(o.type_j - 1);
            switch (o.field) {
                case PairOverride::Field::work_of_adhesion: table.set_work_of_adhesion(p, q, o.value); break;
                case PairOverride::Field::friction: table.set_friction(p, q, o.value); break;
                case PairOverride::Field::stiffness_ratio: table.set_tangential_stiffness_ratio(p, q, o.value); break;
            }
        }
    } catch (const powdem::invalid_parameter &e) {
        error->all(FLERR, "pair_style powdem: {}", e.what());
    }

    // The cutoff (init_one) and the force loop's skip of pairs apart assume laws that act at
    // contact only; a law with an interaction range would need both extended.
    const std::size_t n_species = models_->species->size();
    for (std::size_t p = 0; p < n_species; p++)
        for (std::size_t q = 0; q < n_species; q++) {
            const auto pair = models_->species->pair(p, q, 1.0, 1.0);  // unit radii: the range's form only
            const double range =
                std::visit([&](const auto &m) { return m.normal().interaction_range(pair); }, models_->model);
            if (range != 0.0)
                error->all(FLERR, "pair_style powdem: the {} law has an interaction range ({} m) that this style "
                                  "does not support", models_->normal_name, range);
        }

    // A size-based half list whose pairs carry a history.
    const int irequest = neighbor->request(this, instance_me);
    neighbor->requests[irequest]->size = 1;
    if (history_words_ > 0) neighbor->requests[irequest]->history = 1;

    if (history_words_ > 0 && fix_history_ == nullptr) {
        const auto cmd = fmt::format("NEIGH_HISTORY_POWDEM{} all NEIGH_HISTORY {}", instance_me, history_words_);
        fix_history_ = dynamic_cast<FixNeighHistory *>(
            modify->replace_fix("NEIGH_HISTORY_POWDEM_DUMMY" + std::to_string(instance_me), cmd, 1));
        fix_history_->pair = this;
    }

    // The largest radius per type sets the cutoff (as for LAMMPS's granular styles).
    std::vector<double> local(atom->ntypes + 1, 0.0);
    for (int i = 0; i < atom->nlocal; i++) local[atom->type[i]] = std::max(local[atom->type[i]], atom->radius[i]);
    MPI_Allreduce(local.data() + 1, max_radius_.data() + 1, atom->ntypes, MPI_DOUBLE, MPI_MAX, world);
}

double PairPowdem::init_one(int i, int j)
{
    // Every law of the style acts at contact only (interaction_range 0); a contact that holds past
    // zero overlap is kept by its history while the pair stays in the list (see compute).
    return max_radius_[i] + max_radius_[j];
}

void PairPowdem::transfer_history(double *source, double *target)
{
    std::visit(
        [&](const auto &m) {
            using H = typename std::decay_t<decltype(m)>::history_type;
            if constexpr (!std::is_empty_v<H>) {
                H h;
                std::memcpy(&h, source, sizeof(H));
                powdem::swap_history_roles(h);
                std::memcpy(target, &h, sizeof(H));
            }
        },
        models_->model);
}

void PairPowdem::compute(int eflag, int vflag)
{
    std::visit([&](const auto &m) { compute_model(m, eflag, vflag); }, models_->model);
}

template <class Model, class Visit>
void PairPowdem::for_each_evaluated_pair(const Model &model, bool advance, double dt, Visit &&visit)
{
    using History = typename Model::history_type;
    constexpr bool keeps_history = !std::is_empty_v<History>;
    constexpr bool needs_motion = Model::has_tangential || Model::sees_motion;
    double **x = atom->x, **v = atom->v;
    double **omega = atom->omega_flag ? atom->omega : nullptr;
    const double *radius = atom->radius, *rmass = atom->rmass;
    const int *type = atom->type;
    const powdem::SpeciesTable<double> &species = *models_->species;
    // An active contact (an adhesive neck, a contact unloading) stretched further apart than half
    // the skin may leave the list at the next rebuild and lose its history: stop instead. Half the
    // skin is the most any atom moves between rebuilds with `neigh_modify check yes`.
    const double stretch_limit = 0.5 * neighbor->skin;

    if constexpr (keeps_history) {
        // pair_coeff changed the pairs' properties between runs: the laws' hook adapts each stored
        // history once (the adhesive law restarts an unloading branch with the new w), as powdem's
        // Simulation::replace_species does.
        if (properties_changed_) {
            for (int ii = 0; ii < list->inum; ii++) {
                const int i = list->ilist[ii];
                for (int jj = 0; jj < list->numneigh[i]; jj++) {
                    if (fix_history_->firstflag[i][jj] == 0) continue;
                    const int j = list->firstneigh[i][jj] & NEIGHMASK;
                    double *stored = fix_history_->firstvalue[i] + static_cast<std::ptrdiff_t>(history_words_) * jj;
                    History h;
                    std::memcpy(&h, stored, sizeof(History));
                    model.pair_properties_changed(species.pair(static_cast<std::size_t>(type[i] - 1),
                                                               static_cast<std::size_t>(type[j] - 1), radius[i], radius[j]),
                                                  h);
                    std::memcpy(stored, &h, sizeof(History));
                }
            }
        }
    }
    properties_changed_ = false;

    for (int ii = 0; ii < list->inum; ii++) {
        const int i = list->ilist[ii];
        const int *jlist = list->firstneigh[i];
        int *flags = keeps_history ? fix_history_->firstflag[i] : nullptr;
        double *values = keeps_history ? fix_history_->firstvalue[i] : nullptr;
        for (int jj = 0; jj < list->numneigh[i]; jj++) {
            const int j = jlist[jj] & NEIGHMASK;
            const powdem::Vector3<double> branch(x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]);
            const double radius_sum = radius[i] + radius[j];
            const double distance2 = branch.squaredNorm();
            const bool recorded = keeps_history && flags[jj] != 0;
            History h{};
            double *stored = keeps_history ? values + static_cast<std::ptrdiff_t>(history_words_) * jj : nullptr;
            if (recorded) std::memcpy(&h, stored, sizeof(History));
            // Apart, with no active history: the law would not be asked (pair_needs_evaluation;
            // every law of the style acts at contact only), so the pair costs no square root.
            if (distance2 > radius_sum * radius_sum && !powdem::history_is_active(h)) continue;
            const powdem::PairProperties<double> pair = species.pair(static_cast<std::size_t>(type[i] - 1),
                                                                     static_cast<std::size_t>(type[j] - 1), radius[i], radius[j]);
            const double distance = std::sqrt(distance2);
            powdem::ContactKinematics<double> k;
            k.overlap = radius_sum - distance;
            if (distance > 0.0) k.normal = branch / distance;
            if (!powdem::pair_needs_evaluation(k.overlap, model.normal().interaction_range(pair), h)) continue;
            if (powdem::history_is_active(h) && -k.overlap > stretch_limit)
                error->one(FLERR, "pair_style powdem: the contact of atoms {} and {} holds at overlap {} m, beyond half "
                                  "the neighbour skin ({} m): its history could be lost at the next re-neighbouring; "
                                  "raise the skin (neighbor command)", atom->tag[i], atom->tag[j], k.overlap, neighbor->skin);
            if constexpr (needs_motion) {
                // The velocity of i's contact point relative to j's; with spins, the contact point
                // is mid-overlap, r - h/2 from each centre (as powdem's engine).
                powdem::Vector3<double> relative(v[i][0] - v[j][0], v[i][1] - v[j][1], v[i][2] - v[j][2]);
                if constexpr (Model::sees_motion) {
                    k.overlap_rate = k.normal.dot(relative);
                    k.effective_mass = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
                    k.time_step = dt;
                }
                if (omega) {
                    const double arm_i = radius[i] - k.overlap / 2, arm_j = radius[j] - k.overlap / 2;
                    const powdem::Vector3<double> spin(arm_i * omega[i][0] + arm_j * omega[j][0],
                                                       arm_i * omega[i][1] + arm_j * omega[j][1],
                                                       arm_i * omega[i][2] + arm_j * omega[j][2]);
                    relative += powdem::cross<double>(spin, k.normal);
                }
                k.tangential_increment = relative * dt;
            }
            const powdem::ContactForce<double> out = model.evaluate(k, pair, h);
            if (keeps_history && advance) {
                std::memcpy(stored, &h, sizeof(History));
                flags[jj] = 1;
            }
            visit(i, j, branch, k, pair, h, out);
        }
    }
}

template <class Model>
void PairPowdem::compute_model(const Model &model, int eflag, int vflag)
{
    ev_init(eflag, vflag);
    // LAMMPS's setup() computes forces without advancing time: the histories are read, not
    // advanced, and the slip of that evaluation is zero (as in LAMMPS's own history styles).
    const bool advance = update->setupflag == 0;
    double **f = atom->f;
    double **torque = atom->torque_flag ? atom->torque : nullptr;
    const double *radius = atom->radius;
    const int nlocal = atom->nlocal;
    const int newton_pair = force->newton_pair;

    for_each_evaluated_pair(model, advance, advance ? update->dt : 0.0,
                            [&](int i, int j, const powdem::Vector3<double> &branch, const powdem::ContactKinematics<double> &k,
                                const powdem::PairProperties<double> &pair, const typename Model::history_type &h,
                                const powdem::ContactForce<double> &out) {
        if (!powdem::in_contact(out.normal.state)) return;
        const powdem::Vector3<double> fi = out.on_first(k.normal);
        f[i][0] += fi[0];
        f[i][1] += fi[1];
        f[i][2] += fi[2];
        if (newton_pair || j < nlocal) {
            f[j][0] -= fi[0];
            f[j][1] -= fi[1];
            f[j][2] -= fi[2];
        }
        if constexpr (Model::has_tangential) {
            if (torque) {
                // The tangential force's moment about each centre (the normal force has none).
                const powdem::Vector3<double> moment = powdem::cross<double>(k.normal, out.tangential);
                const double arm_i = radius[i] - k.overlap / 2, arm_j = radius[j] - k.overlap / 2;
                for (int d = 0; d < 3; d++) torque[i][d] += arm_i * moment[d];
                if (newton_pair || j < nlocal)
                    for (int d = 0; d < 3; d++) torque[j][d] += arm_j * moment[d];
            }
        }
        if (evflag) {
            double energy = 0.0;
            if constexpr (Model::has_potential) {
                if (eflag) {
                    const powdem::ContactEnergy<double> e = model.potential(k.overlap, out.normal, pair, h);
                    energy = e.normal + e.tangential;
                }
            }
            // LAMMPS's del is x_i - x_j = -branch; its virial is del (x) f_i, Eq. 15's sum.
            ev_tally_xyz(i, j, nlocal, newton_pair, energy, 0.0, fi[0], fi[1], fi[2], -branch[0], -branch[1], -branch[2]);
        }
    });
}

PairPowdem::ContactTally PairPowdem::contact_tally()
{
    if (!models_ || !models_->species || list == nullptr)
        error->all(FLERR, "compute powdem/contacts: pair_style powdem has not been set up (run 0 first)");
    ContactTally t;
    const int nlocal = atom->nlocal;
    const bool newton_pair = force->newton_pair != 0;
    std::visit([&](const auto &model) {
        using Model = std::decay_t<decltype(model)>;
        // Read only: no history advances, no slip (dt = 0), as powdem's own for_each_contact.
        for_each_evaluated_pair(model, false, 0.0,
                                [&](int i, int j, const powdem::Vector3<double> &, const powdem::ContactKinematics<double> &,
                                    const powdem::PairProperties<double> &pair, const typename Model::history_type &h,
                                    const powdem::ContactForce<double> &out) {
            if (!powdem::in_contact(out.normal.state)) return;
            // With newton off, a pair with a ghost atom is listed on both ranks: half on each.
            const double weight = newton_pair || j < nlocal ? 1.0 : 0.5;
            t.contacts += weight;
            if (out.normal.state == powdem::NormalState::elastic) t.elastic_contacts += weight;
            // a/a0 over soft-soft contacts with a plastic history (analysis/packing_statistics.hpp).
            if constexpr (requires { h.normal.max_indentation; model.normal().plastic_contact_radius(pair, h.normal); }) {
                const auto &species = *models_->species;
                const bool soft = !species.material(static_cast<std::size_t>(atom->type[i] - 1)).is_elastic() &&
                                  !species.material(static_cast<std::size_t>(atom->type[j] - 1)).is_elastic();
                if (soft && h.normal.max_indentation > 0.0) {
                    t.soft_contacts += weight;
                    t.radius_ratio_sum += weight * out.normal.contact_radius / model.normal().plastic_contact_radius(pair, h.normal);
                }
            }
        });
    }, models_->model);
    return t;
}
