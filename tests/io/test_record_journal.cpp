// RecordJournal (issue 13, part 4): records appended once, a checkpoint storing only their mark;
// resume keeps exactly the records the mark covers and refuses a journal that does not match.
// Every check is on the file's bytes or the records' bits.

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "powdem/analysis/observation.hpp"
#include "powdem/io/checkpoint_sections.hpp"
#include "powdem/io/record_journal.hpp"

#include "file_test_support.hpp"

using namespace powdem;
namespace fs = std::filesystem;

namespace {

struct Rec {
    std::uint64_t index = 0;
    double value = 0;
    friend bool operator==(const Rec&, const Rec&) = default;
};
struct SameSizeOtherName {  // 16 bytes as Rec: only the name tells them apart
    std::uint64_t a = 0, b = 0;
};
struct Larger {
    std::uint64_t a = 0, b = 0, c = 0;
};

Rec rec(std::uint64_t i) { return {i, 0.25 * double(i) - 3.0}; }

std::vector<Rec> recs(std::uint64_t first, std::uint64_t count) {
    std::vector<Rec> v;
    for (std::uint64_t i = first; i < first + count; ++i) v.push_back(rec(i));
    return v;
}

// A new journal of `covered` records marked by a sync, then `after` more appended and closed
// without a mark (a run killed between two checkpoints). Returns the mark.
JournalMark journal_with(const fs::path& file, std::uint64_t covered, std::uint64_t after) {
    RecordJournal<Rec> j;
    j.create(file);
    j.append(recs(0, covered));
    const JournalMark mark = j.sync();
    j.append(recs(covered, after));
    return mark;
}

// The mark of these records, computed independently of the journal.
JournalMark mark_of(const std::vector<Rec>& v) {
    return {v.size(), detail::fnv1a(std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(Rec)))};
}

std::uintmax_t header_bytes() {
    test::TempFolder tmp;
    RecordJournal<Rec> j;
    j.create(tmp.path / "h.journal");
    return fs::file_size(tmp.path / "h.journal");
}

std::string checkpoint_refusal(const std::function<void()>& f) {
    try {
        f();
    } catch (const checkpoint_error& e) {
        return e.what();
    }
    return "no checkpoint_error";
}

// Bytes passed to write(2) by this process so far (Linux's /proc/self/io "wchar"); -1 elsewhere.
long long bytes_written_by_process() {
    std::ifstream io("/proc/self/io");
    for (std::string key; io >> key;) {
        long long v = 0;
        io >> v;
        if (key == "wchar:") return v;
    }
    return -1;
}

}  // namespace

TEST_CASE("RecordJournal: records appended, synced and resumed come back bit for bit", "[io][journal]") {
    test::TempFolder tmp;
    const fs::path file = tmp.path / "rows.journal";
    const std::vector<Rec> all = recs(0, 10);
    JournalMark mark;
    {
        RecordJournal<Rec> j;
        j.create(file);
        CHECK(j.is_open());
        CHECK(j.size() == 0);
        CHECK(j.mark() == JournalMark{});
        j.append(all[0]);                                          // one by one
        j.append(std::span<const Rec>(all).subspan(1));             // and as a span
        mark = j.sync();
        CHECK(mark == mark_of(all));                               // count and FNV-1a of the bytes
        CHECK(j.mark() == mark);
    }
    const std::uintmax_t header = header_bytes();
    CHECK(fs::file_size(file) == header + all.size() * sizeof(Rec));
    CHECK(test::contents(file).substr(0, 21) == "powdem record journal");

    // read() checks without changing the file; resume() returns the same records.
    const std::string before = test::contents(file);
    CHECK(RecordJournal<Rec>::read(file, mark) == all);
    CHECK(test::contents(file) == before);
    RecordJournal<Rec> j;
    CHECK_FALSE(j.is_open());
    CHECK(j.resume(file, mark) == all);
    CHECK(j.is_open());
    CHECK(j.mark() == mark);
    CHECK(test::contents(file) == before);  // nothing after the mark: nothing cut

    // The mark goes into a checkpoint as a plain value and comes back equal.
    CheckpointSections c;
    c.put_value("rows_journal", mark);
    CHECK(c.get_value<JournalMark>("rows_journal") == mark);

    // A record type of the library: Observation (216 bytes).
    RecordJournal<Observation> rows;
    rows.create(tmp.path / "obs.journal");
    Observation o;
    o.step = 12345;
    o.stress = {1, 2, 3, 4, 5, 6};
    o.relative_density = 0.8125;
    rows.append(o);
    const JournalMark m = rows.sync();
    const auto back = RecordJournal<Observation>::read(tmp.path / "obs.journal", m);
    REQUIRE(back.size() == 1);
    CHECK(std::memcmp(&back[0], &o, sizeof o) == 0);
}

TEST_CASE("RecordJournal: create replaces an old journal", "[io][journal]") {
    test::TempFolder tmp;
    const fs::path file = tmp.path / "rows.journal";
    RecordJournal<Rec> j;
    j.create(file);
    j.append(recs(0, 5));
    const JournalMark old = j.sync();
    j.create(file);
    CHECK(fs::file_size(file) == header_bytes());
    CHECK(j.mark() == JournalMark{});
    CHECK(checkpoint_refusal([&] { (void)RecordJournal<Rec>::read(file, old); }).find("holds 0 records, the checkpoint needs 5") !=
          std::string::npos);
}

TEST_CASE("RecordJournal: resume cuts the records after the mark and appends after the kept ones", "[io][journal]") {
    test::TempFolder tmp;
    const fs::path file = tmp.path / "rows.journal";
    const std::uintmax_t header = header_bytes();
    JournalMark at_checkpoint;
    {
        RecordJournal<Rec> j;
        j.create(file);
        j.append(recs(0, 10));
        at_checkpoint = j.sync();
        j.append(recs(10, 5));  // a run killed after these, before its next checkpoint
        (void)j.sync();
    }
    REQUIRE(fs::file_size(file) == header + 15 * sizeof(Rec));

    RecordJournal<Rec> j;
    CHECK(j.resume(file, at_checkpoint) == recs(0, 10));
    CHECK(fs::file_size(file) == header + 10 * sizeof(Rec));
    // The resumed run computes other records from there: they follow the kept ones, and the
    // checksum continues, so the new mark is that of the whole sequence.
    std::vector<Rec> recomputed = recs(100, 7);
    j.append(recomputed);
    const JournalMark second = j.sync();
    std::vector<Rec> expected = recs(0, 10);
    expected.insert(expected.end(), recomputed.begin(), recomputed.end());
    CHECK(second == mark_of(expected));
    CHECK(fs::file_size(file) == header + expected.size() * sizeof(Rec));
    j.close();
    CHECK_FALSE(j.is_open());

    // A second resume, from the mark of the second checkpoint.
    RecordJournal<Rec> again;
    CHECK(again.resume(file, second) == expected);
    // And the first mark still holds for the prefix (a resume from an older checkpoint).
    CHECK(RecordJournal<Rec>::read(file, at_checkpoint) == recs(0, 10));
}

TEST_CASE("RecordJournal: a torn record after the mark is cut away", "[io][journal]") {
    test::TempFolder tmp;
    const fs::path file = tmp.path / "rows.journal";
    const std::uintmax_t header = header_bytes();
    const JournalMark mark = journal_with(file, 4, 2);
    // Killed inside a write: the last record is only 7 of its 16 bytes.
    fs::resize_file(file, header + 5 * sizeof(Rec) + 7);
    RecordJournal<Rec> j;
    CHECK(j.resume(file, mark) == recs(0, 4));
    CHECK(fs::file_size(file) == header + 4 * sizeof(Rec));
    j.append(rec(4));
    CHECK(j.sync() == mark_of(recs(0, 5)));
    CHECK(RecordJournal<Rec>::read(file, mark_of(recs(0, 5))) == recs(0, 5));

    // A torn record at the mark itself is fine too: the mark needs only whole records before it.
    fs::resize_file(file, header + 4 * sizeof(Rec) + 3);
    RecordJournal<Rec> k;
    CHECK(k.resume(file, mark) == recs(0, 4));
    CHECK(fs::file_size(file) == header + 4 * sizeof(Rec));
}

TEST_CASE("RecordJournal: a journal that does not match the checkpoint is refused and left alone", "[io][journal]") {
    test::TempFolder tmp;
    const fs::path file = tmp.path / "rows.journal";
    const std::uintmax_t header = header_bytes();
    const JournalMark mark = journal_with(file, 10, 2);
    const std::string good = test::contents(file);

    SECTION("a flipped byte inside the covered records") {
        for (const std::size_t at : {std::size_t(header), std::size_t(header + 5 * sizeof(Rec) + 3),
                                     std::size_t(header + 10 * sizeof(Rec) - 1)}) {
            std::string bad = good;
            bad[at] = char(bad[at] ^ 0x10);
            test::put(file, bad);
            RecordJournal<Rec> j;
            const std::string why = checkpoint_refusal([&] { (void)j.resume(file, mark); });
            INFO(why);
            CHECK(why.find("'" + file.string() + "'") != std::string::npos);
            CHECK(why.find("first 10 records have checksum") != std::string::npos);
            CHECK(why.find("does not match the checkpoint") != std::string::npos);
            CHECK_FALSE(j.is_open());
            CHECK(test::contents(file) == bad);  // refused: not cut
        }
    }
    SECTION("a flipped byte after the covered records is cut away with them") {
        std::string bad = good;
        bad[std::size_t(header + 11 * sizeof(Rec))] ^= 0x10;
        test::put(file, bad);
        RecordJournal<Rec> j;
        CHECK(j.resume(file, mark) == recs(0, 10));
    }
    SECTION("a mark of another checksum") {
        JournalMark other = mark;
        other.checksum ^= 1;
        CHECK(checkpoint_refusal([&] { (void)RecordJournal<Rec>::read(file, other); }).find("does not match the checkpoint") !=
              std::string::npos);
    }
    SECTION("a shorter journal") {
        fs::resize_file(file, header + 6 * sizeof(Rec) + 5);  // 6 whole records and a torn one
        const std::string shorter = test::contents(file);
        RecordJournal<Rec> j;
        const std::string why = checkpoint_refusal([&] { (void)j.resume(file, mark); });
        INFO(why);
        CHECK(why.find("holds 6 records, the checkpoint needs 10") != std::string::npos);
        CHECK(test::contents(file) == shorter);
    }
    SECTION("records of another type or size") {
        RecordJournal<SameSizeOtherName> same_size;
        const std::string a = checkpoint_refusal([&] { (void)same_size.resume(file, mark); });
        INFO(a);
        CHECK(a.find("Rec (16 bytes), not of ") != std::string::npos);
        CHECK(a.find("SameSizeOtherName (16 bytes)") != std::string::npos);
        const std::string b = checkpoint_refusal([&] { (void)RecordJournal<Larger>::read(file, {}); });
        INFO(b);
        CHECK(b.find("not of") != std::string::npos);
        CHECK(b.find("Larger (24 bytes)") != std::string::npos);
        CHECK(test::contents(file) == good);
    }
    SECTION("not a journal, another version, a missing file") {
        test::put(file, "powdem checkpoint and more bytes than a header");
        CHECK(checkpoint_refusal([&] { (void)RecordJournal<Rec>::read(file, {}); }).find("is not a powdem record journal") != std::string::npos);
        test::put(file, "powdem record");
        CHECK(checkpoint_refusal([&] { (void)RecordJournal<Rec>::read(file, {}); }).find("ends inside the header") != std::string::npos);
        std::string newer = good;
        newer[21] = 2;  // the u32 format version after the magic
        test::put(file, newer);
        CHECK(checkpoint_refusal([&] { (void)RecordJournal<Rec>::read(file, mark); }).find("has format version 2; this build reads version 1") !=
              std::string::npos);
        std::string swapped = good;
        std::swap(swapped[25], swapped[28]);  // the byte-order mark 0x01020304 read in the other order
        std::swap(swapped[26], swapped[27]);
        test::put(file, swapped);
        CHECK(checkpoint_refusal([&] { (void)RecordJournal<Rec>::read(file, mark); }).find("other byte order") != std::string::npos);
        CHECK(checkpoint_refusal([&] { (void)RecordJournal<Rec>::read(tmp.path / "missing.journal", {}); }).find("cannot be read") !=
              std::string::npos);
    }
}

TEST_CASE("RecordJournal: a sync writes the records appended since the last one, whatever the journal's length",
          "[io][journal]") {
    test::TempFolder tmp;
    const fs::path file = tmp.path / "rows.journal";
    RecordJournal<Rec> j;
    j.create(file);
    const std::uint64_t per_sync = 100;
    std::vector<std::uintmax_t> growth;
    std::vector<long long> written;
    std::string previous = test::contents(file);
    for (std::uint64_t k = 0; k < 40; ++k) {  // from 0 to 4000 records
        const std::uintmax_t size_before = fs::file_size(file);
        const long long w0 = bytes_written_by_process();
        j.append(recs(k * per_sync, per_sync));
        const JournalMark m = j.sync();
        const long long w1 = bytes_written_by_process();
        CHECK(m.count == (k + 1) * per_sync);
        growth.push_back(fs::file_size(file) - size_before);
        written.push_back(w0 >= 0 && w1 >= 0 ? w1 - w0 : -1);
        // Append-only: everything written before stays byte for byte.
        const std::string now = test::contents(file);
        CHECK(now.compare(0, previous.size(), previous) == 0);
        previous = now;
    }
    for (std::size_t k = 0; k < growth.size(); ++k) {
        INFO("sync " << k);
        CHECK(growth[k] == per_sync * sizeof(Rec));
        // The bytes the process handed to write(2) during append + sync (where /proc/self/io
        // exists): the new records, and nothing that grows with the journal. /proc/self/io counts
        // every write of the process, and under ASan+UBSan 16 bytes more were counted during the
        // first sync: 512 bytes of slack allow that, while a rewrite of the earlier records would
        // add 1600 bytes per earlier sync.
        const auto records = static_cast<long long>(per_sync * sizeof(Rec));
        if (written[k] >= 0) {
            CHECK(written[k] >= records);
            CHECK(written[k] <= records + 512);
        }
    }
    if (written.front() < 0) WARN("no /proc/self/io: bytes written checked through the file size only");
}

TEST_CASE("RecordJournal: a failed write closes the journal; the last mark still resumes", "[io][journal]") {
    test::TempFolder tmp;
    const fs::path file = tmp.path / "rows.journal";
    RecordJournal<Rec> j;
    j.create(file);
    j.append(recs(0, 3));
    const JournalMark mark = j.sync();
    {
        test::FileSizeLimit limit(fs::file_size(file) + 40);  // room for 2.5 more records
        REQUIRE(limit.ok());
        j.append(recs(3, 10));
        CHECK_THROWS_AS(j.sync(), std::filesystem::filesystem_error);
    }
    CHECK_FALSE(j.is_open());
    CHECK_THROWS_AS(j.append(rec(99)), invalid_parameter);
    CHECK_THROWS_AS(j.sync(), invalid_parameter);
    RecordJournal<Rec> again;
    CHECK(again.resume(file, mark) == recs(0, 3));
}
