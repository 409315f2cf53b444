#pragma once
// Shared by the file tests of tests/io: a scratch folder, file contents, and real failures to
// inject (a file size limit, a folder the writer may not write, a PID that names no process).

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <grp.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "powdem/core/error.hpp"

namespace powdem::test {

/// The lines of a text, without their newlines.
inline std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

struct TempFolder {
    std::filesystem::path path;
    TempFolder() {
        path = std::filesystem::temp_directory_path() /
               ("powdem_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(std::random_device{}()));
        std::filesystem::create_directories(path);
    }
    ~TempFolder() {
        std::error_code ignored;
        std::filesystem::permissions(path, std::filesystem::perms::owner_all, std::filesystem::perm_options::add, ignored);
        std::filesystem::remove_all(path, ignored);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
};

inline std::string contents(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void put(const std::filesystem::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary) << bytes;
}

// Every entry of folder (hidden ones included), sorted, as one line for INFO and comparison.
inline std::string listing(const std::filesystem::path& folder) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(folder)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
    return out;
}

// RLIMIT_FSIZE lowered to `bytes` with SIGXFSZ ignored, so that a write past the limit fails with
// EFBIG instead of killing the process; both restored on destruction.
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        ::getrlimit(RLIMIT_FSIZE, &saved_);
        old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
        rlimit lowered = saved_;
        lowered.rlim_cur = bytes;
        ok_ = ::setrlimit(RLIMIT_FSIZE, &lowered) == 0;
    }
    ~FileSizeLimit() {
        ::setrlimit(RLIMIT_FSIZE, &saved_);
        std::signal(SIGXFSZ, old_handler_);
    }
    bool ok() const { return ok_; }
    FileSizeLimit(const FileSizeLimit&) = delete;
    FileSizeLimit& operator=(const FileSizeLimit&) = delete;

private:
    rlimit saved_{};
    void (*old_handler_)(int) = SIG_DFL;
    bool ok_ = false;
};

// RLIMIT_NOFILE lowered to the lowest free descriptor: the next open(2) fails with EMFILE
// (mkdir, stat and rename need no descriptor). Restored on destruction.
class NoFreeDescriptor {
public:
    NoFreeDescriptor() {
        ::getrlimit(RLIMIT_NOFILE, &saved_);
        const int lowest_free = ::dup(0);
        if (lowest_free >= 0) ::close(lowest_free);
        rlimit lowered = saved_;
        lowered.rlim_cur = static_cast<rlim_t>(lowest_free);
        ok_ = lowest_free >= 0 && ::setrlimit(RLIMIT_NOFILE, &lowered) == 0;
    }
    ~NoFreeDescriptor() { ::setrlimit(RLIMIT_NOFILE, &saved_); }
    bool ok() const { return ok_; }
    NoFreeDescriptor(const NoFreeDescriptor&) = delete;
    NoFreeDescriptor& operator=(const NoFreeDescriptor&) = delete;

private:
    rlimit saved_{};
    bool ok_ = false;
};

// The PID of a child that has exited and been reaped: no process has it (until the system
// reuses it, which takes a full turn of the PID space).
inline pid_t dead_pid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
}

// Runs check where `folder` cannot be written: as an ordinary user, with folder made read-only
// (chmod 0555); as root, for whom permissions do not apply, in a forked child that has dropped to
// the user "nobody" (65534). check returns "" when everything went as expected, else what went
// wrong. Returns nullopt when neither is possible (the test then says so with WARN).
inline std::optional<std::string> without_write_permission(const std::filesystem::path& folder,
                                                           const std::function<std::string()>& check) {
    namespace fs = std::filesystem;
    fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
    auto restore = [&] { fs::permissions(folder, fs::perms::owner_all, fs::perm_options::add); };
    if (::geteuid() != 0) {
        std::string result;
        try {
            result = check();
        } catch (const std::exception& e) {
            result = std::string("unexpected exception: ") + e.what();
        }
        restore();
        return result;
    }
    int channel[2];
    if (::pipe(channel) != 0) {
        restore();
        return std::nullopt;
    }
    const pid_t child = ::fork();
    if (child == 0) {
        ::close(channel[0]);
        std::string result = "\x01";  // could not drop privileges
        if (::setgroups(0, nullptr) == 0 && ::setgid(65534) == 0 && ::setuid(65534) == 0) {
            try {
                result = check();
            } catch (const std::exception& e) {
                result = std::string("unexpected exception: ") + e.what();
            } catch (...) {
                result = "unexpected exception";
            }
        }
        const ssize_t written = ::write(channel[1], result.data(), result.size());
        ::_exit(written == static_cast<ssize_t>(result.size()) ? 0 : 3);
    }
    ::close(channel[1]);
    std::string result;
    char buffer[512];
    for (ssize_t n; (n = ::read(channel[0], buffer, sizeof buffer)) > 0;) result.append(buffer, static_cast<std::size_t>(n));
    ::close(channel[0]);
    int status = 0;
    ::waitpid(child, &status, 0);
    restore();
    if (result == "\x01") return std::nullopt;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "the unprivileged child failed: " + result;
    return result;
}

// The message of the invalid_parameter that f throws ("no invalid_parameter" if it throws none).
template <class F>
std::string refusal(F&& f) {
    try {
        f();
    } catch (const invalid_parameter& e) {
        return e.what();
    }
    return "no invalid_parameter";
}

}  // namespace powdem::test
