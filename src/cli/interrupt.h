#pragma once
// Ctrl-C (SIGINT) and SIGTERM: stop at once, leave no partial output (docs/cli.md, "Interrupting").
//
// The work of every command is computation on memory until it writes its outputs, and each output
// is written atomically (a temporary beside it, renamed into place: keypose::write_file_atomic).
// So the one thing a signal must not cut is a write: between the temporary's creation and its
// rename, or between the outputs of one run that belong together. The handler therefore ends the
// process at once, wherever the computation is (no cancellation points to wait for, a 78-second
// t-SNE stops as fast as a read), unless an OutputSection is open; then the end is deferred until
// the last open section closes, and that section's end finishes the process instead of returning.
//
// The process ends by the signal itself (the default action re-raised after the clean-up), not by
// exit(): the shell reports 128 + 2 = 130 for SIGINT (143 for SIGTERM) and, as it should, a script
// that loops over files stops at the first Ctrl-C instead of going on with the next file.
//
// The state is process-wide by nature (a signal handler has nowhere else to look): one atomic word,
// lock-free, so that the handler may read and change it.

#include <iosfwd>

namespace keypose::cli {

/// Installs the handler for SIGINT and SIGTERM (the keypose executable's main() calls it once,
/// before run()); a signal that is ignored when keypose starts (nohup, a background job of a
/// script) stays ignored. out is the standard output stream: a section flushes it before it
/// closes, so that what the command printed is whole when the process ends. stderr_is_terminal:
/// the progress line is cleared before the end. Not called by run(): a program that embeds the
/// CLI keeps its own signal policy, and sections are then plain counters.
void install_interrupt_handler(std::ostream& out, bool stderr_is_terminal) noexcept;

/// While an OutputSection lives, a SIGINT or SIGTERM is held back; the process ends when the last
/// open section closes. A section opened after the signal came does not run its writes: its
/// constructor waits for the sections already open to close, which ends the process (or ends the
/// process itself when none is open). A second signal while held back ends the process at once
/// (for a write that blocks, such as an output FIFO nobody reads). Sections nest and may be open on
/// several threads at once (batch workers).
class OutputSection {
 public:
  OutputSection() noexcept;
  ~OutputSection();
  OutputSection(const OutputSection&) = delete;
  OutputSection& operator=(const OutputSection&) = delete;
  OutputSection(OutputSection&&) = delete;
  OutputSection& operator=(OutputSection&&) = delete;
};

/// The signal that arrived (SIGINT, SIGTERM), 0 when none: for tests, and for code that wants to
/// know without ending.
int pending_interrupt() noexcept;

}  // namespace keypose::cli
