// SIGINT / SIGTERM: end at once, or after the open output sections (interrupt.h).
//
// Everything the handler touches is async-signal-safe: lock-free atomics, write(2), signal(2),
// pthread_sigmask(3), raise(3), _exit(2).

#include "interrupt.h"

#include <atomic>
#include <csignal>
#include <cstdint>
#include <ostream>

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

namespace keypose::cli {

namespace {

// One word: the number of open sections, and a bit set once a signal came. A single atomic
// makes "the last section closes after the signal" and "the signal comes after the last section
// closed" two orders of one variable, so exactly one of the handler and the last section ends
// the process.
constexpr std::uint32_t kPending = std::uint32_t{1} << 31;
constexpr std::uint32_t kCountMask = kPending - 1;

// NOLINTBEGIN(cppcoreguidelines-avoid-non-const-global-variables): a signal handler's state
std::atomic<std::uint32_t> g_state{0};
std::atomic<int> g_signal{0};               // the signal that came, 0 before
std::atomic<bool> g_clear_line{false};      // stderr is a terminal: clear the progress line
std::atomic<std::ostream*> g_out{nullptr};  // flushed when a section ends the process
// NOLINTEND(cppcoreguidelines-avoid-non-const-global-variables)

static_assert(std::atomic<std::uint32_t>::is_always_lock_free && std::atomic<int>::is_always_lock_free &&
              std::atomic<bool>::is_always_lock_free);

// Ends the process by sig with its default action, so that the parent sees a death by that
// signal (a shell reports 128 + sig). Safe in the handler.
[[noreturn]] void end_by_signal(int sig) noexcept {
  if (g_clear_line.load()) {
    constexpr char kClear[] = "\r\033[K";  // the progress line, if any, is not left half drawn
    if (::write(STDERR_FILENO, kClear, sizeof kClear - 1) < 0) {
      // nothing to do: the process ends either way
    }
  }
  std::signal(sig, SIG_DFL);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);  // inside the handler sig is blocked
  std::raise(sig);
  ::_exit(128 + sig);  // not reached: the default action of SIGINT and SIGTERM ends the process
}

void on_interrupt(int sig) {
  if (g_signal.exchange(sig) != 0) end_by_signal(sig);  // a second signal: at once
  const std::uint32_t before = g_state.fetch_or(kPending);
  if ((before & kCountMask) == 0) end_by_signal(sig);
  // Sections are open: the last one to close ends the process.
}

// Called outside the handler: the output stream may be flushed here, so that what a section
// printed is whole.
[[noreturn]] void end_from_section() {
  if (std::ostream* out = g_out.load()) out->flush();
  end_by_signal(g_signal.load());
}

void install(int sig) noexcept {
  struct sigaction old{};
  if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN)
    return;  // nohup, `cmd &`: keep it ignored
  struct sigaction action{};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(sig, &action, nullptr);
}

}  // namespace

void install_interrupt_handler(std::ostream& out, bool stderr_is_terminal) noexcept {
  g_out.store(&out);
  g_clear_line.store(stderr_is_terminal);
  install(SIGINT);
  install(SIGTERM);
}

OutputSection::OutputSection() noexcept {
  const std::uint32_t before = g_state.fetch_add(1);
  if ((before & kPending) == 0) return;
  // The signal came before this section: its writes must not start. Close it again; the last
  // section to close ends the process, which may be this one.
  if ((g_state.fetch_sub(1) & kCountMask) == 1) end_from_section();
  for (;;) ::pause();  // another thread's section ends the process when it closes
}

OutputSection::~OutputSection() {
  // What the section printed goes out while the signal is still held back: a signal right after
  // the section then finds nothing half printed in the stream's buffer.
  if (std::ostream* out = g_out.load()) out->flush();
  const std::uint32_t before = g_state.fetch_sub(1);
  if ((before & kPending) != 0 && (before & kCountMask) == 1) end_from_section();
}

int pending_interrupt() noexcept { return g_signal.load(); }

}  // namespace keypose::cli
