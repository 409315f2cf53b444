// Atomic file replacement (io/atomic_file.hpp) under real failures: a file size limit (EFBIG),
// a folder the writer may not write (EACCES), a rename onto a folder. Whatever fails, the previous
// file is whole and no temporary is left; the message names the file and the reason. Also the
// pre-compute writability check, the clean-up of a dead writer's temporaries, and the history
// and VTK writers going through the atomic writer.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "file_test_support.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/io/atomic_file.hpp"
#include "powdem/io/history_csv.hpp"
#include "powdem/io/vtk_snapshot.hpp"

using namespace powdem;
using powdem::test::contents;
using powdem::test::listing;
using powdem::test::put;
using powdem::test::refusal;
using powdem::test::TempFolder;

namespace {

// The error a call throws; code 0 if it throws another exception (its what() kept) or none.
template <class F>
std::filesystem::filesystem_error error_of(F&& f) {
    try {
        f();
    } catch (const std::filesystem::filesystem_error& e) {
        return e;
    } catch (const std::exception& e) {
        return std::filesystem::filesystem_error(e.what(), std::error_code());
    }
    return std::filesystem::filesystem_error("no exception", std::error_code());
}

// A stand-in for a Simulation with what write_vtk_snapshot reads: particles, no contacts.
struct ParticlesOnly {
    Particles<double> p;
    std::uint64_t steps = 42;
    const Particles<double>& particles() const { return p; }
    Matrix3<double> l = Matrix3<double>::Zero();
    std::uint64_t step_count() const { return steps; }
    const Matrix3<double>& velocity_gradient() const { return l; }
    template <class F>
    void for_each_contact(F&&) const {}
};

ParticlesOnly three_particles() {
    ParticlesOnly sim;
    sim.p.add(Vector3<double>(0.1, 0.2, 0.3), 1e-5, 2e-12, 0);
    sim.p.add(Vector3<double>(1.0 / 3.0, 2.0 / 3.0, 1e-7), 2e-5, 3e-12, 1);
    sim.p.add(Vector3<double>(-1.5, 0.0, 7.25), 3e-5, 4e-12, 0);
    return sim;
}

}  // namespace

TEST_CASE("write_file_atomically replaces a file whole and leaves nothing beside it", "[io][atomic_file]") {
    TempFolder dir;
    const auto file = dir.path / "summary.json";
    write_file_atomically(file, "old");
    write_file_atomically(file, "new content");
    REQUIRE(contents(file) == "new content");
    INFO(listing(dir.path));
    REQUIRE(listing(dir.path) == "summary.json");

    // Through a writer: the bytes are those the same writer puts in a std::ofstream (locale,
    // precision and all), so a writer moved onto it changes no output.
    auto writer = [](std::ostream& out) {
        out.precision(9);
        out << "x " << 1.0 / 3.0 << ' ' << 1e-300 << ' ' << 42 << '\n';
    };
    write_file_atomically_with(file, writer);
    const auto reference = dir.path / "reference";
    {
        std::ofstream out(reference);
        writer(out);
    }
    REQUIRE(contents(file) == contents(reference));
    REQUIRE_FALSE(contents(file).empty());

    // A writer that throws writes nothing.
    REQUIRE_THROWS_AS(write_file_atomically_with(file, [](std::ostream&) { throw std::runtime_error("stop"); }),
                      std::runtime_error);
    REQUIRE(contents(file) == contents(reference));
}

TEST_CASE("A write past the file size limit leaves the previous file and no temporary", "[io][atomic_file]") {
    TempFolder dir;
    const auto file = dir.path / "summary.json";
    const std::string old(100, 'o');
    put(file, old);
    const std::string big(64 * 1024, 'n');  // 16 times the limit below: the first write(2) is cut short

    std::filesystem::filesystem_error error("none", std::error_code());
    {
        powdem::test::FileSizeLimit limit(4096);
        REQUIRE(limit.ok());
        error = error_of([&] { write_file_atomically(file, big); });
    }
    const std::string what = error.what();
    INFO(what);
    REQUIRE(error.code() == std::errc::file_too_large);
    REQUIRE(what.find("powdem: cannot write '" + file.string() + "': File too large") != std::string::npos);
    REQUIRE(what.find("checkpoint") == std::string::npos);
    REQUIRE(error.path1() == file);
    REQUIRE(contents(file) == old);
    INFO(listing(dir.path));
    REQUIRE(listing(dir.path) == "summary.json");

    // history.csv: a limit hit mid-file leaves the old history whole (today: a truncated one).
    const auto history = dir.path / "history.csv";
    put(history, "old history\n");
    std::vector<Observation> rows(200);  // ~200 lines of ~250 bytes: far past 4096
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].step = i;
    const std::vector<std::string> names{"compaction"};
    {
        powdem::test::FileSizeLimit limit(4096);
        REQUIRE(limit.ok());
        error = error_of([&] { write_history_csv(history, rows, names); });
    }
    INFO(error.what());
    REQUIRE(contents(history) == "old history\n");
    REQUIRE(error.code() == std::errc::file_too_large);
    INFO(listing(dir.path));
    REQUIRE(listing(dir.path) == "history.csv summary.json");
    // Without the limit the same call writes every row.
    write_history_csv(history, rows, names);
    const std::string csv = contents(history);
    REQUIRE(std::count(csv.begin(), csv.end(), '\n') == static_cast<long>(rows.size()) + 1);
}

TEST_CASE("A write into a folder the writer may not write fails naming the reason", "[io][atomic_file]") {
    TempFolder dir;
    const auto file = dir.path / "summary.json";
    put(file, "old");
    const auto result = powdem::test::without_write_permission(dir.path, [&]() -> std::string {
        const auto error = error_of([&] { write_file_atomically(file, "new"); });
        const std::string what = error.what();
        if (error.code() != std::errc::permission_denied) return "write: expected EACCES, got: " + what;
        if (what.find("cannot write '" + file.string() + "': Permission denied") == std::string::npos) {
            return "write: message " + what;
        }
        const std::string refused = refusal([&] { require_writable_destination(file, "--save-compacted"); });
        if (refused != "--save-compacted '" + file.string() + "': cannot create a file there (Permission denied)") {
            return "require_writable_destination: " + refused;
        }
        return "";
    });
    if (!result) {
        WARN("skipped: running as root and cannot drop to an unprivileged user, so no folder is unwritable");
        return;
    }
    INFO(*result);
    REQUIRE(result->empty());
    REQUIRE(contents(file) == "old");
    INFO(listing(dir.path));
    REQUIRE(listing(dir.path) == "summary.json");
}

TEST_CASE("A rename that fails removes the temporary", "[io][atomic_file]") {
    TempFolder dir;
    const auto target = dir.path / "out";
    std::filesystem::create_directory(target);  // rename(2) of a file onto a non-empty folder fails
    put(target / "inside", "kept");
    const auto error = error_of([&] { write_file_atomically(target, "bytes"); });
    INFO(error.what());
    REQUIRE(error.code().value() != 0);
    REQUIRE(std::string(error.what()).find("cannot write '" + target.string() + "'") != std::string::npos);
    INFO(listing(dir.path));
    REQUIRE(listing(dir.path) == "out");
    REQUIRE(contents(target / "inside") == "kept");
    // A missing folder: nothing to create the temporary in.
    REQUIRE(error_of([&] { write_file_atomically(dir.path / "missing" / "a.txt", "x"); }).code() ==
            std::errc::no_such_file_or_directory);
}

TEST_CASE("require_writable_destination proves a file can be created, before any compute", "[io][atomic_file]") {
    TempFolder dir;
    // Fine: a new file in an existing folder, an existing file; the probe leaves nothing.
    REQUIRE_NOTHROW(require_writable_destination(dir.path / "x.ckpt", "--save-compacted"));
    put(dir.path / "old.ckpt", "old");
    REQUIRE_NOTHROW(require_writable_destination(dir.path / "old.ckpt", "--save-compacted"));
    REQUIRE(contents(dir.path / "old.ckpt") == "old");
    INFO(listing(dir.path));
    REQUIRE(listing(dir.path) == "old.ckpt");

    const auto missing = dir.path / "no such folder" / "x.ckpt";
    REQUIRE(refusal([&] { require_writable_destination(missing, "--save-compacted"); }) ==
            "--save-compacted '" + missing.string() + "': cannot create a file there (No such file or directory)");
    const auto under_file = dir.path / "old.ckpt" / "x.ckpt";
    REQUIRE(refusal([&] { require_writable_destination(under_file, "--save-compacted"); }) ==
            "--save-compacted '" + under_file.string() + "': cannot create a file there (Not a directory)");
    REQUIRE(refusal([&] { require_writable_destination(dir.path, "--save-compacted"); }) ==
            "--save-compacted '" + dir.path.string() + "': is a folder, not a file");
    REQUIRE(refusal([&] { require_writable_destination("", "--save-compacted"); }) ==
            "--save-compacted '': names no file");
    REQUIRE(listing(dir.path) == "old.ckpt");
}

TEST_CASE("remove_stale_partials removes a dead writer's temporaries and keeps a live one's", "[io][atomic_file]") {
    TempFolder dir;
    const std::string dead = std::to_string(powdem::test::dead_pid());
    const std::string alive = std::to_string(::getpid());
    const std::string tag = "0123456789abcdef";
    const std::vector<std::string> stale{".summary.json.partial-" + dead + "-" + tag,
                                         ".state.ckpt.partial-" + tag};  // before PIDs: always stale
    const std::vector<std::string> kept{".history.csv.partial-" + alive + "-" + tag,  // a live writer's
                                        "summary.json.partial-" + dead + "-" + tag,   // not hidden: not ours
                                        ".x.partial-" + dead + "-xyz",                // not our tag
                                        ".partial-" + dead + "-" + tag,               // names no file
                                        "summary.json"};
    for (const auto& n : stale) put(dir.path / n, "half");
    for (const auto& n : kept) put(dir.path / n, "keep");
    std::filesystem::create_directory(dir.path / (".vtk.partial-" + dead + "-" + tag));  // not a file: kept

    const std::vector<std::filesystem::path> removed = remove_stale_partials(dir.path);
    std::vector<std::filesystem::path> expected{dir.path / stale[1], dir.path / stale[0]};  // sorted
    std::sort(expected.begin(), expected.end());
    INFO(listing(dir.path));
    REQUIRE(removed == expected);
    for (const auto& n : stale) REQUIRE_FALSE(std::filesystem::exists(dir.path / n));
    for (const auto& n : kept) REQUIRE(contents(dir.path / n) == "keep");
    REQUIRE(std::filesystem::is_directory(dir.path / (".vtk.partial-" + dead + "-" + tag)));
    REQUIRE(remove_stale_partials(dir.path / "missing").empty());

    // The temporaries write_file_atomically makes carry this process's PID in that format.
    const auto name = detail::temporary_beside(dir.path / "summary.json").filename().string();
    INFO(name);
    const auto parsed = detail::parse_partial_name(name);
    REQUIRE(parsed.has_value());
    REQUIRE(parsed->has_pid);
    REQUIRE(parsed->pid == static_cast<long>(::getpid()));
}

TEST_CASE("A VTK snapshot is written through the atomic writer", "[io][atomic_file][vtk]") {
    TempFolder dir;
    const ParticlesOnly sim = three_particles();
    write_vtk_snapshot(dir.path / "vtk", sim, "test");
    const auto particles = dir.path / "vtk" / "particles_000000000042.vtk";
    const std::string first = contents(particles);
    INFO(first);
    REQUIRE(first.rfind("# vtk DataFile Version 3.0\ntest step 42\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n"
                        "0.1 0.2 0.3\n0.333333333 0.666666667 1e-07\n",
                        0) == 0);
    REQUIRE(contents(dir.path / "vtk" / "contacts_000000000042.vtk").find("POINTS 0 double\nCELLS 0 0\nCELL_TYPES 0\n") !=
            std::string::npos);
    // Past the file size limit, the previous snapshot stays whole.
    ParticlesOnly more = sim;
    for (int i = 0; i < 200; ++i) more.p.add(Vector3<double>(i, i, i), 1e-5, 1e-12, 0);
    std::filesystem::filesystem_error error("none", std::error_code());
    {
        powdem::test::FileSizeLimit limit(4096);
        REQUIRE(limit.ok());
        error = error_of([&] { write_vtk_snapshot(dir.path / "vtk", more, "test"); });
    }
    INFO(error.what());
    REQUIRE(contents(particles) == first);  // today's writer: truncated, and no error at all
    REQUIRE(error.code() == std::errc::file_too_large);
    INFO(listing(dir.path / "vtk"));
    REQUIRE(listing(dir.path / "vtk") == "contacts_000000000042.vtk particles_000000000042.vtk");
}
