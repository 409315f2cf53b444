#pragma once
/// \file
/// Files replaced atomically: a reader, or a restart after a kill or a power loss at any moment,
/// sees either the complete old file or the complete new one, never a mixture, a stub or a
/// 0-byte file; plus the checks a tool makes before its compute (can this file be written?) and
/// the clean-up of temporaries that a killed writer left behind.

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/io/detail/atomic_file.hpp"

namespace powdem {

/// Replaces the content of `file` with `bytes`: writes them to a temporary beside it
/// (".<name>.partial-<pid>-<random>", same folder so the rename stays on one file system),
/// flushes it to disk, renames it over `file`, then flushes the folder.
///
/// On any failure (disk full, file size limit, permission, `file` is a folder...) the temporary
/// is removed, the previous `file` (if any) is untouched, and std::filesystem::filesystem_error
/// is thrown; its what() names `file` and the reason, e.g.
/// "powdem: cannot write 'out/summary.json': File too large"; path1() is `file`.
/// The folder must exist. A symbolic link at `file` is replaced by the new file, not followed.
inline void write_file_atomically(const std::filesystem::path& file, std::string_view bytes) {
    detail::write_file_atomically(file, bytes);
}

/// Calls write(std::ostream&) on an in-memory stream, then writes what it wrote as
/// write_file_atomically does. The stream has the global locale, as a std::ofstream would, so
/// the bytes are those the same writer puts in a std::ofstream. An exception from `write`
/// propagates and nothing is written.
template <class Writer>
    requires std::is_invocable_v<Writer&, std::ostream&>
void write_file_atomically_with(const std::filesystem::path& file, Writer&& write) {
    std::ostringstream buffer;
    write(static_cast<std::ostream&>(buffer));
    if (!buffer) detail::throw_write_error(file, EIO);  // an in-memory stream fails only if the writer broke it
    write_file_atomically(file, std::move(buffer).str());
}

/// Before any compute, proves that write_file_atomically(file, ...) could create `file`: a
/// temporary is created and removed in its folder. The folder must already exist (nothing is
/// created here: call this after creating the folders the tool creates itself); an existing
/// `file` is fine (it would be replaced), an existing folder at `file` is not.
/// Throws invalid_parameter naming `option` (the option the user typed), the path and the reason,
/// e.g. "--save-compacted '/proc/x.ckpt': cannot create a file there (No such file or directory)".
inline void require_writable_destination(const std::filesystem::path& file, std::string_view option) {
    const std::string named = std::string(option) + " '" + file.string() + "': ";
    if (file.empty() || file.filename().empty() || file.filename() == "." || file.filename() == "..") {
        throw invalid_parameter(named + "names no file");
    }
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) {
        throw invalid_parameter(named + "is a folder, not a file");
    }
    if (const int error = detail::probe_file_creation(file); error != 0) {
        throw invalid_parameter(named + "cannot create a file there (" + std::generic_category().message(error) + ")");
    }
}

/// Removes the temporaries that write_file_atomically left in `folder` (not its sub-folders) when
/// its writer was killed: ".<name>.partial-<pid>-<random>" whose <pid> is no live process, and
/// ".<name>.partial-<random>" (written before temporaries carried a PID: always stale). A
/// temporary of a live process is kept (it may be mid-write), and so is one whose PID has since
/// been reused. Only regular files are removed; a missing folder holds nothing. Returns the
/// removed paths, sorted. Throws std::filesystem::filesystem_error if the folder cannot be listed
/// or a temporary cannot be removed.
inline std::vector<std::filesystem::path> remove_stale_partials(const std::filesystem::path& folder) {
    std::vector<std::filesystem::path> removed;
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) return removed;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
        const std::string name = entry.path().filename().string();
        const auto partial = detail::parse_partial_name(name);
        if (!partial || !entry.is_regular_file(ec) || entry.is_symlink(ec)) continue;
        if (partial->has_pid && detail::writer_is_alive(partial->pid)) continue;
        const bool gone = std::filesystem::remove(entry.path(), ec);
        if (ec) {
            throw std::filesystem::filesystem_error("powdem: cannot remove the stale temporary '" + entry.path().string() + "'",
                                                    entry.path(), ec);
        }
        if (gone) removed.push_back(entry.path());  // not if another cleaner was first
    }
    std::sort(removed.begin(), removed.end());
    return removed;
}

}  // namespace powdem
