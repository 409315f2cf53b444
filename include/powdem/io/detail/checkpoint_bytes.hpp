#pragma once
// Byte-level pieces of the checkpoint format (io/checkpoint.hpp): the FNV-1a checksum, a writer
// that appends fixed-width values to a buffer, a bounds-checked reader, and type names as the
// compiler spells them.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#if !(defined(__GNUC__) || defined(__clang__))
#include <typeinfo>
#endif

#include "powdem/core/error.hpp"

// Outside namespace powdem on purpose: GCC shortens the names of types in the namespaces that
// enclose the function (it would print "detail::X" or "X" for powdem::detail::X).
namespace powdem_checkpoint_type_name {
template <class X>
const char* pretty_function_of() noexcept {
#if defined(__GNUC__) || defined(__clang__)
    return __PRETTY_FUNCTION__;
#else
    return typeid(X).name();
#endif
}
}  // namespace powdem_checkpoint_type_name

namespace powdem {

// A checkpoint that cannot be loaded: not a checkpoint, another format version, precision or
// model, truncated, corrupt, or inconsistent. The message says which and gives the numbers.
class checkpoint_error : public invalid_parameter {
public:
    using invalid_parameter::invalid_parameter;
};

namespace detail {

// FNV-1a, 64 bit (Fowler, Noll, Vo). Not cryptographic: it catches damage, not forgery. Every
// byte changes the hash, so a single flipped byte is always detected.
inline constexpr std::uint64_t fnv1a_offset = 14695981039346656037ULL;
inline constexpr std::uint64_t fnv1a_prime = 1099511628211ULL;

inline std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = fnv1a_offset) noexcept {
    for (const char c : bytes) {
        hash ^= static_cast<unsigned char>(c);
        hash *= fnv1a_prime;
    }
    return hash;
}

// Appends values in the machine's own representation (the format records the byte order and
// refuses the other one rather than converting: checkpoints restart runs on the same cluster).
class ByteWriter {
public:
    template <class V>
    void value(const V& v) {
        static_assert(std::is_trivially_copyable_v<V>);
        bytes(&v, sizeof(V));
    }
    void bytes(const void* data, std::size_t n) { buffer_.append(static_cast<const char*>(data), n); }
    // u64 length, then the characters.
    void string(std::string_view s) {
        value(static_cast<std::uint64_t>(s.size()));
        buffer_.append(s);
    }
    template <class V>
    void array(const V* data, std::size_t n) {
        static_assert(std::is_trivially_copyable_v<V>);
        bytes(data, n * sizeof(V));
    }
    std::string& buffer() noexcept { return buffer_; }

private:
    std::string buffer_;
};

// Reads from a buffer whose checksum has already been verified; every read is still bounds
// checked, so counts that do not fit the bytes are reported, never followed off the end.
class ByteReader {
public:
    ByteReader(std::string_view bytes, std::string_view context) : bytes_(bytes), context_(context) {}

    [[nodiscard]] std::size_t position() const noexcept { return pos_; }
    [[nodiscard]] std::size_t remaining() const noexcept { return bytes_.size() - pos_; }

    template <class V>
    V value(std::string_view what) {
        static_assert(std::is_trivially_copyable_v<V>);
        V v;
        std::memcpy(&v, take(sizeof(V), what), sizeof(V));
        return v;
    }
    std::string string(std::string_view what) {
        const std::uint64_t n = value<std::uint64_t>(what);
        if (n > remaining()) too_short(what, n);
        return std::string(take(static_cast<std::size_t>(n), what), static_cast<std::size_t>(n));
    }
    // Copies n elements into out[0..n) (already sized by the caller through count()).
    template <class V>
    void array(V* out, std::size_t n, std::string_view what) {
        static_assert(std::is_trivially_copyable_v<V>);
        if (n == 0) return;
        std::memcpy(static_cast<void*>(out), take(n * sizeof(V), what), n * sizeof(V));
    }
    // A count of elements of element_bytes each that must still fit in the buffer: an absurd
    // count is refused before anything is allocated for it.
    std::size_t count(std::string_view what, std::size_t element_bytes, std::uint64_t limit) {
        const std::uint64_t n = value<std::uint64_t>(what);
        if (n > limit) {
            fail(std::string(what) + " = " + std::to_string(n) + " is absurd (at most " + std::to_string(limit) + ")");
        }
        if (element_bytes > 0 && n > remaining() / element_bytes) {
            fail(std::string(what) + " = " + std::to_string(n) + " is absurd: it needs at least " +
                 std::to_string(n) + " x " + std::to_string(element_bytes) + " bytes, only " +
                 std::to_string(remaining()) + " are left before the trailer");
        }
        return static_cast<std::size_t>(n);
    }

    [[noreturn]] void fail(const std::string& why) const {
        throw checkpoint_error("powdem: " + std::string(context_) + ": inconsistent checkpoint: " + why);
    }

private:
    const char* take(std::size_t n, std::string_view what) {
        if (n > remaining()) too_short(what, n);
        const char* p = bytes_.data() + pos_;
        pos_ += n;
        return p;
    }
    [[noreturn]] void too_short(std::string_view what, std::uint64_t n) const {
        fail(std::string(what) + " needs " + std::to_string(n) + " bytes, only " + std::to_string(remaining()) +
             " are left before the trailer");
    }

    std::string_view bytes_;
    std::string_view context_;
    std::size_t pos_ = 0;
};


// The type's name as the compiler spells it, spaces removed (GCC writes "> >", Clang ">>").
// Compilers differ in more than spaces (Clang spells out defaulted template arguments), so a
// checkpoint moves between builds of one compiler; another is refused as a model mismatch.
// GCC: "const char* ...pretty_function_of() [with X = NAME]"; Clang: "... [X = NAME]".
template <class X>
std::string type_name() {
    const std::string_view f = powdem_checkpoint_type_name::pretty_function_of<X>();
    std::string_view name = f;
#if defined(__GNUC__) || defined(__clang__)
    const std::size_t start = f.find("X = ");
    const std::size_t end = f.rfind(']');
    if (start != std::string_view::npos && end != std::string_view::npos && end > start) {
        name = f.substr(start + 4, end - start - 4);
    }
#endif
    std::string out;
    out.reserve(name.size());
    for (const char c : name) {
        if (c != ' ') out.push_back(c);
    }
    return out;
}

inline std::string hex(std::uint64_t v) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string s = "0x0000000000000000";
    for (int k = 0; k < 16; ++k) s[static_cast<std::size_t>(17 - k)] = digits[(v >> (4 * k)) & 0xF];
    return s;
}

}  // namespace detail
}  // namespace powdem
