#pragma once
/// @file
/// Named opaque sections of a checkpoint (io/checkpoint.hpp) for the state a driver keeps outside
/// the simulation: a controller's phase, a random engine, counters, records.

#include <concepts>
#include <cstddef>
#include <cstring>
#include <functional>
#include <ios>
#include <istream>
#include <limits>
#include <locale>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/io/detail/checkpoint_bytes.hpp"

namespace powdem {

/// Named opaque sections for state kept outside the simulation (controllers, random engines).
/// Names are free-form; a dotted "owner.field" keeps them apart. Stored in name order.
class CheckpointSections {
public:
    using map_type = std::map<std::string, std::string, std::less<>>;  ///< name -> bytes

    /// Any bytes, binary or text; replaces a section of the same name.
    void put(std::string name, std::string bytes) { sections_.insert_or_assign(std::move(name), std::move(bytes)); }

    /// The object representation of a trivially copyable value (a flag, a counter, a phase enum).
    template <class V>
        requires std::is_trivially_copyable_v<V>
    void put_value(std::string name, const V& v) {
        put(std::move(name), std::string(reinterpret_cast<const char*>(&v), sizeof(V)));
    }

    /// The object representations of a run of trivially copyable values (observation rows).
    template <class V>
        requires std::is_trivially_copyable_v<V>
    void put_values(std::string name, const std::vector<V>& v) {
        put(std::move(name), std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(V)));
    }

    /// The text operator<< writes, in the classic locale. Random engines and distributions
    /// define operator<< and operator>> so that reading back restores them exactly ([rand.req.eng]).
    template <class S>
    void put_streamed(std::string name, const S& s) {
        std::ostringstream out;
        out.imbue(std::locale::classic());
        // Enough digits for any float or double a user's operator<< prints to read back exactly.
        out.precision(std::numeric_limits<long double>::max_digits10);
        out << s;
        if (!out) throw invalid_parameter("powdem: CheckpointSections: section '" + name + "' could not be written");
        put(std::move(name), std::move(out).str());
    }

    /// Whether a section of this name exists.
    [[nodiscard]] bool contains(std::string_view name) const { return sections_.find(name) != sections_.end(); }
    /// The number of sections.
    [[nodiscard]] std::size_t size() const noexcept { return sections_.size(); }
    /// Every section, in name order.
    [[nodiscard]] const map_type& all() const noexcept { return sections_; }

    /// The bytes of a section; checkpoint_error (listing the sections present) if there is none.
    [[nodiscard]] const std::string& get(std::string_view name) const {
        const auto it = sections_.find(name);
        if (it == sections_.end()) {
            std::string present;
            for (const auto& [key, bytes] : sections_) present += (present.empty() ? "'" : ", '") + key + "'";
            throw checkpoint_error("powdem: checkpoint has no section '" + std::string(name) + "' (sections: " +
                                   (present.empty() ? std::string("none") : present) + ")");
        }
        return it->second;
    }

    /// The value put_value() stored; the section must hold exactly sizeof(V) bytes.
    template <class V>
        requires std::is_trivially_copyable_v<V> && std::default_initializable<V>
    [[nodiscard]] V get_value(std::string_view name) const {
        const std::string& bytes = get(name);
        if (bytes.size() != sizeof(V)) {
            throw checkpoint_error("powdem: checkpoint section '" + std::string(name) + "' holds " +
                                   std::to_string(bytes.size()) + " bytes, but " + detail::type_name<V>() +
                                   " has " + std::to_string(sizeof(V)));
        }
        if constexpr (std::is_same_v<V, bool>) require_bool_bytes(name, bytes);  // a byte other than 0 or 1 is no bool
        V v{};
        std::memcpy(static_cast<void*>(&v), bytes.data(), sizeof(V));
        return v;
    }

    /// The values put_values() stored; the section must hold a whole number of them.
    template <class V>
        requires std::is_trivially_copyable_v<V> && std::default_initializable<V>
    [[nodiscard]] std::vector<V> get_values(std::string_view name) const {
        const std::string& bytes = get(name);
        if (bytes.size() % sizeof(V) != 0) {
            throw checkpoint_error("powdem: checkpoint section '" + std::string(name) + "' holds " + std::to_string(bytes.size()) +
                                   " bytes, not a multiple of the " + std::to_string(sizeof(V)) + " of " + detail::type_name<V>());
        }
        std::vector<V> v(bytes.size() / sizeof(V));
        if (!v.empty()) std::memcpy(static_cast<void*>(v.data()), bytes.data(), bytes.size());
        return v;
    }

    /// Reads the section back into s with operator>>; all of it must be consumed.
    template <class S>
    void get_streamed(std::string_view name, S& s) const {
        std::istringstream in(get(name));
        in.imbue(std::locale::classic());
        in >> s;
        const bool read = !in.fail();
        in >> std::ws;
        if (!read || !in.eof()) {
            throw checkpoint_error("powdem: checkpoint section '" + std::string(name) + "' does not read back as " +
                                   detail::type_name<S>() + (read ? " (characters left over)" : ""));
        }
    }

    friend bool operator==(const CheckpointSections&, const CheckpointSections&) = default;  ///< same names, same bytes

private:
    static void require_bool_bytes(std::string_view name, const std::string& bytes) {
        for (const char c : bytes) {
            if (c != 0 && c != 1) {
                throw checkpoint_error("powdem: checkpoint section '" + std::string(name) + "' holds the byte " +
                                       std::to_string(int(static_cast<unsigned char>(c))) + " where a bool (0 or 1) belongs");
            }
        }
    }

    map_type sections_;
};

}  // namespace powdem
