// Output folders as transactions (io/output_folder.hpp): one run at a time (the lock names its
// holder's PID, and a killed holder leaves no stale lock), a folder holding a run refused unless
// resumed or replaced, a refused claim leaving nothing behind, stale temporaries cleaned.

#include <catch2/catch.hpp>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "file_test_support.hpp"
#include "powdem/io/output_folder.hpp"

using namespace powdem;
using powdem::test::contents;
using powdem::test::listing;
using powdem::test::put;
using powdem::test::refusal;
using powdem::test::TempFolder;

namespace {

OutputFolderOptions run_options(FolderClaim claim = FolderClaim::fresh) {
    return {"--out", claim, {"summary.json", "history.csv", "scene.toml", "checkpoint.ckpt"}, {"vtk"}};
}

std::string pid_line(pid_t pid) { return std::to_string(pid) + "\n"; }

}  // namespace

TEST_CASE("A claim creates the folder, locks it with its PID and releases it", "[io][output_folder]") {
    TempFolder dir;
    const auto out = dir.path / "runs" / "a";
    {
        const OutputFolder folder = OutputFolder::claim(out, run_options());
        REQUIRE(folder.path() == out);
        REQUIRE(std::filesystem::is_directory(out));
        REQUIRE_FALSE(folder.held_run());
        REQUIRE(contents(out / ".powdem.lock") == pid_line(::getpid()));
        INFO(listing(out));
        REQUIRE(listing(out) == ".powdem.lock");  // the writability probe left nothing

        folder.write("summary.json", "{}\n");
        REQUIRE(contents(out / "summary.json") == "{}\n");
        REQUIRE_THROWS_AS(folder.write("../escape", "x"), invalid_parameter);
        REQUIRE_THROWS_AS(folder.write((dir.path / "abs").string(), "x"), invalid_parameter);
        folder.remove("summary.json");
        REQUIRE_FALSE(std::filesystem::exists(out / "summary.json"));
        REQUIRE_NOTHROW(folder.remove("summary.json"));  // already gone: nothing to do
    }
    // Released: the lock file is removed with the lock, the folder and its files stay.
    INFO(listing(out));
    REQUIRE(listing(out).empty());
    REQUIRE_NOTHROW(OutputFolder::claim(out, run_options()));
    // "out/" names the same folder.
    const OutputFolder again = OutputFolder::claim(out.string() + "/", run_options());
    REQUIRE(again.path() == out);
}

TEST_CASE("A second claim while the folder is held fails naming the holder's PID", "[io][output_folder]") {
    TempFolder dir;
    const auto out = dir.path / "out";
    const std::string in_use = "--out '" + out.string() + "': in use by another run (PID ";
    {
        OutputFolder first = OutputFolder::claim(out, run_options());
        // flock locks belong to an open file description: a second claim in this process opens
        // its own and is refused like another process's.
        REQUIRE(refusal([&] { OutputFolder::claim(out, run_options()); }) == in_use + std::to_string(::getpid()) + ")");
        // The refused claim left the holder's lock in place.
        REQUIRE(contents(out / ".powdem.lock") == pid_line(::getpid()));
        // Moving the claim moves the lock; the moved-from object releases nothing.
        OutputFolder moved = std::move(first);
        { OutputFolder gone = std::move(moved); first = std::move(gone); }
        REQUIRE_THROWS_AS(OutputFolder::claim(out, run_options()), invalid_parameter);
        REQUIRE(std::filesystem::exists(out / ".powdem.lock"));
    }
    REQUIRE_FALSE(std::filesystem::exists(out / ".powdem.lock"));

    // Another process holds it, then is killed (kill -9): the kernel releases its lock, so the
    // folder can be claimed again at once although its .powdem.lock is still there.
    int ready[2];
    REQUIRE(::pipe(ready) == 0);
    const pid_t child = ::fork();
    if (child == 0) {
        ::close(ready[0]);
        char ok = 'n';
        try {
            const OutputFolder held = OutputFolder::claim(out, run_options());
            ok = 'y';
            (void)!::write(ready[1], &ok, 1);
            for (;;) ::pause();
        } catch (...) {
            (void)!::write(ready[1], &ok, 1);
        }
        ::_exit(1);
    }
    ::close(ready[1]);
    char ok = 0;
    REQUIRE(::read(ready[0], &ok, 1) == 1);
    ::close(ready[0]);
    const std::string refused = refusal([&] { OutputFolder::claim(out, run_options()); });
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    REQUIRE(ok == 'y');
    REQUIRE(refused == in_use + std::to_string(child) + ")");
    REQUIRE(WIFSIGNALED(status));
    REQUIRE(contents(out / ".powdem.lock") == pid_line(child));  // left by the killed holder
    const OutputFolder after = OutputFolder::claim(out, run_options());
    REQUIRE(contents(out / ".powdem.lock") == pid_line(::getpid()));
}

TEST_CASE("A lock file removed by hand while held is not the releaser's to remove", "[io][output_folder]") {
    TempFolder dir;
    const auto out = dir.path / "out";
    std::optional<OutputFolder> first(OutputFolder::claim(out, run_options()));
    std::filesystem::remove(out / ".powdem.lock");
    const OutputFolder second = OutputFolder::claim(out, run_options());  // a new lock file, a new lock
    first.reset();
    // The first holder's release saw the file at that path is not the one it locked: left alone.
    REQUIRE(std::filesystem::exists(out / ".powdem.lock"));
    REQUIRE_THROWS_AS(OutputFolder::claim(out, run_options()), invalid_parameter);
}

TEST_CASE("fresh refuses a folder holding a run, replace removes only its files, resume keeps them",
          "[io][output_folder]") {
    TempFolder dir;
    const auto out = dir.path / "out";
    auto make_run = [&] {
        std::filesystem::create_directories(out / "vtk");
        put(out / "summary.json", "{}");
        put(out / "history.csv", "step\n");
        put(out / "vtk" / "particles_1.vtk", "vtk");
        put(out / "notes.txt", "the user's");
    };
    make_run();
    const std::string before = listing(out);

    const std::string refused = refusal([&] { OutputFolder::claim(out, run_options()); });
    REQUIRE(refused == "--out '" + out.string() +
                           "': holds a run (found summary.json, history.csv): pass --resume to continue it or --force "
                           "to replace it");
    INFO(listing(out));
    REQUIRE(listing(out) == before);  // refused: nothing written, nothing removed

    {
        const OutputFolder resumed = OutputFolder::claim(out, run_options(FolderClaim::resume));
        REQUIRE(resumed.held_run());
        REQUIRE(contents(out / "summary.json") == "{}");
        REQUIRE(contents(out / "vtk" / "particles_1.vtk") == "vtk");
    }
    {
        const OutputFolder replaced = OutputFolder::claim(out, run_options(FolderClaim::replace));
        REQUIRE(replaced.held_run());
        INFO(listing(out));
        REQUIRE(listing(out) == ".powdem.lock notes.txt");  // the run's files and folders only
    }
    // What is left is no run: a fresh claim takes it.
    const OutputFolder fresh = OutputFolder::claim(out, run_options());
    REQUIRE_FALSE(fresh.held_run());
    REQUIRE(contents(out / "notes.txt") == "the user's");
}

TEST_CASE("A claim that cannot use the path names the option and the reason and leaves nothing",
          "[io][output_folder]") {
    TempFolder dir;
    put(dir.path / "a_file", "x");
    OutputFolderOptions options = run_options();
    options.option = "--output-folder";

    REQUIRE(refusal([&] { OutputFolder::claim(dir.path / "a_file", options); }) ==
            "--output-folder '" + (dir.path / "a_file").string() + "': is not a folder");
    const auto under_file = dir.path / "a_file" / "sub";
    const std::string not_dir = refusal([&] { OutputFolder::claim(under_file, options); });
    INFO(not_dir);
    REQUIRE(not_dir.rfind("--output-folder '" + under_file.string() + "': cannot create the folder (", 0) == 0);
    REQUIRE(not_dir.find("Not a directory") != std::string::npos);

    // The folder is created, then the lock cannot be opened (no descriptor left): the folders
    // claim() created are removed again.
    const auto nested = dir.path / "new" / "deeper";
    std::string no_descriptor;
    bool limited = false;
    {
        // No Catch assertion while no descriptor is free: UBSan's vptr check in Catch's
        // expression objects needs one and reports a false "invalid vptr" without it.
        powdem::test::NoFreeDescriptor limit;
        limited = limit.ok();
        if (limited) no_descriptor = refusal([&] { OutputFolder::claim(nested, options); });
    }
    REQUIRE(limited);
    INFO(no_descriptor);
    REQUIRE(no_descriptor == "--output-folder '" + nested.string() + "': cannot write in the folder (Too many open files)");
    INFO(listing(dir.path));
    REQUIRE(listing(dir.path) == "a_file");

    // A folder the run may not write: refused before anything is written; a new folder in it
    // cannot be created.
    const auto locked = dir.path / "locked";
    std::filesystem::create_directory(locked);
    const auto result = powdem::test::without_write_permission(locked, [&]() -> std::string {
        const std::string existing = refusal([&] { OutputFolder::claim(locked, options); });
        if (existing != "--output-folder '" + locked.string() + "': cannot write in the folder (Permission denied)") {
            return "existing folder: " + existing;
        }
        const std::string inside = refusal([&] { OutputFolder::claim(locked / "run", options); });
        if (inside != "--output-folder '" + (locked / "run").string() + "': cannot create the folder (Permission denied)") {
            return "new folder: " + inside;
        }
        return "";
    });
    if (!result) {
        WARN("skipped the unwritable folder: running as root and cannot drop to an unprivileged user");
    } else {
        INFO(*result);
        REQUIRE(result->empty());
        REQUIRE(listing(locked).empty());
    }
}

TEST_CASE("A claim removes the temporaries a killed run left", "[io][output_folder]") {
    TempFolder dir;
    const auto out = dir.path / "out";
    std::filesystem::create_directories(out / "vtk");
    const std::string dead = std::to_string(powdem::test::dead_pid());
    const auto stale = out / (".summary.json.partial-" + dead + "-0123456789abcdef");
    const auto stale_vtk = out / "vtk" / (".particles_1.vtk.partial-" + dead + "-0123456789abcdef");
    const auto live = out / (".history.csv.partial-" + std::to_string(::getpid()) + "-0123456789abcdef");
    put(stale, "half");
    put(stale_vtk, "half");
    put(live, "being written");
    put(out / "checkpoint.ckpt", "ckpt");
    const OutputFolder folder = OutputFolder::claim(out, run_options(FolderClaim::resume));
    REQUIRE(folder.held_run());
    std::vector<std::filesystem::path> removed = folder.removed_partials();
    std::sort(removed.begin(), removed.end());
    std::vector<std::filesystem::path> expected{stale, stale_vtk};
    std::sort(expected.begin(), expected.end());
    REQUIRE(removed == expected);
    REQUIRE_FALSE(std::filesystem::exists(stale));
    REQUIRE_FALSE(std::filesystem::exists(stale_vtk));
    REQUIRE(contents(live) == "being written");
    REQUIRE(contents(out / "checkpoint.ckpt") == "ckpt");
}

// The race the lock file's removal invites: a claimer opens the file, its holder removes it and
// releases, the claimer's flock then succeeds on a file no longer at that path while a third
// creates a new one. Four processes claiming and releasing in a loop never hold the folder
// together: each holder creates a marker with O_EXCL, which fails if another holds it too.
// Without the inode check after flock this failed in 8 of 12 runs (about 1 s each, 2 cores);
// with it, in none of 20.
TEST_CASE("Processes claiming one folder in a loop never hold it together", "[io][output_folder]") {
    TempFolder dir;
    const auto out = dir.path / "out";
    std::filesystem::create_directories(out);
    const auto marker = out / "holder";
    constexpr int processes = 4, rounds = 4000;
    int counts[2];
    REQUIRE(::pipe(counts) == 0);
    std::vector<pid_t> children;
    for (int k = 0; k < processes; ++k) {
        const pid_t child = ::fork();
        if (child == 0) {
            ::close(counts[0]);
            int together = 0, held = 0;
            for (int i = 0; i < rounds; ++i) {
                try {
                    const OutputFolder folder = OutputFolder::claim(out, run_options(FolderClaim::resume));
                    ++held;
                    const int fd = ::open(marker.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
                    if (fd < 0) {
                        ++together;
                    } else {
                        ::close(fd);
                        ::unlink(marker.c_str());
                    }
                } catch (const invalid_parameter&) {  // in use: try again
                }
            }
            const int report[2] = {held, together};
            (void)!::write(counts[1], report, sizeof report);
            ::_exit(0);
        }
        children.push_back(child);
    }
    ::close(counts[1]);
    int held = 0, together = 0, reports = 0;
    for (int report[2]; ::read(counts[0], report, sizeof report) == static_cast<ssize_t>(sizeof report); ++reports) {
        held += report[0];
        together += report[1];
    }
    ::close(counts[0]);
    for (const pid_t child : children) ::waitpid(child, nullptr, 0);
    INFO(reports << " processes reported: " << held << " claims held, " << together << " of them shared with another holder");
    REQUIRE(reports == processes);
    REQUIRE(held > 0);
    REQUIRE(together == 0);
}
