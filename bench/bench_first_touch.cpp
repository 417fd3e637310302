// What a fresh process pays for first touching memory, apart from any solver: maps MB megabytes, touches
// one byte per 4 KiB page, unmaps, maps and touches the same size again, and prints the CPU time of each
// touch (ms and ms per MB), with 2 MiB transparent huge pages (madvise(MADV_HUGEPAGE), as the SOCP
// solver's arrays, designer/socp/huge_alloc.h) and with 4 KiB pages (MADV_NOHUGEPAGE).
//
//   bench_first_touch [MB=135] [SLEEP_S=4] [ROUNDS=2]
//
// Before each measurement it sleeps SLEEP_S seconds: in this project's VM the guest hands free memory back
// to the host after ~2 s (virtio-balloon free page reporting), and the next first touch of it then faults
// in the host as well; memory the same process freed a moment before does not (the second figure). The
// default size is what one cold SOCP solve at N = 100,000 touches (~135 MB, bench_socp's "faults" column
// x 2 MiB), so that "cold - warm" of bench_socp can be read against it (bench/RESULTS.md).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

namespace {

double cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr std::size_t kHuge = std::size_t{2} << 20;

// A 2 MiB-aligned mapping of `bytes` (rounded up), advised for huge pages or not. Returns the base of
// the whole mapping in *map and its length in *len (for munmap).
char* map_aligned(std::size_t bytes, bool huge, void** map, std::size_t* len) {
  *len = bytes + kHuge;
  void* p = mmap(nullptr, *len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    std::fprintf(stderr, "bench_first_touch: mmap of %zu bytes failed\n", *len);
    std::exit(1);
  }
  *map = p;
  char* a = reinterpret_cast<char*>((reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1));
  madvise(a, bytes, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
  return a;
}

// CPU ms to touch every 4 KiB page of [p, p + bytes).
double touch_ms(char* p, std::size_t bytes) {
  const double t0 = cpu_s();
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 1;
  const double t1 = cpu_s();
  volatile char sink = p[bytes / 2];  // keep the stores
  (void)sink;
  return 1e3 * (t1 - t0);
}

bool parse(const char* s, long lo, long hi, long* v) {
  char* end = nullptr;
  const long x = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || x < lo || x > hi) return false;
  *v = x;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  long mb = 135, sleep_s = 4, rounds = 2;
  const char* names[3] = {"MB", "SLEEP_S", "ROUNDS"};
  long* vals[3] = {&mb, &sleep_s, &rounds};
  const long lo[3] = {1, 0, 1}, hi[3] = {16384, 60, 100};
  if (argc > 4 || (argc > 1 && std::string(argv[1]) == "--help")) {
    std::fprintf(stderr, "usage: bench_first_touch [MB=135] [SLEEP_S=4] [ROUNDS=2]\n");
    return argc > 4 ? 2 : 0;
  }
  for (int i = 1; i < argc; ++i)
    if (!parse(argv[i], lo[i - 1], hi[i - 1], vals[i - 1])) {
      std::fprintf(stderr, "bench_first_touch: %s must be an integer in [%ld, %ld], got '%s'\n", names[i - 1],
                   lo[i - 1], hi[i - 1], argv[i]);
      return 2;
    }
  const std::size_t bytes = static_cast<std::size_t>(mb) << 20;
  std::printf("# bench_first_touch: %ld MB, %ld s of sleep before each fresh touch; CPU ms (ms per MB)\n", mb, sleep_s);
  std::printf("%-6s %5s %22s %22s\n", "pages", "round", "fresh, after sleep", "re-mapped at once");
  for (long r = 0; r < rounds; ++r)
    for (const bool huge : {true, false}) {
      if (sleep_s > 0) sleep(static_cast<unsigned>(sleep_s));
      void* map = nullptr;
      std::size_t len = 0;
      char* p = map_aligned(bytes, huge, &map, &len);
      const double fresh = touch_ms(p, bytes);
      munmap(map, len);
      p = map_aligned(bytes, huge, &map, &len);
      const double again = touch_ms(p, bytes);
      munmap(map, len);
      std::printf("%-6s %5ld %12.1f (%6.3f) %12.1f (%6.3f)\n", huge ? "2 MiB" : "4 KiB", r + 1, fresh,
                  fresh / static_cast<double>(mb), again, again / static_cast<double>(mb));
    }
  return 0;
}
