#pragma once
/// \file
/// A stage of a loading path (docs/concepts/stage.md): a name, a controller, a stop criterion,
/// an observation cadence and a step limit, plus optional actions when it begins and ends.

#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// One stage of a run_stages() sequence. The controller and criterion are type-erased so that
/// stages of different kinds form one sequence; a stateful part the caller wants to checkpoint
/// is kept by the caller and wrapped by reference (std::ref, or a lambda capturing it).
template <class Sim>
struct Stage {
    using scalar_type = typename Sim::scalar_type;

    Stage() = default;
    /// A stage from any Controller and StopCriterion (copied; pass std::ref to keep one outside).
    template <class C, class S>
    Stage(std::string stage_name, C c, S s, std::uint64_t every = 1000,
          std::uint64_t limit = std::numeric_limits<std::uint64_t>::max())
        : name(std::move(stage_name)), controller(std::move(c)), stop(std::move(s)), observe_every(every), max_steps(limit) {}

    std::string name;                                                  ///< reported in events and errors
    std::function<Matrix3<scalar_type>(const Sim&)> controller;        ///< L before each step (a Controller)
    std::function<bool(const Sim&)> stop;                              ///< asked after each step (a StopCriterion)
    std::uint64_t observe_every = 1000;                                ///< observe when step_count() is a multiple
    std::uint64_t max_steps = std::numeric_limits<std::uint64_t>::max();  ///< steps allowed in this stage
    bool step_limit_is_error = false;  ///< reaching max_steps throws instead of ending the stage
    std::function<void(Sim&)> on_begin;  ///< before the first step (not again on a resume inside the stage)
    std::function<void(Sim&)> on_end;    ///< after the last step, before the next stage begins
};

/// What a type must offer to be run as a stage (Stage<Sim> models it).
template <class S, class Sim>
concept LoadingStage = requires(S& s, const Sim& view, Sim& sim) {
    { s.name } -> std::convertible_to<std::string_view>;
    { s.controller(view) } -> std::convertible_to<Matrix3<typename Sim::scalar_type>>;
    { s.stop(view) } -> std::convertible_to<bool>;
    { s.observe_every } -> std::convertible_to<std::uint64_t>;
    { s.max_steps } -> std::convertible_to<std::uint64_t>;
    { s.step_limit_is_error } -> std::convertible_to<bool>;
};

/// Where a sequence of stages is: the stage, the steps it has taken and whether its on_begin
/// has run. Plain data: a checkpoint stores it and run_stages() resumes from it.
struct StagePosition {
    std::size_t stage = 0;
    std::uint64_t stage_steps = 0;
    std::uint8_t entered = 0;  ///< 1 once the stage's on_begin ran (a byte, not bool: a checkpoint holds it)
};

/// Throws invalid_parameter naming the field if `at` is no position a run of `stage_count` stages
/// could have saved: a stage past the last (stage_count itself is the end: nothing left to run),
/// or `entered` other than 0 or 1 (a corrupt checkpoint). run_stages() checks the position it
/// starts from; a tool that restores one from a checkpoint checks it there, before it writes
/// anything.
inline void require_stage_position(const StagePosition& at, std::size_t stage_count) {
    if (at.stage > stage_count) {
        throw invalid_parameter("powdem: StagePosition::stage = " + std::to_string(at.stage) +
                                " is outside the allowed range [0, " + std::to_string(stage_count) + "]");
    }
    (void)require_flag("StagePosition::entered", at.entered);
}

}  // namespace powdem
