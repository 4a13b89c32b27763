// simbus: one shared-memory ring per bus, appended to under a process-shared robust mutex, read
// lock-free by every endpoint through its own cursor; futex wake-ups. See simbus.hpp for names and
// lifecycle and docs/bus.md for the design.
//
// Memory layout of /dev/shm/hil-simbus.<uid>.<scope>.<name>:
//   Header (a few cache lines) | Slot[kSimbusSlots]
// Frame number s (0, 1, 2, ... in global send order) lives in slot s % kSimbusSlots. A slot is a
// seqlock: `seq` is s + 1 once frame s is complete in it and 0 while it is being (re)written, so a
// reader that copied a slot and finds `seq` unchanged knows the copy is frame s, whole.
#include "hil/bus/simbus.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <linux/futex.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/bus/error_event.hpp"
#include "sys_error.hpp"

namespace hil::bus {
namespace {

constexpr uint64_t kMagic = 0x5355424D49534C48ULL;  // "HLSIMBUS"
constexpr uint32_t kLayoutVersion = 5;
constexpr int64_t kNoBusTime = INT64_MIN;
constexpr uint64_t kSlots = kSimbusSlots;
static_assert((kSlots & (kSlots - 1)) == 0, "slot count must be a power of two");
// After an overrun the reader restarts this many frames short of the oldest one still in the ring,
// so that a writer that keeps appending does not overrun it again at once.
constexpr uint64_t kOverrunSlack = 64;
constexpr std::size_t kMaxNameLen = 48;
// Endpoints whose activity is published for the adaptive spin (endpoint number mod this).
constexpr std::size_t kTrackedEndpoints = 64;
constexpr uint32_t kPhaseRunning = 1;  // outside receive()'s wait: may send at any moment
constexpr uint32_t kPhaseWaiting = 2;  // spinning or asleep in receive()
// A sender waits for the holding reader while fewer than this many slots would stay free (room
// for a few bursts of other senders that checked at the same time).
constexpr uint64_t kHoldMargin = 256;
constexpr int64_t kHoldPollNs = 50'000;  // how often a held sender looks again

static_assert(std::atomic<uint64_t>::is_always_lock_free && std::atomic<uint32_t>::is_always_lock_free,
              "shared-memory atomics must be lock-free (address-free)");

// One frame. Words are atomics so that the seqlock's racy copy is well defined; relaxed atomic
// loads and stores compile to plain moves.
struct Slot {
  std::atomic<uint64_t> seq;     // s + 1 when frame s is complete here, 0 while written
  std::atomic<uint64_t> head;    // id | flags << 32 | len << 40
  std::atomic<uint64_t> sender;  // endpoint number of the sender
  std::atomic<int64_t> timestamp_us;
  std::atomic<uint64_t> data[CanFrame::kMaxFdLen / 8];
};
static_assert(sizeof(Slot) == 96);

struct Header {
  uint64_t magic;
  uint32_t version;
  uint32_t slots;
  uint32_t slot_size;
  uint32_t header_size;
  alignas(64) pthread_mutex_t lock;  // robust, process-shared; guards appends
  // Written under the lock, read without it.
  // write_seq is the line spinning readers poll: nothing else that changes on every step or frame
  // shares it (a store to the line takes it from every spinning reader's cache).
  alignas(64) std::atomic<uint64_t> write_seq;  // frames ever appended = number of the next frame
  std::atomic<uint32_t> notify;   // futex word: incremented by a send that finds a sleeper (wake())
  std::atomic<uint32_t> waiters;  // endpoints sleeping (or about to) on `notify`
  // Virtual time, kNoBusTime when unset; set by the plant every step, read by every send.
  alignas(64) std::atomic<int64_t> bus_time_us;
  alignas(64) std::atomic<uint32_t> next_endpoint;  // endpoint numbers, never reused in a segment
  std::atomic<uint64_t> lock_recoveries;
  // The medium model and bus-off, zero-initialised = off; applied in append(), the single place where a
  // frame enters the bus. Written under the lock (bitrates also by simbus_set_bitrate, once, before
  // the run), read under it.
  alignas(64) std::atomic<uint64_t> bus_off_mask[2];  // endpoints 0..127 in bus-off (fault injection)
  std::atomic<uint32_t> bitrate;                      // medium model: nominal bit/s, 0 = no model
  std::atomic<uint32_t> data_bitrate;                 // FD data phase (BRS frames), 0 = nominal
  std::atomic<int64_t> busy_until_ns;                 // the medium is busy until then (stamp clock, ns)
  std::atomic<uint64_t> frames_delayed;               // frames the model stamped later than sent
  uint64_t reserved[11];
  // Wait/wake state for SpinPolicy::kAdaptive. activity[i] belongs to the endpoint whose number is
  // i mod kTrackedEndpoints and is written only by it: 0 = nothing known (it never waited, or it
  // closed), else phase << 32 | (cpu + 1). `tracked` has bit i set while activity[i] is in use.
  // One cache line per word: a spinning reader polls its peer's word while the peer writes its own.
  struct alignas(64) Activity {
    std::atomic<uint64_t> word;
  };
  alignas(64) std::atomic<uint64_t> tracked;
  Activity activity[kTrackedEndpoints];
  // The holding reader (BusOptions::hold_senders): its endpoint number + 1 (0: none), and the
  // number of the next frame it will read, which it stores after every frame it takes.
  alignas(64) std::atomic<uint64_t> holder;
  std::atomic<uint64_t> held_cursor;
  // Who uses the bus (the lifecycle, see simbus.hpp): one slot per endpoint or owner, pid 0 = free.
  // start_time is the process's start time in clock ticks since boot (/proc/PID/stat field 22),
  // so that a slot of a dead process is not taken for a live one that got its PID.
  struct alignas(16) Attachment {
    std::atomic<int32_t> pid;
    std::atomic<uint32_t> unused;
    std::atomic<uint64_t> start_time;
  };
  alignas(64) std::atomic<int64_t> created_unix_ns;  // when the segment was created (CLOCK_REALTIME)
  std::atomic<uint64_t> attachments_ever;            // slots ever taken
  Attachment attached[kSimbusMaxAttachments];
};
static_assert(sizeof(std::atomic<uint64_t>) == 8 && sizeof(std::atomic<int64_t>) == 8);

struct Segment {
  Header* h = nullptr;
  Slot* slots = nullptr;
  std::size_t size = 0;
  dev_t dev = 0;  // the file the segment was mapped from (to unlink only that one)
  ino_t ino = 0;
};

// --- The lifecycle: who is attached, and whether they still live ------------------------------

// Start time of process `pid` (/proc/PID/stat field 22) and whether it is a zombie; false when
// there is no such process.
bool process_start_time(int pid, uint64_t& start, bool& zombie) noexcept {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/%d/stat", pid);
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  char buf[1024];
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) return false;
  buf[n] = '\0';
  // "pid (comm) state ppid ...": comm may hold spaces and parentheses; it ends at the last ')'.
  const char* p = std::strrchr(buf, ')');
  if (p == nullptr || p[1] != ' ') return false;
  p += 2;
  zombie = *p == 'Z' || *p == 'X';
  // Fields 3 (state) .. 22 (starttime): skip 19 fields.
  for (int field = 3; field < 22; ++field) {
    p = std::strchr(p, ' ');
    if (p == nullptr) return false;
    ++p;
  }
  start = std::strtoull(p, nullptr, 10);
  return true;
}

uint64_t own_start_time() noexcept {
  static const uint64_t t = [] {
    uint64_t s = 0;
    bool z = false;
    return process_start_time(static_cast<int>(getpid()), s, z) ? s : 0;
  }();
  return t;
}

bool slot_alive(const Header::Attachment& a) noexcept {
  const int32_t pid = a.pid.load(std::memory_order_seq_cst);
  if (pid <= 0) return false;
  uint64_t start = 0;
  bool zombie = false;
  if (!process_start_time(pid, start, zombie)) return false;
  return !zombie && start == a.start_time.load(std::memory_order_relaxed);
}

bool any_attached_alive(const Header* h) noexcept {
  for (const auto& a : h->attached)
    if (slot_alive(a)) return true;
  return false;
}

// Takes a slot for this process; frees slots of dead processes when none is free. -1: full.
int attach(Header* h) noexcept {
  const auto me = static_cast<int32_t>(getpid());
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < static_cast<int>(kSimbusMaxAttachments); ++i) {
      Header::Attachment& a = h->attached[i];
      int32_t expected = 0;
      if (a.pid.compare_exchange_strong(expected, me, std::memory_order_seq_cst)) {
        a.start_time.store(own_start_time(), std::memory_order_seq_cst);
        h->attachments_ever.fetch_add(1, std::memory_order_relaxed);
        return i;
      }
    }
    for (auto& a : h->attached) {  // reclaim the slots of processes that died without closing
      int32_t pid = a.pid.load(std::memory_order_seq_cst);
      if (pid != 0 && pid != me && !slot_alive(a)) (void)a.pid.compare_exchange_strong(pid, 0);
    }
  }
  return -1;
}

void detach(Header* h, int slot) noexcept {
  if (slot >= 0) h->attached[slot].pid.store(0, std::memory_order_seq_cst);
}

// Unlinks `path` if it still names the segment (dev, ino) and nobody alive is attached to it.
void unlink_if_unused(const std::string& path, const Segment& seg) noexcept {
  if (any_attached_alive(seg.h)) return;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && st.st_dev == seg.dev && st.st_ino == seg.ino)
    (void)::unlink(path.c_str());
}

constexpr std::size_t segment_size() {
  return sizeof(Header) + kSlots * sizeof(Slot);
}

long futex(std::atomic<uint32_t>* word, int op, uint32_t val, const timespec* ts) noexcept {
  // No FUTEX_PRIVATE_FLAG: the word is shared between processes.
  return syscall(SYS_futex, reinterpret_cast<uint32_t*>(word), op, val, ts, nullptr, 0);
}

int64_t clock_ns(clockid_t c) noexcept {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int64_t clock_us(clockid_t c) noexcept {
  return clock_ns(c) / 1000;
}

// madvise(MADV_POPULATE_WRITE), Linux 5.14; older C libraries do not name it.
#ifdef MADV_POPULATE_WRITE
constexpr int kMadvPopulateWrite = MADV_POPULATE_WRITE;
#else
constexpr int kMadvPopulateWrite = 23;
#endif

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}

// Worst-case bits a frame occupies the medium, interframe space included: the formulas of
// bus/dronecan/include/hil/dronecan/bus_load.hpp (classic_frame_bits, fd_frame_bits), repeated here
// because bus/ must not depend on dronecan/ (tests/bus/test_simbus_model.cpp checks they agree).
// Returns nanoseconds at the given rates.
int64_t frame_time_ns(const CanFrame& f, uint32_t bitrate, uint32_t data_bitrate) noexcept {
  const double nominal_ns = 1e9 / bitrate;
  if (!f.fd()) {
    const std::size_t n = std::min<std::size_t>(f.len, 8);
    const std::size_t g = f.extended() ? 54 : 34;
    const std::size_t bits = g + 8 * n + 13 + (g + 8 * n - 1) / 4;
    return static_cast<int64_t>(std::ceil(static_cast<double>(bits) * nominal_ns));
  }
  const std::size_t n = f.len;  // a valid FD length (validated before append)
  const std::size_t arb = f.extended() ? 36 : 17;
  const std::size_t arb_stuff = (arb - 1) / 4;
  const std::size_t data_stuff = (arb + 5 + 8 * n - 1) / 4 - arb_stuff;
  const bool crc21 = n > 16;
  const std::size_t nominal_bits = arb + arb_stuff + 13;
  const std::size_t data_bits = 5 + 8 * n + data_stuff + 4 + (crc21 ? 21 : 17) + (crc21 ? 7 : 6);
  const bool brs = (f.flags & CanFrame::kBrs) != 0;
  const double data_ns = brs && data_bitrate != 0 ? 1e9 / data_bitrate : nominal_ns;
  return static_cast<int64_t>(
      std::ceil(static_cast<double>(nominal_bits) * nominal_ns + static_cast<double>(data_bits) * data_ns));
}

bool valid_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
         c == '.';
}

void check_name(std::string_view what, std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLen || name.front() == '.')
    throw std::invalid_argument(std::string(what) + " '" + std::string(name) +
                                "' is invalid: 1..48 characters from [A-Za-z0-9_.-], not starting with '.'");
  for (char c : name)
    if (!valid_name_char(c))
      throw std::invalid_argument(std::string(what) + " '" + std::string(name) +
                                  "' is invalid: only [A-Za-z0-9_.-] are allowed");
}

std::string scope() {
  const char* s = std::getenv("HIL_SIMBUS_SCOPE");
  if (s == nullptr || *s == '\0') return "0";
  check_name("HIL_SIMBUS_SCOPE", s);
  return s;
}

void init_header(Header* h) {
  std::memset(static_cast<void*>(h), 0, sizeof(Header));
  h->magic = kMagic;
  h->version = kLayoutVersion;
  h->slots = static_cast<uint32_t>(kSlots);
  h->slot_size = sizeof(Slot);
  h->header_size = sizeof(Header);
  pthread_mutexattr_t a;
  pthread_mutexattr_init(&a);
  pthread_mutexattr_setpshared(&a, PTHREAD_PROCESS_SHARED);
  pthread_mutexattr_setrobust(&a, PTHREAD_MUTEX_ROBUST);
  const int rc = pthread_mutex_init(&h->lock, &a);
  pthread_mutexattr_destroy(&a);
  if (rc != 0) throw std::runtime_error("simbus: pthread_mutex_init: " + errno_text(rc));
  h->bus_time_us.store(kNoBusTime, std::memory_order_relaxed);
  h->created_unix_ns.store(clock_ns(CLOCK_REALTIME), std::memory_order_relaxed);
}

Segment map_fd(int fd, const std::string& path) {
  struct stat st {};
  if (fstat(fd, &st) != 0) throw std::runtime_error("simbus: fstat " + path + ": " + errno_text(errno));
  if (static_cast<std::size_t>(st.st_size) != segment_size())
    throw std::runtime_error("simbus: " + path + " has " + std::to_string(st.st_size) + " bytes, expected " +
                             std::to_string(segment_size()) +
                             " (another layout version or not a simbus segment): remove it, or let the "
                             "harness recreate the bus (simbus_create)");
  void* p = mmap(nullptr, segment_size(), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (p == MAP_FAILED) throw std::runtime_error("simbus: mmap " + path + ": " + errno_text(errno));
  Segment s{static_cast<Header*>(p), reinterpret_cast<Slot*>(static_cast<char*>(p) + sizeof(Header)),
            segment_size(), st.st_dev, st.st_ino};
  if (s.h->magic != kMagic || s.h->version != kLayoutVersion || s.h->slots != kSlots ||
      s.h->slot_size != sizeof(Slot) || s.h->header_size != sizeof(Header)) {
    munmap(p, segment_size());
    throw std::runtime_error("simbus: " + path +
                             " is not a simbus segment of this version: remove it, or let the harness "
                             "recreate the bus (simbus_create)");
  }
  return s;
}

// Creates a fully initialised segment under a temporary name, then publishes it under `path`:
// atomically replacing what was there (replace) or only if nothing was (link(2) fails with EEXIST).
// Returns false if !replace and the name already existed.
bool create_segment(const std::string& path, bool replace) {
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".new." + std::to_string(getpid()) + "." + std::to_string(counter++);
  const int fd = open(tmp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw std::runtime_error("simbus: cannot create " + tmp + ": " + errno_text(errno) +
                             (errno == ENOENT ? " (is /dev/shm mounted?)" : ""));
  struct Cleanup {
    int fd;
    const std::string& tmp;
    ~Cleanup() {
      close(fd);
      unlink(tmp.c_str());
    }
  } cleanup{fd, tmp};
  if (ftruncate(fd, static_cast<off_t>(segment_size())) != 0)
    throw std::runtime_error("simbus: ftruncate " + tmp + ": " + errno_text(errno));
  // Allocate the whole ring now: a /dev/shm too small for it is an error here, naming the bus,
  // instead of a SIGBUS in the middle of a run when a send first touches a page with no memory.
  if (const int rc = posix_fallocate(fd, 0, static_cast<off_t>(segment_size()));
      rc != 0 && rc != EOPNOTSUPP && rc != EINVAL)
    throw std::runtime_error("simbus: cannot allocate the " + std::to_string(segment_size() >> 20) +
                             " MiB ring of " + path + ": " + errno_text(rc) +
                             (rc == ENOSPC ? " (/dev/shm is full or too small)" : ""));
  void* p = mmap(nullptr, segment_size(), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (p == MAP_FAILED) throw std::runtime_error("simbus: mmap " + tmp + ": " + errno_text(errno));
  try {
    init_header(static_cast<Header*>(p));
  } catch (...) {
    munmap(p, segment_size());
    throw;
  }
  munmap(p, segment_size());
  if (replace) {
    if (rename(tmp.c_str(), path.c_str()) != 0)
      throw std::runtime_error("simbus: rename to " + path + ": " + errno_text(errno));
    return true;
  }
  if (link(tmp.c_str(), path.c_str()) != 0) {
    if (errno == EEXIST) return false;
    throw std::runtime_error("simbus: link " + path + ": " + errno_text(errno));
  }
  return true;
}

Segment open_segment(const std::string& path) {
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int fd = open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd >= 0) {
      try {
        Segment s = map_fd(fd, path);
        close(fd);
        return s;
      } catch (...) {
        close(fd);
        throw;
      }
    }
    if (errno != ENOENT) throw std::runtime_error("simbus: cannot open " + path + ": " + errno_text(errno));
    if (attempt == 0) (void)simbus_reclaim_stale();
    create_segment(path, /*replace=*/false);  // false: someone else created it first; open theirs
  }
  throw std::runtime_error("simbus: " + path +
                           " keeps disappearing while being opened (destroyed concurrently?)");
}

class Simbus final : public Transport {
 public:
  Simbus(std::string_view name, const BusOptions& options, Segment seg, std::string path)
      : Transport("simbus:" + std::string(name), std::string(name), options),
        seg_(seg),
        path_(std::move(path)) {
    if (options_.fd_if_available) options_.fd = true;  // every simbus carries FD frames
    try {
      if (options.spin_us < 0) throw std::invalid_argument("simbus: spin_us must be >= 0");
      set_filters(options.filters);
    } catch (...) {
      munmap(seg_.h, seg_.size);
      throw;
    }
    attachment_ = attach(seg_.h);
    if (attachment_ < 0) {
      munmap(seg_.h, seg_.size);
      throw std::runtime_error("simbus: bus '" + std::string(name) + "' has " +
                               std::to_string(kSimbusMaxAttachments) + " endpoints open already");
    }
    me_ = seg_.h->next_endpoint.fetch_add(1, std::memory_order_relaxed);
    cursor_ = seg_.h->write_seq.load(std::memory_order_acquire);
    if (options.hold_senders) {
      uint64_t none = 0;
      if (!seg_.h->holder.compare_exchange_strong(none, me_ + 1, std::memory_order_acq_rel)) {
        detach(seg_.h, attachment_);
        munmap(seg_.h, seg_.size);
        throw std::invalid_argument("simbus: bus '" + std::string(name) +
                                    "' already has a holding reader (hold_senders)");
      }
      // A sender that reads the cursor between these two stores sees an older one and only waits
      // one more poll.
      seg_.h->held_cursor.store(cursor_, std::memory_order_release);
      holding_ = true;
    }
  }
  ~Simbus() override {
    release_hold();
    untrack();
    // The last endpoint alive removes the bus: no segment outlives everyone who used it.
    detach(seg_.h, attachment_);
    unlink_if_unused(path_, seg_);
    munmap(seg_.h, seg_.size);
  }

  // True while another live endpoint (this process's other endpoints included) is attached to
  // this endpoint's segment: then the segment is in use, named or not.
  [[nodiscard]] bool shared() const noexcept {
    for (int i = 0; i < static_cast<int>(kSimbusMaxAttachments); ++i)
      if (i != attachment_ && slot_alive(seg_.h->attached[i])) return true;
    return false;
  }

  // True while path_ names this endpoint's segment (it was not unlinked or replaced meanwhile).
  [[nodiscard]] bool still_named() const noexcept {
    struct stat st {};
    return ::stat(path_.c_str(), &st) == 0 && st.st_dev == seg_.dev && st.st_ino == seg_.ino;
  }

  bool prefault() noexcept override {
    // create_segment allocated every page; this maps them all into this process (EINVAL before
    // Linux 5.14: they fault in as before).
    return madvise(seg_.h, seg_.size, kMadvPopulateWrite) == 0;
  }

  Status send(const CanFrame& f) noexcept override {
    if (f.error() || validate(f) != FrameError::kNone)
      return reject(Counter::kTxInvalidFrame, Status::kInvalidFrame);
    if (f.fd() && !options_.fd) return reject(Counter::kTxFdNotEnabled, Status::kFdNotEnabled);
    if (is_bus_off()) return reject(Counter::kTxNetworkDown, Status::kNetworkDown);
    hold_for_reader(1);
    const Status st = lock();
    if (st != Status::kOk) return st;
    const uint64_t first = seg_.h->write_seq.load(std::memory_order_relaxed);
    append(f);
    pthread_mutex_unlock(&seg_.h->lock);
    skip_own(first, 1);
    wake();
    note_cpu();
    stats_.add(Counter::kTxFrames);
    return Status::kOk;
  }

  Status send_burst(std::span<const CanFrame> frames, std::size_t& sent) noexcept override {
    sent = 0;
    if (frames.empty()) return Status::kOk;
    if (is_bus_off()) return reject(Counter::kTxNetworkDown, Status::kNetworkDown);
    Status result = Status::kOk;
    hold_for_reader(frames.size());
    const Status st = lock();
    if (st != Status::kOk) return st;
    // The frames go into consecutive slots and are published together (a reader sees the whole
    // burst at once; a sender that dies in between published none of it). More than a ring's
    // worth is published in ring-sized parts, so no slot is rewritten before it is published.
    const uint64_t first = seg_.h->write_seq.load(std::memory_order_relaxed);
    for (const CanFrame& f : frames) {
      if (f.error() || validate(f) != FrameError::kNone) {
        result = reject(Counter::kTxInvalidFrame, Status::kInvalidFrame);
        break;
      }
      if (f.fd() && !options_.fd) {
        result = reject(Counter::kTxFdNotEnabled, Status::kFdNotEnabled);
        break;
      }
      write_slot(f, first + sent);
      ++sent;
      if (sent % (kSlots / 2) == 0) publish_frames(first + sent);
    }
    if (sent % (kSlots / 2) != 0) publish_frames(first + sent);
    pthread_mutex_unlock(&seg_.h->lock);
    skip_own(first, sent);
    if (sent > 0) wake();
    note_cpu();
    stats_.add(Counter::kTxFrames, sent);
    return result;
  }

  Status receive(CanFrame& out, int64_t timeout_us) noexcept override {
    // Waiting (see begin_wait): spin while that can pay, else sleep on the futex; a frame that
    // does not pass the filters does not end the wait.
    Header* h = seg_.h;
    int64_t deadline = 0;    // CLOCK_MONOTONIC ns, computed when first needed
    int64_t wait_start = 0;  // when this call began to wait (0: it has not)
    int64_t spin_end = 0;    // spin until then (set at the start of the wait)
    for (;;) {
      uint64_t w = h->write_seq.load(std::memory_order_acquire);
      while (cursor_ < w) {
        const Status st = take(w, out);
        if (st != Status::kTimeout) {
          if (wait_start != 0) end_wait(wait_start, true);
          return st;
        }
        w = h->write_seq.load(std::memory_order_acquire);
      }
      if (timeout_us == 0) return Status::kTimeout;
      const int64_t now = clock_ns(CLOCK_MONOTONIC);
      if (deadline == 0) deadline = timeout_us < 0 ? INT64_MAX : now + timeout_us * 1000;
      if (now >= deadline) {
        if (wait_start != 0) end_wait(wait_start, false);
        return Status::kTimeout;
      }
      if (wait_start == 0) {
        wait_start = now;
        spin_end = begin_wait(now);
        stats_.add(Counter::kRxWaits);
      }
      if (now < spin_end && spin(w, std::min(spin_end, deadline))) {
        stats_.add(Counter::kRxSpinHits);
        continue;
      }
      spin_end = 0;  // spun out: sleep from now on
      // Sleep. Read the futex word before announcing ourselves and re-checking write_seq: an
      // append whose wake() sees us counted changes the word, so FUTEX_WAIT returns at once (no
      // lost wake-up); one whose wake() does not see us published before our re-check, which sees it.
      const uint32_t word = h->notify.load(std::memory_order_acquire);
      h->waiters.fetch_add(1, std::memory_order_seq_cst);
      if (h->write_seq.load(std::memory_order_seq_cst) != w) {
        h->waiters.fetch_sub(1, std::memory_order_relaxed);
        continue;
      }
      timespec rel{};
      const timespec* relp = nullptr;
      if (deadline != INT64_MAX) {
        const int64_t left = deadline - now;
        rel.tv_sec = static_cast<time_t>(left / 1'000'000'000);
        rel.tv_nsec = static_cast<long>(left % 1'000'000'000);
        relp = &rel;
      }
      stats_.add(Counter::kRxSleeps);
      const long rc = futex(&h->notify, FUTEX_WAIT, word, relp);
      const int err = errno;
      h->waiters.fetch_sub(1, std::memory_order_relaxed);
      if (rc != 0 && err == EINTR) {
        end_wait(wait_start, false);
        stats_.add(Counter::kRxInterrupted);
        return Status::kInterrupted;
      }
      // Woken, timed out (the loop re-checks the deadline), or EAGAIN (the word already moved).
    }
  }

  Status receive_burst(std::span<CanFrame> out, std::size_t& got) noexcept override {
    got = 0;
    const Header* h = seg_.h;
    uint64_t w = h->write_seq.load(std::memory_order_acquire);
    while (got < out.size()) {
      if (cursor_ >= w) {
        w = h->write_seq.load(std::memory_order_acquire);
        if (cursor_ >= w) break;
      }
      const Status st = take(w, out[got], /*publish_cursor=*/false);
      if (st == Status::kOk || st == Status::kErrorFrame) ++got;
    }
    // A holding reader publishes how far it has read once per burst, not per frame: senders read
    // that word on every send.
    if (holding_) seg_.h->held_cursor.store(cursor_, std::memory_order_release);
    return got > 0 ? Status::kOk : Status::kTimeout;
  }

  void set_filters(std::span<const CanFilter> filters) override {
    if (filters.size() > kMaxFilters)
      throw std::invalid_argument("simbus: " + std::to_string(filters.size()) + " filters, at most " +
                                  std::to_string(kMaxFilters));
    std::vector<CanFilter> norm;
    norm.reserve(filters.size());
    for (const CanFilter& f : filters) norm.push_back(normalize_filter(f));
    filters_ = std::move(norm);
    options_.filters.assign(filters.begin(), filters.end());
  }

  Status set_bus_time_us(int64_t t_us) noexcept override {
    seg_.h->bus_time_us.store(t_us, std::memory_order_release);
    return Status::kOk;
  }
  Status clear_bus_time() noexcept override { return set_bus_time_us(kNoBusTime); }

  void crash_holding_lock() noexcept {
    (void)lock();
    raise(SIGKILL);
  }
  [[nodiscard]] testing::Activity activity() const noexcept {
    const uint64_t w = seg_.h->activity[slot_index()].word.load(std::memory_order_relaxed);
    if (w == 0) return {};
    return {static_cast<int>(w >> 32), static_cast<int>(static_cast<uint32_t>(w)) - 1};
  }
  [[nodiscard]] uint64_t lock_recoveries() const noexcept {
    return seg_.h->lock_recoveries.load(std::memory_order_relaxed);
  }

  // Fault injection: this endpoint leaves or rejoins the bus; the others see an error frame.
  Status set_bus_off(bool off) noexcept {
    if (me_ >= 128) return Status::kUnsupported;
    if (off == is_bus_off()) return Status::kOk;
    const Status st = lock();
    if (st != Status::kOk) return st;
    const uint64_t bit = uint64_t{1} << (me_ % 64);
    std::atomic<uint64_t>& word = seg_.h->bus_off_mask[me_ / 64];
    if (off) {
      append(error_frame(kErrClassBusOff));
      word.fetch_or(bit, std::memory_order_seq_cst);
    } else {
      word.fetch_and(~bit, std::memory_order_seq_cst);
      append(error_frame(kErrClassRestarted));
    }
    pthread_mutex_unlock(&seg_.h->lock);
    wake();
    return Status::kOk;
  }

  // The medium model: stamps carry the end of each frame's transmission from now on.
  void set_bitrate(uint32_t bitrate, uint32_t data_bitrate) noexcept {
    if (lock() != Status::kOk) return;
    seg_.h->bitrate.store(bitrate, std::memory_order_relaxed);
    seg_.h->data_bitrate.store(data_bitrate, std::memory_order_relaxed);
    seg_.h->busy_until_ns.store(0, std::memory_order_relaxed);
    pthread_mutex_unlock(&seg_.h->lock);
  }
  [[nodiscard]] uint64_t frames_delayed() const noexcept {
    return seg_.h->frames_delayed.load(std::memory_order_relaxed);
  }

 private:
  // --- Waiting: spin bounds and the published activity (SpinPolicy::kAdaptive) ---------------

  // Called when a receive() call starts to wait: publishes "waiting" and returns until when to spin
  // (<= now: do not spin).
  int64_t begin_wait(int64_t now) noexcept {
    // Every endpoint that waits publishes its activity (whatever its own spin bound), so that
    // its peers can decide; endpoints that only poll (a recorder) never appear.
    const int cpu = sched_getcpu();
    if (!tracked_) {
      tracked_ = true;
      seg_.h->tracked.fetch_or(uint64_t{1} << slot_index(), std::memory_order_relaxed);
    }
    publish(kPhaseWaiting, cpu);
    if (options_.spin_us == 0) return 0;
    const int64_t cap = int64_t{options_.spin_us} * 1000;
    if (options_.spin_policy == SpinPolicy::kFixed) {
      stats_.add(Counter::kRxSpins);
      return now + cap;
    }
    peer_ = find_running_peer(cpu);
    if (peer_ < 0) return 0;
    stats_.add(Counter::kRxSpins);
    // About twice the recent waits: long enough for the peer's usual compute time, short enough
    // that a peer that was preempted costs little.
    return now + std::clamp<int64_t>(2 * wait_ewma_ns_ + kMinSpinNs, kMinSpinNs, cap);
  }

  // Called when a receive() call that waited returns: publishes "running" and learns how long
  // waits last (frame: a frame ended the wait).
  void end_wait(int64_t wait_start, bool frame) noexcept {
    if (!tracked_) return;
    publish(kPhaseRunning, sched_getcpu());
    if (!frame) return;
    const int64_t cap = int64_t{options_.spin_us} * 1000;
    const int64_t waited = std::min(clock_ns(CLOCK_MONOTONIC) - wait_start, cap);
    wait_ewma_ns_ += (waited - wait_ewma_ns_) / 8;
  }

  // Busy-waits for write_seq to move past w until `until`; false if it did not. Under kAdaptive it
  // also stops as soon as the peer it spins for waits itself or runs on this endpoint's CPU.
  bool spin(uint64_t w, int64_t until) noexcept {
    const Header* h = seg_.h;
    const bool adaptive = options_.spin_policy == SpinPolicy::kAdaptive;
    for (unsigned i = 1;; ++i) {
      if (h->write_seq.load(std::memory_order_acquire) != w) return true;
      cpu_relax();
      if ((i & 15) != 0) continue;
      if (clock_ns(CLOCK_MONOTONIC) >= until) return false;
      if (adaptive && !running_elsewhere(peer_, sched_getcpu())) return false;
    }
  }

  [[nodiscard]] std::size_t slot_index() const noexcept { return me_ % kTrackedEndpoints; }

  void publish(uint32_t phase, int cpu) noexcept {
    const uint64_t word = uint64_t{phase} << 32 | static_cast<uint32_t>(cpu + 1);
    if (word == published_) return;
    published_ = word;
    seg_.h->activity[slot_index()].word.store(word, std::memory_order_relaxed);
  }

  // On send: a running endpoint that moved to another CPU says so (its peers' spins depend on it).
  void note_cpu() noexcept {
    if (!tracked_) return;
    const int cpu = sched_getcpu();
    if (static_cast<uint32_t>(cpu + 1) != static_cast<uint32_t>(published_)) publish(kPhaseRunning, cpu);
  }

  [[nodiscard]] bool running_elsewhere(int slot, int cpu) const noexcept {
    if (slot < 0) return false;
    const uint64_t word =
        seg_.h->activity[static_cast<std::size_t>(slot)].word.load(std::memory_order_relaxed);
    return word >> 32 == kPhaseRunning && static_cast<uint32_t>(word) != static_cast<uint32_t>(cpu + 1) &&
           static_cast<uint32_t>(word) != 0;
  }

  // Another tracked endpoint that is running on another CPU than `cpu`; -1 if none.
  [[nodiscard]] int find_running_peer(int cpu) const noexcept {
    uint64_t mask = seg_.h->tracked.load(std::memory_order_relaxed) & ~(uint64_t{1} << slot_index());
    while (mask != 0) {
      const int i = __builtin_ctzll(mask);
      mask &= mask - 1;
      if (running_elsewhere(i, cpu)) return i;
    }
    return -1;
  }

  void untrack() noexcept {
    if (!tracked_) return;
    seg_.h->activity[slot_index()].word.store(0, std::memory_order_relaxed);
    seg_.h->tracked.fetch_and(~(uint64_t{1} << slot_index()), std::memory_order_relaxed);
  }

  Status reject(Counter c, Status s) noexcept {
    stats_.add(c);
    return s;
  }

  [[nodiscard]] bool is_bus_off() const noexcept {
    return me_ < 128 && (seg_.h->bus_off_mask[me_ / 64].load(std::memory_order_relaxed) &
                         (uint64_t{1} << (me_ % 64))) != 0;
  }

  // An error frame as a CAN controller reports it (error_event.hpp): class bits in the identifier.
  static CanFrame error_frame(uint32_t classes) noexcept {
    CanFrame e;
    e.id = classes;
    e.flags = CanFrame::kError;
    e.len = 8;
    return e;
  }

  // --- The hold (BusOptions::hold_senders) ----------------------------------------------------

  // Before appending n frames: while a holding reader exists and they would leave it fewer than
  // kHoldMargin free slots, wait for it to read (polling; it registers no futex wake-up), at most
  // kSimbusHoldTimeoutUs, after which the hold is released for every sender. One relaxed load when
  // there is no holder.
  void hold_for_reader(std::size_t n) noexcept {
    Header* h = seg_.h;
    if (h->holder.load(std::memory_order_relaxed) == 0) return;
    const uint64_t need = std::min<uint64_t>(n, kSlots / 2);
    int64_t deadline = 0;
    for (;;) {
      const uint64_t holder = h->holder.load(std::memory_order_acquire);
      if (holder == 0 || holder == me_ + 1) return;
      const uint64_t read = h->held_cursor.load(std::memory_order_acquire);
      const uint64_t w = h->write_seq.load(std::memory_order_acquire);
      if (w + need + kHoldMargin <= read + kSlots) return;
      const int64_t now = clock_ns(CLOCK_MONOTONIC);
      if (deadline == 0) {
        deadline = now + kSimbusHoldTimeoutUs * 1000;
        stats_.add(Counter::kTxHeld);
      } else if (now >= deadline) {
        uint64_t expected = holder;
        (void)h->holder.compare_exchange_strong(expected, 0, std::memory_order_acq_rel);
        stats_.add(Counter::kTxHoldTimeouts);
        return;
      }
      const timespec ts{0, kHoldPollNs};
      nanosleep(&ts, nullptr);
    }
  }

  void release_hold() noexcept {
    if (!holding_) return;
    uint64_t mine = me_ + 1;
    (void)seg_.h->holder.compare_exchange_strong(mine, 0, std::memory_order_acq_rel);
    holding_ = false;
  }

  Status lock() noexcept {
    const int rc = pthread_mutex_lock(&seg_.h->lock);
    if (rc == 0) return Status::kOk;
    if (rc == EOWNERDEAD) {
      // The previous owner died inside append(). write_seq is advanced last, so a half-written slot
      // is not published and is simply overwritten by the next append; readers that were reading
      // that slot as an old frame see seq == 0 and count an overrun. The dead owner may have
      // published a frame without waking the sleepers: wake them now.
      pthread_mutex_consistent(&seg_.h->lock);
      seg_.h->lock_recoveries.fetch_add(1, std::memory_order_relaxed);
      stats_.add(Counter::kLockRecovered);
      seg_.h->notify.fetch_add(1, std::memory_order_seq_cst);
      futex(&seg_.h->notify, FUTEX_WAKE, INT_MAX, nullptr);
      return Status::kOk;
    }
    last_errno_ = rc;
    if (rc == ENOTRECOVERABLE) return reject(Counter::kBusBroken, Status::kBusBroken);
    return reject(Counter::kTxIoError, Status::kIoError);
  }

  // After this endpoint appended frames [first, first + n): a reader that had read everything
  // before them need not read its own frames back only to drop them (take() would).
  void skip_own(uint64_t first, uint64_t n) noexcept {
    if (options_.receive_own || cursor_ != first || n == 0) return;
    cursor_ = first + n;
    if (holding_) seg_.h->held_cursor.store(cursor_, std::memory_order_release);
  }

  // Called with the lock held: writes frame number write_seq and publishes it.
  void append(const CanFrame& f) noexcept {
    const uint64_t s = seg_.h->write_seq.load(std::memory_order_relaxed);
    write_slot(f, s);
    publish_frames(s + 1);
  }

  // Called with the lock held: writes frame number s (>= write_seq) into its slot without
  // publishing it; readers see it once publish_frames() moves write_seq past it.
  void write_slot(const CanFrame& f, uint64_t s) noexcept {
    Header* h = seg_.h;
    Slot& slot = seg_.slots[s & (kSlots - 1)];
    const int64_t bus_time = h->bus_time_us.load(std::memory_order_acquire);
    int64_t ts = bus_time != kNoBusTime ? bus_time : clock_us(CLOCK_REALTIME);
    // Medium model: a FIFO wire at the configured bit rate. A frame starts when it is sent or when
    // the frame before it has left the wire, whichever is later, and is stamped with the end of
    // its transmission, so frames queued behind a flood arrive later (docs/faults.md).
    if (const uint32_t br = h->bitrate.load(std::memory_order_relaxed); br != 0 && !f.error()) {
      const int64_t sent_ns = ts * 1000;
      const int64_t busy = h->busy_until_ns.load(std::memory_order_relaxed);
      const int64_t start = std::max(sent_ns, busy);
      const int64_t end = start + frame_time_ns(f, br, h->data_bitrate.load(std::memory_order_relaxed));
      h->busy_until_ns.store(end, std::memory_order_relaxed);
      if (start > sent_ns) h->frames_delayed.fetch_add(1, std::memory_order_relaxed);
      ts = (end + 999) / 1000;
    }
    slot.seq.store(0, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    slot.head.store(uint64_t{f.id} | uint64_t{f.flags} << 32 | uint64_t{f.len} << 40,
                    std::memory_order_relaxed);
    slot.sender.store(me_, std::memory_order_relaxed);
    slot.timestamp_us.store(ts, std::memory_order_relaxed);
    const std::size_t words = (f.len + 7U) / 8U;
    for (std::size_t i = 0; i < words; ++i) {
      uint64_t v = 0;
      std::memcpy(&v, f.data.data() + 8 * i, 8);
      slot.data[i].store(v, std::memory_order_relaxed);
    }
    slot.seq.store(s + 1, std::memory_order_release);
  }

  // Called with the lock held: publishes every frame written below `end` (one store of write_seq
  // for a whole burst: the line readers spin on moves once).
  void publish_frames(uint64_t end) noexcept { seg_.h->write_seq.store(end, std::memory_order_seq_cst); }

  void wake() noexcept {
    // Pairs with the waiter's read of `notify`, fetch_add(waiters) and re-check of write_seq (all
    // seq_cst or acquire): either the waiter sees the new frames and does not sleep, or this sees
    // the waiter and moves the futex word, so a FUTEX_WAIT still to come returns at once and one
    // under way is woken. No sleeper: no write to the shared line beyond write_seq, no syscall.
    if (seg_.h->waiters.load(std::memory_order_seq_cst) != 0) {
      seg_.h->notify.fetch_add(1, std::memory_order_seq_cst);
      futex(&seg_.h->notify, FUTEX_WAKE, INT_MAX, nullptr);
      stats_.add(Counter::kTxWakeups);
    }
  }

  // Consumes frame number cursor_ (< w). Returns kOk/kErrorFrame with `out` filled, or kTimeout if
  // the frame is not for this endpoint (or was lost to an overrun): the caller goes on.
  Status take(uint64_t w, CanFrame& out, bool publish_cursor = true) noexcept {
    if (w - cursor_ > kSlots) {
      overrun(w);
      return Status::kTimeout;
    }
    const Slot& slot = seg_.slots[cursor_ & (kSlots - 1)];
    const uint64_t v1 = slot.seq.load(std::memory_order_acquire);
    if (v1 != cursor_ + 1) {
      overrun(seg_.h->write_seq.load(std::memory_order_acquire));
      return Status::kTimeout;
    }
    const uint64_t head = slot.head.load(std::memory_order_relaxed);
    const uint64_t sender = slot.sender.load(std::memory_order_relaxed);
    out.id = static_cast<uint32_t>(head);
    out.flags = static_cast<uint8_t>(head >> 32);
    out.len = static_cast<uint8_t>(std::min<uint64_t>((head >> 40) & 0xFF, CanFrame::kMaxFdLen));
    out.timestamp_us = slot.timestamp_us.load(std::memory_order_relaxed);
    const std::size_t words = (out.len + 7U) / 8U;
    for (std::size_t i = 0; i < words; ++i) {
      const uint64_t v = slot.data[i].load(std::memory_order_relaxed);
      std::memcpy(out.data.data() + 8 * i, &v, 8);
    }
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.seq.load(std::memory_order_relaxed) != v1) {  // overwritten while we copied
      overrun(seg_.h->write_seq.load(std::memory_order_acquire));
      return Status::kTimeout;
    }
    ++cursor_;
    if (holding_ && publish_cursor) seg_.h->held_cursor.store(cursor_, std::memory_order_release);
    if (sender == me_ && !options_.receive_own) return Status::kTimeout;
    if (is_bus_off()) return Status::kTimeout;  // a bus-off controller takes no part in the bus
    if (out.error()) {
      if (!options_.error_frames) return Status::kTimeout;
      stats_.add(Counter::kRxErrorFrames);
      count_error_event(to_error_event(out), stats_);
      return Status::kErrorFrame;
    }
    if (!filters_accept(filters_, out)) return Status::kTimeout;
    if (validate(out) != FrameError::kNone) return reject(Counter::kRxInvalidFrame, Status::kTimeout);
    if (out.fd() && !options_.fd) return reject(Counter::kRxFdOnClassic, Status::kTimeout);
    stats_.add(Counter::kRxFrames);
    return Status::kOk;
  }

  // This endpoint fell behind by more than the ring: skip to a frame still in the ring and count
  // every frame skipped (like a socket receive queue overflow).
  void overrun(uint64_t w) noexcept {
    uint64_t next = w > kSlots - kOverrunSlack ? w - (kSlots - kOverrunSlack) : 0;
    if (next <= cursor_) next = cursor_ + 1;  // the slot under the cursor is being rewritten
    stats_.add(Counter::kRxOverrun, next - cursor_);
    cursor_ = next;
    if (holding_) seg_.h->held_cursor.store(cursor_, std::memory_order_release);
  }

  static constexpr int64_t kMinSpinNs = 2000;

  Segment seg_;
  std::string path_;
  int attachment_ = -1;
  uint64_t me_ = 0;
  uint64_t cursor_ = 0;
  bool holding_ = false;  // this endpoint is the bus's holding reader
  std::vector<CanFilter> filters_;
  // Adaptive spin (see begin_wait).
  bool tracked_ = false;      // has waited with kAdaptive: publishes its activity
  uint64_t published_ = 0;    // the activity word last stored
  int peer_ = -1;             // activity slot of the peer this wait spins for
  int64_t wait_ewma_ns_ = 0;  // recent waits that a frame ended, capped at spin_us
};

}  // namespace

void validate_simbus_name(std::string_view name) {
  check_name("simbus name", name);
}

std::string simbus_path(std::string_view name) {
  validate_simbus_name(name);
  return "/dev/shm/hil-simbus." + std::to_string(getuid()) + "." + scope() + "." + std::string(name);
}

void simbus_create(std::string_view name) {
  create_segment(simbus_path(name), /*replace=*/true);
}

bool simbus_destroy(std::string_view name) {
  const std::string path = simbus_path(name);
  if (unlink(path.c_str()) == 0) return true;
  if (errno == ENOENT) return false;
  throw std::runtime_error("simbus: cannot remove " + path + ": " + errno_text(errno));
}

SimbusOwner::SimbusOwner(std::string name) : name_(std::move(name)) {
  path_ = simbus_path(name_);
  (void)simbus_reclaim_stale();
  create_segment(path_, /*replace=*/true);
  // The owner is attached for its lifetime: the bus lives while the owner does, whoever else
  // comes and goes.
  const int fd = open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("simbus: cannot open " + path_ + ": " + errno_text(errno));
  Segment seg;
  try {
    seg = map_fd(fd, path_);
  } catch (...) {
    close(fd);
    throw;
  }
  close(fd);
  header_ = seg.h;
  size_ = seg.size;
  slot_ = attach(seg.h);
}

SimbusOwner::~SimbusOwner() {
  if (header_ != nullptr) {
    detach(static_cast<Header*>(header_), slot_);
    munmap(header_, size_);
  }
  if (!unlinked_) {
    try {
      simbus_destroy(name_);
    } catch (...) {  // a destructor must not throw; the name is gone or unreachable either way
    }
  }
}

std::vector<int> SimbusOwner::attached_pids() const {
  std::vector<int> out;
  if (header_ == nullptr) return out;
  for (const auto& a : static_cast<const Header*>(header_)->attached)
    if (slot_alive(a)) out.push_back(a.pid.load(std::memory_order_relaxed));
  return out;
}

void SimbusOwner::unlink() {
  if (unlinked_) return;
  unlinked_ = true;
  (void)::unlink(path_.c_str());
}

int simbus_reclaim_stale() noexcept {
  const std::string prefix = "hil-simbus." + std::to_string(getuid()) + ".";
  DIR* d = ::opendir("/dev/shm");
  if (d == nullptr) return 0;
  int reclaimed = 0;
  const int64_t now = clock_ns(CLOCK_REALTIME);
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n.rfind(prefix, 0) != 0) continue;
    const std::string path = "/dev/shm/" + n;
    // A half-made segment of a creator that died: "<path>.new.<pid>.<k>".
    if (const auto at = n.find(".new."); at != std::string::npos) {
      const int pid = std::atoi(n.c_str() + at + 5);
      uint64_t start = 0;
      bool zombie = false;
      if (pid > 0 && (!process_start_time(pid, start, zombie) || zombie) && ::unlink(path.c_str()) == 0)
        ++reclaimed;
      continue;
    }
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) continue;
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) ||
        static_cast<std::size_t>(st.st_size) != segment_size()) {
      ::close(fd);
      continue;  // another layout version, or not a segment: not ours to judge
    }
    void* p = ::mmap(nullptr, sizeof(Header), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    ::close(fd);
    if (p == MAP_FAILED) continue;
    const auto* h = static_cast<const Header*>(p);
    if (h->magic == kMagic && h->version == kLayoutVersion && !any_attached_alive(h)) {
      // Everyone who used it is gone; a segment nobody has attached to yet is left alone for a minute
      // (its creator is about to).
      const bool used = h->attachments_ever.load(std::memory_order_relaxed) > 0;
      const bool old = now - h->created_unix_ns.load(std::memory_order_relaxed) > 60'000'000'000LL;
      struct stat again {};
      if ((used || old) && ::stat(path.c_str(), &again) == 0 && again.st_ino == st.st_ino &&
          again.st_dev == st.st_dev && ::unlink(path.c_str()) == 0)
        ++reclaimed;
    }
    ::munmap(p, sizeof(Header));
  }
  ::closedir(d);
  return reclaimed;
}

namespace {
void (*g_after_attach)() = nullptr;
}  // namespace

std::unique_ptr<Transport> open_simbus(std::string_view name, const BusOptions& options) {
  // Validate everything before a segment may be created, so a bad option leaves nothing behind.
  if (options.spin_us < 0) throw std::invalid_argument("simbus: spin_us must be >= 0");
  if (options.filters.size() > kMaxFilters)
    throw std::invalid_argument("simbus: " + std::to_string(options.filters.size()) + " filters, at most " +
                                std::to_string(kMaxFilters));
  for (const CanFilter& f : options.filters) (void)normalize_filter(f);
  const std::string path = simbus_path(name);
  for (int attempt = 0;; ++attempt) {
    auto bus = std::make_unique<Simbus>(name, options, open_segment(path), path);
    if (g_after_attach != nullptr) g_after_attach();
    // The last user of the segment may have unlinked it between our open and our attach: then this
    // endpoint would be alone on a bus nobody else can find. Open again (a fresh bus). A segment
    // that lost its name while others are attached is kept: its owner unlinks the name once every
    // process it waits for is attached (SimbusOwner::unlink), which may be right after our attach.
    if (bus->still_named() || bus->shared() || attempt >= 3) return bus;
  }
}

namespace testing {
void set_after_attach_hook(void (*hook)()) noexcept {
  g_after_attach = hook;
}
void crash_while_holding_lock(Transport& t) noexcept {
  if (auto* s = dynamic_cast<Simbus*>(&t)) s->crash_holding_lock();
}
}  // namespace testing

Status simbus_set_bus_off(Transport& t, bool bus_off) noexcept {
  auto* s = dynamic_cast<Simbus*>(&t);
  return s != nullptr ? s->set_bus_off(bus_off) : Status::kUnsupported;
}

void simbus_set_bitrate(std::string_view name, uint32_t bitrate, uint32_t data_bitrate) {
  if (bitrate != 0 && (bitrate < 10'000 || bitrate > 16'000'000))
    throw std::invalid_argument("simbus: bitrate must be 0 (no model) or in [10000, 16000000] bit/s");
  if (data_bitrate != 0 && (data_bitrate < bitrate || data_bitrate > 16'000'000))
    throw std::invalid_argument("simbus: data bitrate must be 0 or in [bitrate, 16000000] bit/s");
  const auto t = open_simbus(name, BusOptions{});
  static_cast<Simbus&>(*t).set_bitrate(bitrate, data_bitrate);
}

uint64_t simbus_frames_delayed(const Transport& t) noexcept {
  const auto* s = dynamic_cast<const Simbus*>(&t);
  return s != nullptr ? s->frames_delayed() : 0;
}

namespace testing {
Activity activity(const Transport& t) noexcept {
  const auto* s = dynamic_cast<const Simbus*>(&t);
  return s != nullptr ? s->activity() : Activity{};
}
uint64_t lock_recoveries(const Transport& t) noexcept {
  const auto* s = dynamic_cast<const Simbus*>(&t);
  return s != nullptr ? s->lock_recoveries() : 0;
}
}  // namespace testing

}  // namespace hil::bus
