#pragma once
/// @file
/// A simulation's construction inputs as a list of named values, with a compact hash: what a
/// checkpoint records so that a restore into a Simulation built from other inputs (another
/// friction coefficient, Young's modulus, work of adhesion, mass scaling, ...) is refused, naming
/// the first input that differs (Simulation::parameter_fingerprint, io/checkpoint.hpp).
///
/// Laws and damping policies take part through an optional member
///     template <class Visitor> void visit_parameters(Visitor&& visit) const;
/// calling visit(name, value) for each parameter (value: a floating-point, integer, bool or enum);
/// a type without it is described by its type alone (docs/concepts/normal_law.md, tangential_law.md,
/// damping.md).

#include <charconv>
#include <cstddef>
#include <concepts>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "powdem/core/error.hpp"

namespace powdem {

/// Named values in the order they were added; two fingerprints are equal when every name and
/// value is. Values are kept as text that reads back to the same bits (shortest round-trip form
/// for floating point), so a difference in the last bit shows.
class ParameterFingerprint {
public:
    /// One named value.
    struct Entry {
        std::string name;   ///< dotted path, e.g. "model.tangential.friction_coefficient"
        std::string value;  ///< the value as exact text
        friend bool operator==(const Entry&, const Entry&) = default;  ///< same name and value
    };

    /// Appends name = value (floating point, integer, bool or enum: an enum as its underlying integer).
    template <class V>
        requires std::is_arithmetic_v<V> || std::is_enum_v<V>
    void add(std::string name, V value) {
        entries_.push_back({std::move(name), format(value)});
    }

    /// Appends an entry whose value is already text (a checkpoint's reader).
    void add_text(std::string name, std::string value) { entries_.push_back({std::move(name), std::move(value)}); }

    /// Every entry of `other` with `prefix` before its name.
    void append(std::string_view prefix, const ParameterFingerprint& other) {
        for (const Entry& e : other.entries_) entries_.push_back({std::string(prefix) + e.name, e.value});
    }

    /// The entries, in the order added.
    [[nodiscard]] const std::vector<Entry>& entries() const noexcept { return entries_; }
    /// Whether there is no entry.
    [[nodiscard]] bool empty() const noexcept { return entries_.empty(); }

    /// FNV-1a 64 of every "name=value\n": a compact summary (equal fingerprints, equal hashes).
    [[nodiscard]] std::uint64_t hash() const noexcept {
        std::uint64_t h = 14695981039346656037ULL;
        const auto mix = [&h](std::string_view s) {
            for (const char c : s) {
                h ^= static_cast<unsigned char>(c);
                h *= 1099511628211ULL;
            }
        };
        for (const Entry& e : entries_) {
            mix(e.name);
            mix("=");
            mix(e.value);
            mix("\n");
        }
        return h;
    }

    friend bool operator==(const ParameterFingerprint&, const ParameterFingerprint&) = default;  ///< entry by entry

private:
    template <class V>
    static std::string format(V value) {
        if constexpr (std::is_enum_v<V>) {
            return format(static_cast<std::underlying_type_t<V>>(value));
        } else if constexpr (std::same_as<V, bool>) {
            return value ? "true" : "false";
        } else {
            char buffer[64];
            const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round trip
            if (ec != std::errc{}) throw invalid_parameter("powdem: ParameterFingerprint: a value could not be formatted");
            return std::string(buffer, end);
        }
    }

    std::vector<Entry> entries_;
};

namespace detail {
// A visitor that accepts whatever visit_parameters passes, to detect the member.
struct ParameterProbe {
    template <class V>
    void operator()(std::string_view, V) const noexcept {}
};
}  // namespace detail

/// Whether X has the optional `visit_parameters(visitor)` member (see the file comment).
template <class X>
concept HasVisitParameters = requires(const X& x) { x.visit_parameters(detail::ParameterProbe{}); };

/// The parameters x reports through visit_parameters; empty for a type without the member.
template <class X>
[[nodiscard]] ParameterFingerprint parameters_of(const X& x) {
    ParameterFingerprint out;
    if constexpr (HasVisitParameters<X>) {
        x.visit_parameters([&out](std::string_view name, auto value) { out.add(std::string(name), value); });
    }
    return out;
}

/// The first difference between the parameters a state was written with and the ones it is read
/// into, as "checkpoint was written with NAME = A, this simulation has B" (an entry on one side
/// only reads "(absent)"); nothing when they are equal.
[[nodiscard]] inline std::optional<std::string> first_parameter_difference(const ParameterFingerprint& written,
                                                                           const ParameterFingerprint& here) {
    const auto& a = written.entries();
    const auto& b = here.entries();
    const auto message = [](const std::string& name, const std::string& was, const std::string& is) {
        return "checkpoint was written with " + name + " = " + was + ", this simulation has " + is;
    };
    for (std::size_t k = 0; k < a.size() || k < b.size(); ++k) {
        if (k < a.size() && k < b.size() && a[k] == b[k]) continue;
        if (k < a.size() && k < b.size() && a[k].name == b[k].name) return message(a[k].name, a[k].value, b[k].value);
        // The lists part: name whichever entry the other side lacks.
        if (k < a.size()) {
            for (std::size_t j = k; j < b.size(); ++j) {
                if (b[j].name == a[k].name) return message(b[k].name, "(absent)", b[k].value);
            }
            return message(a[k].name, a[k].value, "(absent)");
        }
        return message(b[k].name, "(absent)", b[k].value);
    }
    return std::nullopt;
}

}  // namespace powdem
