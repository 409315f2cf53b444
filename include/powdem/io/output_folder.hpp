#pragma once
/// \file
/// A tool's output folder as a transaction: one run at a time (a lock that a killed process
/// cannot leave behind), no run silently replaced by another, every file in it replaced
/// atomically, and a refused claim that leaves nothing behind.
///
///     OutputFolderOptions options{.option = "--out", .claim = FolderClaim::fresh,
///                                 .run_files = {"summary.json", "history.csv", "scene.toml"},
///                                 .run_folders = {"vtk"}};
///     const OutputFolder out = OutputFolder::claim("runs/a", options);   // before any compute
///     ...
///     out.write("summary.json", json);                                     // last
///
/// POSIX only: the lock is flock(2), which the kernel releases when its holder dies.

#if !defined(__unix__) && !defined(__APPLE__)
#error "powdem/io/output_folder.hpp needs POSIX (open, flock)"
#endif

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "powdem/core/error.hpp"
#include "powdem/io/atomic_file.hpp"

namespace powdem {

/// What a tool was told to do with a folder that may hold a run: no flag, --resume or --force.
enum class FolderClaim {
    fresh,    ///< refuse a folder that holds a run
    resume,   ///< continue the run in it (the tool checks its checkpoint matches)
    replace,  ///< remove that run's files, then proceed
};

/// How OutputFolder::claim judges and cleans a folder.
struct OutputFolderOptions {
    std::string option = "--out";          ///< the option the user typed, named in every message
    FolderClaim claim = FolderClaim::fresh;
    std::vector<std::string> run_files;    ///< files whose presence means "a run lives here"
    std::vector<std::string> run_folders;  ///< sub-folders of a run, removed by FolderClaim::replace
};

namespace detail {

// Errors from the kernel as words: "Permission denied", "Read-only file system".
inline std::string os_reason(int error) { return std::generic_category().message(error != 0 ? error : EIO); }

// The PID the holder wrote into the lock file; it writes it right after flock, so an empty file
// is a holder between the two calls: ask again for a moment before saying "unknown".
inline std::string lock_holder(int fd) {
    for (int attempt = 0; attempt < 50; ++attempt) {
        char text[32] = {};
        const ::ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
        std::string pid(text, n > 0 ? static_cast<std::size_t>(n) : 0);
        while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
        if (!pid.empty() && pid.find_first_not_of("0123456789") == std::string::npos) return "PID " + pid;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return "PID unknown";
}

inline bool same_file(int fd, const std::filesystem::path& file) {
    struct ::stat by_fd {}, by_name {};
    return ::fstat(fd, &by_fd) == 0 && ::stat(file.c_str(), &by_name) == 0 && by_fd.st_dev == by_name.st_dev &&
           by_fd.st_ino == by_name.st_ino;
}

// A name inside the folder: relative, not empty, no "..".
inline std::filesystem::path inside(const std::filesystem::path& folder, std::string_view name, std::string_view function) {
    const std::filesystem::path relative(name);
    bool ok = !relative.empty() && relative.is_relative();
    for (const auto& part : relative) ok = ok && part != "..";
    if (!ok) {
        throw invalid_parameter("powdem: OutputFolder::" + std::string(function) + ": '" + std::string(name) +
                                "' is not a name inside the folder");
    }
    return folder / relative;
}

}  // namespace detail

/// Before any compute, proves that OutputFolder::claim could create `folder` or write into it:
/// an existing folder must take a new file, a missing one its nearest existing ancestor (nothing
/// is created). Throws invalid_parameter naming `option`, the folder and the reason.
inline void require_creatable_folder(const std::filesystem::path& folder, std::string_view option) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path existing = folder.empty() ? fs::path(".") : folder;
    while (!fs::exists(existing, ec) && existing.has_parent_path() && existing.parent_path() != existing) {
        existing = existing.parent_path();
    }
    if (!fs::exists(existing, ec)) existing = ".";
    const std::string named = std::string(option) + " '" + folder.string() + "': ";
    if (!fs::is_directory(existing, ec)) throw invalid_parameter(named + "'" + existing.string() + "' is not a folder");
    if (const int error = detail::probe_file_creation(existing / ".powdem.probe"); error != 0) {
        throw invalid_parameter(named + (existing == folder ? std::string("cannot write into it (") : "cannot create it in '" + existing.string() + "' (") +
                                std::generic_category().message(error) + ")");
    }
}

/// An output folder claimed by this process until destruction. Move-only.
///
/// The lock is `<folder>/.powdem.lock`, held with flock(LOCK_EX | LOCK_NB) and holding its
/// holder's PID. The kernel releases it when the holder exits or is killed (kill -9 included),
/// so a stale lock never blocks a later run. The file is removed on release; a claimer that locked
/// a file just removed by its previous holder sees that the locked file is no longer the one at
/// that path (inode compared) and tries again, so two claimers never both hold the folder.
/// A folder left by a killed run keeps its .powdem.lock (unlocked); the next claim reuses it.
class OutputFolder {
public:
    /// Creates the folder if missing, takes its lock, proves a file can be created in it, checks
    /// the claim, removes stale temporaries (remove_stale_partials) in it and in its run_folders.
    ///
    /// Throws invalid_parameter, naming options.option and the folder, if the path is not a
    /// folder or cannot be created or written (with the system's reason: "Permission denied",
    /// "Read-only file system", "Not a directory"); if another process holds it ("in use by
    /// another run (PID 1234)"); if the claim is fresh and a run file is there ("pass --resume to
    /// continue it or --force to replace it"); if a run file cannot be removed for a replace.
    /// Nothing is written before the folder has been proven usable, and a folder that claim()
    /// created is removed again when it throws.
    static OutputFolder claim(const std::filesystem::path& folder, const OutputFolderOptions& options) {
        namespace fs = std::filesystem;
        const std::string named = options.option + " '" + folder.string() + "': ";
        if (folder.empty()) throw invalid_parameter(named + "names no folder");
        // "out/" and "out" are one folder; the parent of "out/" would be "out" itself.
        const fs::path dir = folder.has_filename() || !folder.has_parent_path() ? folder : folder.parent_path();

        std::error_code ec;
        const fs::file_status status = fs::status(dir, ec);
        if (fs::exists(status) && !fs::is_directory(status)) throw invalid_parameter(named + "is not a folder");
        fs::path created_top;  // the outermost folder created here, removed again on failure
        if (!fs::exists(status)) {
            created_top = dir;
            while (created_top.has_parent_path() && created_top.parent_path() != created_top &&
                   !fs::exists(fs::symlink_status(created_top.parent_path(), ec))) {
                created_top = created_top.parent_path();
            }
            fs::create_directories(dir, ec);
            if (ec) {
                remove_created(dir, created_top);
                throw invalid_parameter(named + "cannot create the folder (" + ec.message() + ")");
            }
        }

        OutputFolder held(dir, -1);
        held.options_ = options;
        try {
            held.lock(named);
            if (const int error = detail::probe_file_creation(dir / ".powdem.probe"); error != 0) {
                throw invalid_parameter(named + "cannot write in the folder (" + detail::os_reason(error) + ")");
            }
            held.check_claim(named);
            held.removed_partials_ = remove_stale_partials(dir);
            for (const std::string& sub : options.run_folders) {
                for (auto& p : remove_stale_partials(dir / sub)) held.removed_partials_.push_back(std::move(p));
            }
        } catch (...) {
            held.release();
            if (!created_top.empty()) remove_created(dir, created_top);
            throw;
        }
        return held;
    }

    OutputFolder(OutputFolder&& other) noexcept
        : path_(std::move(other.path_)), lock_fd_(std::exchange(other.lock_fd_, -1)), held_run_(other.held_run_),
          options_(std::move(other.options_)), removed_partials_(std::move(other.removed_partials_)) {}
    OutputFolder& operator=(OutputFolder&& other) noexcept {
        if (this != &other) {
            release();
            path_ = std::move(other.path_);
            lock_fd_ = std::exchange(other.lock_fd_, -1);
            held_run_ = other.held_run_;
            options_ = std::move(other.options_);
            removed_partials_ = std::move(other.removed_partials_);
        }
        return *this;
    }
    OutputFolder(const OutputFolder&) = delete;
    OutputFolder& operator=(const OutputFolder&) = delete;

    /// Releases the lock and removes the lock file.
    ~OutputFolder() { release(); }

    /// The folder (as given to claim(), without a trailing separator).
    const std::filesystem::path& path() const { return path_; }

    /// True if one of the run files was there when the folder was claimed (before a replace
    /// removed it).
    bool held_run() const { return held_run_; }

    /// The stale temporaries that claim() removed.
    const std::vector<std::filesystem::path>& removed_partials() const { return removed_partials_; }

    /// Replaces path()/name atomically with bytes (write_file_atomically; its sub-folder, if
    /// name has one, must exist). Throws std::filesystem::filesystem_error naming the file and
    /// the reason; invalid_parameter if name is absolute, empty or climbs out with "..".
    void write(std::string_view name, std::string_view bytes) const {
        write_file_atomically(detail::inside(path_, name, "write"), bytes);
    }

    /// Removes path()/name if it exists (e.g. the old summary.json before a resumed run rewrites
    /// its history, so that no summary ever sits beside a history it does not describe), and
    /// flushes the folder so that the removal survives a power loss. Throws
    /// std::filesystem::filesystem_error naming the file and the reason.
    void remove(std::string_view name) const {
        const std::filesystem::path file = detail::inside(path_, name, "remove");
        std::error_code ec;
        std::filesystem::remove(file, ec);
        if (ec) throw std::filesystem::filesystem_error("powdem: cannot remove '" + file.string() + "'", file, ec);
        const int dfd = ::open(detail::folder_of(file).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (dfd >= 0) {
            (void)::fsync(dfd);  // best effort, as for write_file_atomically
            ::close(dfd);
        }
    }

private:
    OutputFolder(std::filesystem::path folder, int fd) : path_(std::move(folder)), lock_fd_(fd) {}

    std::filesystem::path lock_file() const { return path_ / ".powdem.lock"; }

    void lock(const std::string& named) {
        const std::filesystem::path file = lock_file();
        for (int attempt = 0; attempt < 100; ++attempt) {
            const int fd = ::open(file.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
            if (fd < 0) throw invalid_parameter(named + "cannot write in the folder (" + detail::os_reason(errno) + ")");
            if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
                const int error = errno;
                const std::string holder = error == EWOULDBLOCK ? detail::lock_holder(fd) : "";
                ::close(fd);
                if (error == EWOULDBLOCK) throw invalid_parameter(named + "in use by another run (" + holder + ")");
                throw invalid_parameter(named + "cannot lock the folder (" + detail::os_reason(error) + ")");
            }
            if (!detail::same_file(fd, file)) {  // its holder removed it between our open and flock
                ::close(fd);
                continue;
            }
            lock_fd_ = fd;
            const std::string pid = std::to_string(detail::current_process_id()) + "\n";
            // Written over the previous holder's PID, then cut to length: a reader never sees an
            // empty file once a PID has been written, and a mixed one fails lock_holder's check.
            if (::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<::ssize_t>(pid.size()) ||
                ::ftruncate(fd, static_cast<::off_t>(pid.size())) != 0) {
                throw invalid_parameter(named + "cannot write in the folder (" + detail::os_reason(errno) + ")");
            }
            return;
        }
        throw invalid_parameter(named + "cannot lock the folder (its lock file keeps being replaced)");
    }

    void check_claim(const std::string& named) {
        namespace fs = std::filesystem;
        std::string found;
        for (const std::string& name : options_.run_files) {
            std::error_code ec;
            if (fs::exists(fs::symlink_status(path_ / name, ec))) found += (found.empty() ? "" : ", ") + name;
        }
        held_run_ = !found.empty();
        if (options_.claim == FolderClaim::fresh && held_run_) {
            throw invalid_parameter(named + "holds a run (found " + found +
                                    "): pass --resume to continue it or --force to replace it");
        }
        if (options_.claim != FolderClaim::replace) return;
        auto remove = [&](const std::string& name, bool folder) {
            std::error_code ec;
            if (folder) {
                fs::remove_all(path_ / name, ec);
            } else {
                fs::remove(path_ / name, ec);
            }
            if (ec) throw invalid_parameter(named + "cannot remove '" + name + "' to replace the run (" + ec.message() + ")");
        };
        for (const std::string& name : options_.run_files) remove(name, false);
        for (const std::string& name : options_.run_folders) remove(name, true);
    }

    void release() noexcept {
        if (lock_fd_ < 0) return;
        const std::filesystem::path file = lock_file();
        // Only our file: someone may have deleted it by hand and another run locked a new one.
        if (detail::same_file(lock_fd_, file)) ::unlink(file.c_str());
        ::close(lock_fd_);
        lock_fd_ = -1;
    }

    // Removes the empty folders from dir up to top, which claim() created; the inner ones may not
    // exist (create_directories can fail half-way), a non-empty one stops it.
    static void remove_created(const std::filesystem::path& dir, const std::filesystem::path& top) {
        std::error_code ec;
        for (std::filesystem::path p = dir; !p.empty(); p = p.parent_path()) {
            std::filesystem::remove(p, ec);
            if (ec || p == top) break;
        }
    }

    std::filesystem::path path_;
    int lock_fd_ = -1;
    bool held_run_ = false;
    OutputFolderOptions options_;
    std::vector<std::filesystem::path> removed_partials_;
};

}  // namespace powdem
