#include "output_files.hpp"

#include <ssmkit/core/error.hpp>

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ssmkit::cli {

namespace fs = std::filesystem;

namespace {

std::string system_reason(int error) { return std::error_code(error, std::generic_category()).message(); }

/// A file descriptor closed on scope exit; the temporary file is removed unless released.
class TemporaryFile {
 public:
  explicit TemporaryFile(const fs::path& target) {
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::string hidden(".");  // appended, not "." + name: GCC 12 warns falsely (-Wrestrict) on that
    hidden += target.filename().string();
    hidden += ".tmp-XXXXXX";
    name_ = (folder / hidden).string();
    fd_ = mkstemp(name_.data());
    if (fd_ < 0)
      throw Error("output file", target.string(),
                  "a writable folder (cannot create a temporary file in " + folder.string() + ": " +
                      system_reason(errno) + ")");
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) close(fd_);
    if (!name_.empty()) unlink(name_.c_str());
  }
  int fd() const { return fd_; }
  const std::string& name() const { return name_; }
  /// Closes the descriptor; returns its error (0 on success).
  int close_now() {
    const int rc = close(fd_);
    fd_ = -1;
    return rc == 0 ? 0 : errno;
  }
  void release() { name_.clear(); }

 private:
  std::string name_;
  int fd_ = -1;
};

std::atomic<int> received_signal{0};

extern "C" void on_interrupt(int signal) { received_signal.store(signal); }

}  // namespace

void check_output_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("output folder", dir.string(), "a folder that can be created (" + ec.message() + ")");
  if (!fs::is_directory(dir)) throw Error("output folder", dir.string(), "a folder (it exists and is not one)");
  // access(W_OK) is not enough (root, read-only mounts, ACLs): create and remove a real file.
  const fs::path probe = dir / ".ssmkit-write-test-XXXXXX";
  std::string name = probe.string();
  const int fd = mkstemp(name.data());
  if (fd < 0) throw Error("output folder", dir.string(), "a writable folder (" + system_reason(errno) + ")");
  close(fd);
  unlink(name.c_str());
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  TemporaryFile file(path);
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(file.fd(), data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error("output file", path.string(), "a file that can be written (" + system_reason(errno) + ")");
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  // Permissions as a plain ofstream would give (mkstemp creates 0600).
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(file.fd(), 0666 & ~mask);
  if (fsync(file.fd()) != 0 && errno != EINVAL)
    throw Error("output file", path.string(), "a file that reaches the disk (" + system_reason(errno) + ")");
  if (const int error = file.close_now(); error != 0)
    throw Error("output file", path.string(), "a file that can be written (" + system_reason(error) + ")");
  if (std::rename(file.name().c_str(), path.c_str()) != 0)
    throw Error("output file", path.string(), "a path the finished file can be renamed to (" + system_reason(errno) + ")");
  file.release();
}

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  std::ostringstream text;
  write(text);
  write_file_atomically(path, text.view());
}

void write_file_via_temporary(const fs::path& path, const std::function<void(const fs::path& temporary)>& write) {
  TemporaryFile file(path);
  if (const int error = file.close_now(); error != 0)
    throw Error("output file", path.string(), "a file that can be written (" + system_reason(error) + ")");
  write(file.name());
  const int fd = open(file.name().c_str(), O_RDONLY);
  if (fd >= 0) {
    fsync(fd);
    close(fd);
  }
  const mode_t mask = umask(0);
  umask(mask);
  chmod(file.name().c_str(), 0666 & ~mask);
  if (std::rename(file.name().c_str(), path.c_str()) != 0)
    throw Error("output file", path.string(), "a path the finished file can be renamed to (" + system_reason(errno) + ")");
  file.release();
}

void install_interrupt_handlers() {
  received_signal.store(0);
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  // SA_RESETHAND: a second Ctrl-C ends the process at once; SA_RESTART: no EINTR in the solvers.
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  for (int signal : {SIGINT, SIGTERM}) {
    struct sigaction previous {};
    sigaction(signal, nullptr, &previous);
    if (previous.sa_handler != SIG_IGN) sigaction(signal, &action, nullptr);
  }
}

int interrupt_signal() { return received_signal.load(); }

void OutputRecord::write(const std::string& name, std::string_view content) {
  write_file_atomically(folder_ / name, content);
  add(name);
}

void OutputRecord::write(const std::string& name, const std::function<void(std::ostream&)>& write) {
  write_file_atomically(folder_ / name, write);
  add(name);
}

void OutputRecord::write_via_temporary(const std::string& name, const std::function<void(const fs::path&)>& write) {
  write_file_via_temporary(folder_ / name, write);
  add(name);
}

void OutputRecord::write_csv(const std::string& name, const std::string& header, const std::vector<std::vector<double>>& rows) {
  write(name, [&](std::ostream& out) {
    out << header << '\n';
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) out << (i ? "," : "") << fmt::format("{:.12g}", r[i]);
      out << '\n';
    }
  });
}

void OutputRecord::add(const std::string& name) {
  for (const auto& f : files_)
    if (f == name) return;  // rewritten (a table growing stage by stage): listed once
  files_.push_back(name);
}

void OutputRecord::checkpoint(const std::string& next_stage) const {
  const int signal = interrupt_signal();
  if (signal == 0) return;
  std::string message = std::string(signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "signal " + std::to_string(signal)) +
                        " received; stopped before " + next_stage + ". ";
  if (files_.empty()) {
    message += "No results file was finished in " + folder_.string() + ".";
  } else {
    message += "Finished and kept in " + folder_.string() + ": ";
    for (std::size_t i = 0; i < files_.size(); ++i) message += (i ? ", " : "") + files_[i];
    message += ".";
  }
  throw Interrupted(signal, message);
}

}  // namespace ssmkit::cli
