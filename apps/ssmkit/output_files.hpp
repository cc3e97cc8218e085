// Results files of the command-line tool, so that nothing finished is lost:
//  * check_output_folder(dir) before any computation: the folder is created and a file is
//    created and removed in it, so an unwritable --out fails in milliseconds, not after the run;
//  * write_file_atomically(path, content): the content goes to a temporary file in the same
//    folder, is flushed to disk, then renamed over path, so a reader (or a crash, or Ctrl-C)
//    sees either the old file or the whole new one, never a truncated one;
//  * OutputRecord + interruption: SIGINT/SIGTERM only set a flag (install_interrupt_handlers);
//    a command calls record.checkpoint("stage") between stages, which throws Interrupted when a
//    signal arrived. main() then prints which files were finished (they are kept) and exits
//    128 + signal. A second signal ends the process at once (the default action).
// Every failure is an ssmkit::Error naming the file or folder and the system's reason.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ssmkit::cli {

/// Creates `dir` (with parents) and checks that files can be created in it. Throws
/// ssmkit::Error("output folder", dir, ...) with the reason otherwise.
void check_output_folder(const std::filesystem::path& dir);

/// Writes `content` to `path` atomically (temporary file in path's folder, fsync, rename).
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// The same with the content produced by `write` into a stream (for large tables: no second
/// copy of the text in memory is needed by the caller).
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// For writers that only take a path (e.g. fem::write_vtu): `write(temporary)` writes a
/// temporary file in path's folder, which is then flushed and renamed over path.
void write_file_via_temporary(const std::filesystem::path& path,
                              const std::function<void(const std::filesystem::path& temporary)>& write);

/// SIGINT and SIGTERM set a flag instead of ending the process (first signal only; a signal
/// the process was started ignoring, like SIGINT of a background job, stays ignored).
void install_interrupt_handlers();

/// The signal received since install_interrupt_handlers() (0: none).
int interrupt_signal();

/// Thrown by OutputRecord::checkpoint after SIGINT/SIGTERM; what() says where and what was kept.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& message) : std::runtime_error(message), signal_(signal) {}
  [[nodiscard]] int signal() const { return signal_; }

 private:
  int signal_;
};

/// The files a command has finished, in order, and its interruption points.
class OutputRecord {
 public:
  explicit OutputRecord(std::filesystem::path folder) : folder_(std::move(folder)) {}
  const std::filesystem::path& folder() const { return folder_; }
  /// folder / name, written atomically and recorded.
  void write(const std::string& name, std::string_view content);
  void write(const std::string& name, const std::function<void(std::ostream&)>& write);
  void write_via_temporary(const std::string& name, const std::function<void(const std::filesystem::path&)>& write);
  /// folder / name as a CSV table: the header line, then each row's values (12 significant digits), comma-separated.
  void write_csv(const std::string& name, const std::string& header, const std::vector<std::vector<double>>& rows);
  /// Records a file finished by someone else (e.g. a plot script).
  void add(const std::string& name);
  const std::vector<std::string>& files() const { return files_; }
  /// Throws Interrupted when a signal arrived; `next_stage` is what would have run next.
  void checkpoint(const std::string& next_stage) const;

 private:
  std::filesystem::path folder_;
  std::vector<std::string> files_;
};

}  // namespace ssmkit::cli
