#pragma once
// Deterministic parallel loops. Work is cut into blocks whose size never depends on the number of
// threads, each block is processed in index order by one thread, and per-block partial results are
// combined by the caller in block order: a reduction gives the same bits on 1 or 16 threads.
// With OpenMP (the powdem::powdem target links it when POWDEM_OPENMP is ON and OpenMP is found)
// the blocks are shared among threads; without it the loops run serially, with the same results.

#include <algorithm>
#include <cstddef>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace powdem {

// True when this translation unit was compiled with OpenMP.
#if defined(_OPENMP)
inline constexpr bool parallel_available = true;
#else
inline constexpr bool parallel_available = false;
#endif

// The thread count a request resolves to: 0 is OpenMP's default (OMP_NUM_THREADS or the cores),
// anything without OpenMP is 1.
[[nodiscard]] inline int resolve_threads(int requested) noexcept {
#if defined(_OPENMP)
    return requested > 0 ? requested : omp_get_max_threads();
#else
    (void)requested;
    return 1;
#endif
}

// Number of blocks of block_size covering n items.
[[nodiscard]] constexpr std::size_t block_count(std::size_t n, std::size_t block_size) noexcept {
    return (n + block_size - 1) / block_size;
}

// A loop runs on at most one thread per this many blocks: below it, starting and joining the
// threads costs more than they save, and a small scene ran slower on 2 threads than on 1
// (docs/performance.md, "Threads"). The bits do not depend on it: the blocks stay the same.
inline constexpr std::size_t min_blocks_per_thread = 2;

// The threads a loop of `blocks` blocks uses when `threads` are allowed.
[[nodiscard]] constexpr int loop_threads(int threads, std::size_t blocks) noexcept {
    const std::size_t useful = std::max<std::size_t>(1, blocks / min_blocks_per_thread);
    return threads < 1 ? 1 : static_cast<int>(std::min(static_cast<std::size_t>(threads), useful));
}

// The blocks [first, last) of chunk c when `blocks` blocks are cut into `chunks` contiguous
// chunks as evenly as possible (the first blocks % chunks chunks one block longer).
struct BlockRange {
    std::size_t first = 0;
    std::size_t last = 0;
};
[[nodiscard]] constexpr BlockRange chunk_blocks(std::size_t blocks, std::size_t chunks, std::size_t c) noexcept {
    const std::size_t q = blocks / chunks, r = blocks % chunks;
    const std::size_t first = c * q + std::min(c, r);
    return {first, first + q + (c < r ? 1 : 0)};
}

// Runs prologue(t, team) on each thread t of a team of up to `chunks` threads, waits for the whole
// team, then body(c) once for every chunk c in [0, chunks), each chunk on one thread (a smaller
// team than asked for takes several chunks per thread). For loops whose chunks own data that the
// caller assigned to them beforehand (pair_force_pass.hpp): which thread runs a chunk does not
// matter, only that one thread runs all of it. Serially (chunks <= 1, or no OpenMP): prologue(0, 1)
// then the chunks in order. Neither callable may throw (see parallel_blocks).
template <class Prologue, class Body>
void parallel_chunks(int chunks, Prologue&& prologue, Body&& body) noexcept {
#if defined(_OPENMP)
    if (chunks > 1) {
#pragma omp parallel num_threads(chunks)
        {
            const int team = omp_get_num_threads();
            const int t = omp_get_thread_num();
            prologue(t, team);
#pragma omp barrier
            for (int c = t; c < chunks; c += team) body(c);
        }
        return;
    }
#endif
    prologue(0, 1);
    for (int c = 0; c < chunks; ++c) body(c);
}

// Calls body(block, begin, end) for every block of [0, n), blocks statically shared among up to
// `threads` threads (loop_threads; 1: serially, no OpenMP region). body must not throw: an
// exception cannot leave an OpenMP region, so hot loops record a status instead (docs/style.md).
template <class Body>
void parallel_blocks(std::size_t n, std::size_t block_size, int threads, Body&& body) noexcept {
    const std::size_t blocks = block_count(n, block_size);
    auto one = [&](std::size_t b) {
        const std::size_t begin = b * block_size;
        body(b, begin, std::min(n, begin + block_size));
    };
#if defined(_OPENMP)
    if (const int used = loop_threads(threads, blocks); used > 1) {
        const long count = static_cast<long>(blocks);
#pragma omp parallel for num_threads(used) schedule(static)
        for (long b = 0; b < count; ++b) one(static_cast<std::size_t>(b));
        return;
    }
#else
    (void)threads;
#endif
    for (std::size_t b = 0; b < blocks; ++b) one(b);
}

}  // namespace powdem
