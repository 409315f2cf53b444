#pragma once
// Internals of powdem/io/atomic_file.hpp: the temporary's name, the POSIX write-fsync-rename
// sequence, the probe that proves a file can be created in a folder, and the recognition of a
// dead writer's temporaries.
//
// POSIX: the temporary is fsync'ed before rename(2) (otherwise, after a power loss, some file
// systems can show the renamed file with no data in it), and the directory after it, so that
// the rename itself is durable. Elsewhere only the standard library is available: the rename is
// still atomic for the process, but durability across a power loss is up to the OS, and a
// temporary's writer cannot be asked whether it is alive.

#include <cerrno>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <system_error>

#include "powdem/io/detail/checkpoint_bytes.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>
#define POWDEM_ATOMIC_FILE_POSIX 1
#else
#include <fstream>
#endif

namespace powdem::detail {

inline constexpr std::string_view partial_marker = ".partial-";

inline long current_process_id() {
#if defined(POWDEM_ATOMIC_FILE_POSIX)
    return static_cast<long>(::getpid());
#else
    return 0;
#endif
}

// ".name.partial-<pid>-<16 hex digits>" beside the target: same file system (rename must not
// cross one), hidden (globbing "*.ckpt" never picks up a half-written file), and the writer's PID
// tells a live writer's temporary from a dead one's (remove_stale_partials).
inline std::filesystem::path temporary_beside(const std::filesystem::path& target) {
    std::random_device device;
    const std::uint64_t tag = (static_cast<std::uint64_t>(device()) << 32) ^ device();
    std::filesystem::path tmp = target;
    tmp.replace_filename("." + target.filename().string() + std::string(partial_marker) +
                         std::to_string(current_process_id()) + "-" + hex(tag).substr(2));
    return tmp;
}

// What a file name says about the temporary it may be.
struct PartialName {
    bool has_pid = false;  // false: the format before PIDs (".name.partial-<16 hex>"), always stale
    long pid = 0;
};

inline bool all_hex(std::string_view s) {
    return s.find_first_not_of("0123456789abcdef") == std::string_view::npos;
}

// Recognises ".<name>.partial-<pid>-<16 hex>" and ".<name>.partial-<16 hex>"; nothing else.
inline std::optional<PartialName> parse_partial_name(std::string_view file) {
    const std::size_t at = file.rfind(partial_marker);
    if (file.size() < 2 || file.front() != '.' || at == std::string_view::npos || at < 2) return std::nullopt;
    const std::string_view rest = file.substr(at + partial_marker.size());
    if (rest.size() == 16 && all_hex(rest)) return PartialName{};
    const std::size_t dash = rest.find('-');
    if (dash == std::string_view::npos || dash == 0 || dash > 10) return std::nullopt;
    const std::string_view pid = rest.substr(0, dash), tag = rest.substr(dash + 1);
    if (tag.size() != 16 || !all_hex(tag) || pid.find_first_not_of("0123456789") != std::string_view::npos) {
        return std::nullopt;
    }
    PartialName name{true, 0};
    std::from_chars(pid.data(), pid.data() + pid.size(), name.pid);  // <= 10 digits: fits a long
    return name;
}

// True unless the system says no process has this PID (a PID it cannot signal, EPERM, is alive).
// PID 0 and absurd values name no writer. A PID reused since its writer died keeps its temporary:
// the cost is a leftover file, never a removed one that a live writer owns.
inline bool writer_is_alive(long pid) {
#if defined(POWDEM_ATOMIC_FILE_POSIX)
    if (pid <= 0 || pid > 0x7fffffffL) return false;
    return !(::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH);
#else
    return pid != 0;  // no way to ask: keep every temporary that has a writer's PID
#endif
}

[[noreturn]] inline void throw_file_error(std::string_view function, std::string_view what,
                                          const std::filesystem::path& path, int error) {
    throw std::filesystem::filesystem_error("powdem: " + std::string(function) + ": " + std::string(what), path,
                                            std::error_code(error != 0 ? error : EIO, std::generic_category()));
}

// "powdem: cannot write '<file>': <reason>" whatever step failed: the user needs the file and the
// reason (disk full, file too large, permission), not which system call met it.
[[noreturn]] inline void throw_write_error(const std::filesystem::path& file, int error) {
    throw std::filesystem::filesystem_error("powdem: cannot write '" + file.string() + "'", file,
                                            std::error_code(error != 0 ? error : EIO, std::generic_category()));
}

inline std::filesystem::path folder_of(const std::filesystem::path& file) {
    return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}

// Creates and removes a temporary in folder (named as the one for `file` would be); returns 0 or
// the errno that refused it.
inline int probe_file_creation(const std::filesystem::path& file) {
    const std::filesystem::path tmp = temporary_beside(file);
#if defined(POWDEM_ATOMIC_FILE_POSIX)
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) return errno != 0 ? errno : EIO;
    ::close(fd);
    ::unlink(tmp.c_str());
    return 0;
#else
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) return errno != 0 ? errno : EACCES;
    }
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return 0;
#endif
}

inline void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
    if (path.filename().empty()) throw_write_error(path, EISDIR);
#if defined(POWDEM_ATOMIC_FILE_POSIX)
    std::filesystem::path tmp;
    int fd = -1;
    for (int attempt = 0; attempt < 8 && fd < 0; ++attempt) {  // O_EXCL: never share a temporary
        tmp = temporary_beside(path);
        fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) throw_write_error(path, errno);
    auto abandon = [&](int error) {
        if (fd >= 0) ::close(fd);
        ::unlink(tmp.c_str());
        throw_write_error(path, error);
    };
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ::ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            abandon(errno);
        }
        if (n == 0) abandon(EIO);  // not expected from a regular file; never loop forever
        p += n;
        left -= static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) abandon(errno);
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) abandon(errno);
    if (::rename(tmp.c_str(), path.c_str()) != 0) abandon(errno);
    // Best effort: the new file is already in place; a directory that cannot be synced (some
    // network file systems refuse) only weakens durability across a power loss.
    const int dfd = ::open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)::fsync(dfd);
        ::close(dfd);
    }
#else
    const std::filesystem::path tmp = temporary_beside(path);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw_write_error(path, errno);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.flush();
        if (!out) {
            const int error = errno;
            out.close();
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw_write_error(path, error);
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);  // replaces an existing file
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw_write_error(path, ec.value());
    }
#endif
}

}  // namespace powdem::detail

#undef POWDEM_ATOMIC_FILE_POSIX
