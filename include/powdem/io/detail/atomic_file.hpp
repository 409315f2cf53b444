#pragma once
// Replace a file's content atomically: write a temporary file in the same directory, flush it to
// the disk, then rename it over the target. A reader (or a restart after a crash at any moment)
// sees either the complete old file or the complete new one, never a mixture or a stub.
//
// POSIX: the temporary is fsync'ed before rename(2) (otherwise, after a power loss, some file
// systems can show the renamed file with no data in it), and the directory after it, so that
// the rename itself is durable. Elsewhere only the standard library is available: the rename is
// still atomic for the process, but durability across a power loss is up to the OS.

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <string_view>
#include <system_error>

#include "powdem/io/detail/checkpoint_bytes.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <unistd.h>
#define POWDEM_ATOMIC_FILE_POSIX 1
#else
#include <fstream>
#endif

namespace powdem::detail {

// ".name.partial-<random>" beside the target: same file system (rename must not cross one), and
// hidden, so that globbing "*.ckpt" never picks up a half-written file.
inline std::filesystem::path temporary_beside(const std::filesystem::path& target) {
    std::random_device device;
    const std::uint64_t tag = (static_cast<std::uint64_t>(device()) << 32) ^ device();
    std::filesystem::path tmp = target;
    tmp.replace_filename("." + target.filename().string() + ".partial-" + hex(tag).substr(2));
    return tmp;
}

[[noreturn]] inline void throw_file_error(std::string_view function, std::string_view what,
                                          const std::filesystem::path& path, int error) {
    throw std::filesystem::filesystem_error("powdem: " + std::string(function) + ": " + std::string(what), path,
                                            std::error_code(error != 0 ? error : EIO, std::generic_category()));
}

inline void write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                                  std::string_view function) {
    if (path.filename().empty()) throw_file_error(function, "the path names no file", path, EINVAL);
#if defined(POWDEM_ATOMIC_FILE_POSIX)
    std::filesystem::path tmp;
    int fd = -1;
    for (int attempt = 0; attempt < 8 && fd < 0; ++attempt) {  // O_EXCL: never share a temporary
        tmp = temporary_beside(path);
        fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) throw_file_error(function, "cannot create the temporary file", tmp, errno);
    auto abandon = [&](std::string_view what) {
        const int error = errno;
        if (fd >= 0) ::close(fd);
        ::unlink(tmp.c_str());
        throw_file_error(function, what, tmp, error);
    };
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ::ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            abandon("cannot write the temporary file (the previous checkpoint is untouched)");
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) abandon("cannot flush the temporary file to disk (the previous checkpoint is untouched)");
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) abandon("cannot close the temporary file (the previous checkpoint is untouched)");
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        abandon("cannot rename the temporary file over the checkpoint (the previous checkpoint is untouched)");
    }
    // Best effort: the new file is already in place; a directory that cannot be synced (some
    // network file systems refuse) only weakens durability across a power loss.
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)::fsync(dfd);
        ::close(dfd);
    }
#else
    const std::filesystem::path tmp = temporary_beside(path);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw_file_error(function, "cannot create the temporary file", tmp, errno);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.flush();
        if (!out) {
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw_file_error(function, "cannot write the temporary file (the previous checkpoint is untouched)", tmp, errno);
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);  // replaces an existing file
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw_file_error(function, "cannot rename the temporary file over the checkpoint (the previous checkpoint is untouched)",
                         path, ec.value());
    }
#endif
}

}  // namespace powdem::detail

#undef POWDEM_ATOMIC_FILE_POSIX
