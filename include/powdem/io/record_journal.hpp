#pragma once
/// @file
/// An append-only file of fixed-size records kept beside a checkpoint (a run's observation rows),
/// so that each checkpoint stores a mark (how many records, their checksum) instead of the
/// records. Rewriting every record in every checkpoint made a run's total checkpoint I/O grow
/// with the square of its length; with the journal each record is written once.
///
///     RecordJournal<Observation> journal;
///     journal.create("out/rows.journal");                       // a fresh run
///     journal.append(row);                                      // as each row is recorded
///     sections.put_value("rows_journal", journal.sync());       // at a checkpoint: durable, then marked
///     ...                                                       // restart:
///     rows = journal.resume("out/rows.journal", ck.sections.get_value<JournalMark>("rows_journal"));
///
/// The checkpoint is the authority: resume() keeps the records its mark covers and drops the
/// rest (appended after that checkpoint by a run that was then killed; the resumed run computes
/// them again), a torn last record included.
///
/// Format, version 1. Everything in the writer's byte order and layout (recorded; a reader of
/// another order or record type refuses the file): a journal moves between builds of one
/// compiler on one machine, as a checkpoint does.
///   char[21] "powdem record journal"   magic
///   u32      format version
///   u32      0x01020304                 byte-order mark
///   u32      sizeof(V)
///   u64      name length, then the name of V as the compiler spells it (detail::type_name)
///   records, sizeof(V) bytes each (the object representation, padding included)
/// The records carry no checksum in the file: the mark in the checkpoint has it, and is what
/// they are checked against.

#include <cerrno>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "powdem/io/detail/atomic_file.hpp"
#include "powdem/io/detail/checkpoint_bytes.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <unistd.h>
#define POWDEM_RECORD_JOURNAL_POSIX 1
#endif

namespace powdem {

/// The first bytes of every journal.
inline constexpr std::string_view record_journal_magic = "powdem record journal";
/// The journal format written and read.
inline constexpr std::uint32_t record_journal_format_version = 1;

/// What a checkpoint records of a journal: the number of records it covers and the FNV-1a 64
/// checksum of their bytes (detail::fnv1a, from detail::fnv1a_offset). Plain data, so that
/// CheckpointSections::put_value stores it.
struct JournalMark {
    std::uint64_t count = 0;                       ///< records covered
    std::uint64_t checksum = detail::fnv1a_offset;  ///< FNV-1a 64 of their bytes, in order
    friend bool operator==(const JournalMark&, const JournalMark&) = default;  ///< same count and checksum
};
static_assert(std::is_trivially_copyable_v<JournalMark>);

namespace detail {

inline constexpr std::uint32_t journal_byte_order_mark = 0x01020304u;  // as in a checkpoint's prelude

// The header create() writes, for records of type V.
template <class V>
std::string journal_header() {
    ByteWriter w;
    w.bytes(record_journal_magic.data(), record_journal_magic.size());
    w.value(record_journal_format_version);
    w.value(journal_byte_order_mark);
    w.value(static_cast<std::uint32_t>(sizeof(V)));
    w.string(type_name<V>());
    return std::move(w.buffer());
}

inline std::string journal_context(const std::filesystem::path& file) {
    return "powdem: record journal '" + file.string() + "'";
}

[[noreturn]] inline void journal_fail(const std::filesystem::path& file, const std::string& why) {
    throw checkpoint_error(journal_context(file) + ": " + why);
}

// Reads and checks the header at the start of `in`; returns its length in bytes.
template <class V>
std::size_t read_journal_header(std::istream& in, const std::filesystem::path& file) {
    auto take = [&](std::size_t n, const char* what) {
        std::string bytes(n, '\0');
        in.read(bytes.data(), static_cast<std::streamsize>(n));
        if (static_cast<std::size_t>(in.gcount()) != n) {
            journal_fail(file, std::string("is not a powdem record journal (it ends inside the header, in the ") + what + ")");
        }
        return bytes;
    };
    auto u32 = [&](const char* what) {
        std::uint32_t v;
        std::memcpy(&v, take(sizeof v, what).data(), sizeof v);
        return v;
    };
    if (take(record_journal_magic.size(), "magic") != record_journal_magic) journal_fail(file, "is not a powdem record journal");
    if (const std::uint32_t version = u32("format version"); version != record_journal_format_version) {
        journal_fail(file, "has format version " + std::to_string(version) + "; this build reads version " +
                               std::to_string(record_journal_format_version));
    }
    if (u32("byte-order mark") != journal_byte_order_mark) journal_fail(file, "was written on a machine of the other byte order");
    const std::uint32_t size = u32("record size");
    std::uint64_t name_length;
    std::memcpy(&name_length, take(sizeof name_length, "type name").data(), sizeof name_length);
    if (name_length > 4096) journal_fail(file, "is not a powdem record journal (a type name of " + std::to_string(name_length) + " characters)");
    const std::string name = take(static_cast<std::size_t>(name_length), "type name");
    const std::string want = type_name<V>();
    if (size != sizeof(V) || name != want) {
        journal_fail(file, "holds records of " + name + " (" + std::to_string(size) + " bytes), not of " + want + " (" +
                               std::to_string(sizeof(V)) + " bytes)");
    }
    return record_journal_magic.size() + 3 * sizeof(std::uint32_t) + sizeof(std::uint64_t) + name.size();
}

// Flushes a folder's entries to disk (a new file's name must survive a power loss before a
// checkpoint names it). Best effort, as in write_file_atomically.
inline void sync_folder_of(const std::filesystem::path& file) {
#if defined(POWDEM_RECORD_JOURNAL_POSIX)
    const int dfd = ::open(folder_of(file).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)::fsync(dfd);
        ::close(dfd);
    }
#else
    (void)file;
#endif
}

}  // namespace detail

/// An append-only journal of records of type V over one binary file (format in the file
/// comment). Open after create() or resume(); closed when default-constructed, moved from, or
/// after a write failed (a record may then be half-written: the journal refuses to go on rather
/// than append after it). Move-only; the destructor flushes what is buffered (no fsync).
///
/// Cost: append() is O(records appended): their bytes go through a buffered stream and into the
/// running checksum; sync() is a flush and an fsync, nothing proportional to the journal's
/// length; resume() reads the covered records once.
template <class V>
    requires std::is_trivially_copyable_v<V> && std::default_initializable<V>
class RecordJournal {
public:
    RecordJournal() = default;

    /// Creates a journal at `file` holding no records, replacing any file there (a fresh run's),
    /// and flushes its header and its folder to disk. Throws std::filesystem::filesystem_error
    /// naming the file and the reason.
    void create(const std::filesystem::path& file) {
        close();
        mark_ = {};
        open(file, "wb");
        write_bytes(detail::journal_header<V>());
        flush_to_disk();
        detail::sync_folder_of(file);
    }

    /// The first mark.count records of the journal at `file`, checked against the mark; the file
    /// is not changed (a check before anything is written, e.g. --dry-run). Throws
    /// checkpoint_error naming the file if it cannot be read, is not a journal of V (another
    /// type, size, version or byte order, each named), holds fewer than mark.count whole
    /// records ("holds N records, the checkpoint needs M") or their checksum differs.
    [[nodiscard]] static std::vector<V> read(const std::filesystem::path& file, const JournalMark& mark) {
        return read_checked(file, mark).records;
    }

    /// Reopens the journal at `file` at `mark` (from a checkpoint): reads and checks its first
    /// mark.count records as read() does, cuts the file to exactly them (records after the mark,
    /// a torn one included, are dropped) and returns them; appends continue after them, the
    /// checksum from mark.checksum. Throws as read() does, and std::filesystem::filesystem_error
    /// if the file cannot be cut or opened for writing.
    std::vector<V> resume(const std::filesystem::path& file, const JournalMark& mark) {
        close();
        Checked checked = read_checked(file, mark);
        const std::uintmax_t keep = checked.header_bytes + static_cast<std::uintmax_t>(mark.count) * sizeof(V);
        if (checked.file_bytes != keep) std::filesystem::resize_file(file, keep);
        open(file, "ab");  // O_APPEND: every write lands at the end, after the kept records
        mark_ = mark;
        return std::move(checked.records);
    }

    /// Appends records (buffered: durable after sync()). Throws std::filesystem::filesystem_error
    /// naming the file if the write fails (the journal is then closed), invalid_parameter if the
    /// journal is not open.
    void append(std::span<const V> records) {
        require_open("append");
        if (records.empty()) return;
        const std::string_view bytes(reinterpret_cast<const char*>(records.data()), records.size_bytes());
        write_bytes(bytes);
        mark_.checksum = detail::fnv1a(bytes, mark_.checksum);
        mark_.count += records.size();
    }
    /// Appends one record.
    void append(const V& record) { append(std::span<const V>(&record, 1)); }

    /// Writes what is buffered and flushes the file to disk (fsync on POSIX; elsewhere, a flush to
    /// the OS); returns the mark of every record appended, which a checkpoint written after this
    /// call may store. Throws std::filesystem::filesystem_error naming the file if the flush
    /// fails (the journal is then closed), invalid_parameter if the journal is not open.
    JournalMark sync() {
        require_open("sync");
        flush_to_disk();
        return mark_;
    }

    /// The mark of the records appended so far (durable only up to the last sync()).
    [[nodiscard]] const JournalMark& mark() const noexcept { return mark_; }
    /// The number of records in the journal, appended ones included.
    [[nodiscard]] std::uint64_t size() const noexcept { return mark_.count; }
    /// Whether the journal is open for appending.
    [[nodiscard]] bool is_open() const noexcept { return file_ != nullptr; }
    /// The file given to create() or resume().
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

    /// Flushes what is buffered to the OS (no fsync) and closes the file; the mark is kept.
    /// Throws std::filesystem::filesystem_error naming the file if the flush fails.
    void close() {
        if (!file_) return;
        std::FILE* f = file_.release();
        if (std::fclose(f) != 0) detail::throw_write_error(path_, errno);
    }

private:
    struct Closer {
        void operator()(std::FILE* f) const noexcept { std::fclose(f); }
    };
    struct Checked {
        std::vector<V> records;
        std::size_t header_bytes = 0;
        std::uintmax_t file_bytes = 0;
    };

    static Checked read_checked(const std::filesystem::path& file, const JournalMark& mark) {
        std::error_code ec;
        const std::uintmax_t file_bytes = std::filesystem::file_size(file, ec);
        std::ifstream in(file, std::ios::binary);
        if (ec || !in) {
            detail::journal_fail(file, "cannot be read (" + (ec ? ec.message() : std::generic_category().message(errno)) + ")");
        }
        Checked c;
        c.file_bytes = file_bytes;
        c.header_bytes = detail::read_journal_header<V>(in, file);
        const std::uintmax_t whole = (file_bytes - c.header_bytes) / sizeof(V);
        if (whole < mark.count) {
            detail::journal_fail(file, "holds " + std::to_string(whole) + " records, the checkpoint needs " +
                                           std::to_string(mark.count) + ": the journal does not match the checkpoint");
        }
        // Bounded by the file's size, checked above: a corrupt count cannot allocate more.
        c.records.resize(static_cast<std::size_t>(mark.count));
        const std::size_t n = c.records.size() * sizeof(V);
        in.read(reinterpret_cast<char*>(c.records.data()), static_cast<std::streamsize>(n));
        if (static_cast<std::size_t>(in.gcount()) != n) detail::journal_fail(file, "could not be read to its end");
        const std::uint64_t checksum =
            detail::fnv1a(std::string_view(reinterpret_cast<const char*>(c.records.data()), n));
        if (checksum != mark.checksum) {
            detail::journal_fail(file, "its first " + std::to_string(mark.count) + " records have checksum " +
                                           detail::hex(checksum) + ", the checkpoint's mark " + detail::hex(mark.checksum) +
                                           ": the journal does not match the checkpoint");
        }
        return c;
    }

    void open(const std::filesystem::path& file, const char* mode) {
        path_ = file;
        errno = 0;
        file_.reset(std::fopen(file.string().c_str(), mode));
        if (!file_) detail::throw_write_error(file, errno);
        // A larger buffer than BUFSIZ: fewer write calls for a stream of small records.
        std::setvbuf(file_.get(), nullptr, _IOFBF, 1 << 16);
    }

    void require_open(const char* function) const {
        if (!file_) {
            throw invalid_parameter("powdem: RecordJournal::" + std::string(function) + ": the journal" +
                                    (path_.empty() ? std::string() : " '" + path_.string() + "'") +
                                    " is not open (create() or resume() it; a failed write closes it)");
        }
    }

    // A failed write may leave part of a record in the file: close, so nothing is appended after it.
    [[noreturn]] void fail_closed(int error) {
        file_.reset();
        detail::throw_write_error(path_, error);
    }

    void write_bytes(std::string_view bytes) {
        errno = 0;
        if (std::fwrite(bytes.data(), 1, bytes.size(), file_.get()) != bytes.size()) fail_closed(errno);
    }

    void flush_to_disk() {
        errno = 0;
        if (std::fflush(file_.get()) != 0) fail_closed(errno);
#if defined(POWDEM_RECORD_JOURNAL_POSIX)
        if (::fsync(::fileno(file_.get())) != 0) fail_closed(errno);
#endif
    }

    std::unique_ptr<std::FILE, Closer> file_;
    std::filesystem::path path_;
    JournalMark mark_;
};

}  // namespace powdem

#undef POWDEM_RECORD_JOURNAL_POSIX
