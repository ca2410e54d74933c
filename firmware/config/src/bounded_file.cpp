#include "usv/fw/bounded_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace usv::fw {
namespace {

const char* type_text(mode_t mode) noexcept {
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISFIFO(mode)) return "is a FIFO";
  if (S_ISSOCK(mode)) return "is a socket";
  if (S_ISCHR(mode)) return "is a character device";
  if (S_ISBLK(mode)) return "is a block device";
  return "is not a regular file";
}

FileReadStatus not_regular(const std::string& path, InputKind kind, mode_t mode,
                           std::string& error) {
  error = path + ": " + type_text(mode) + " (a " + to_string(kind) + " must be a regular file)";
  return FileReadStatus::kNotRegular;
}

FileReadStatus too_large(const std::string& path, InputKind kind, std::string& error) {
  error = path + ": larger than the " + std::to_string(max_bytes(kind)) + "-byte limit for a " +
          to_string(kind);
  return FileReadStatus::kTooLarge;
}

// Closes the descriptor on every path out of read_bounded_file.
struct Fd {
  int fd = -1;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  explicit Fd(int f) : fd(f) {}
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

const char* to_string(InputKind kind) noexcept {
  switch (kind) {
    case InputKind::kBoard:
      return "board file";
    case InputKind::kMission:
      return "mission file";
    case InputKind::kScenario:
      return "scenario file";
    case InputKind::kReplayLog:
      return "replay log";
  }
  return "file";
}

std::size_t max_bytes(InputKind kind) noexcept {
  switch (kind) {
    case InputKind::kBoard:
      return kMaxBoardFileBytes;
    case InputKind::kMission:
      return kMaxMissionFileBytes;
    case InputKind::kScenario:
      return kMaxScenarioFileBytes;
    case InputKind::kReplayLog:
      return kMaxReplayLogBytes;
  }
  return 0;
}

FileReadStatus read_bounded_file(const std::string& path, InputKind kind, std::string& out,
                                 std::string& error) {
  out.clear();
  error.clear();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = path + ": cannot open: " + std::strerror(errno);
    return FileReadStatus::kCannotOpen;
  }
  if (!S_ISREG(st.st_mode)) return not_regular(path, kind, st.st_mode, error);
  const std::size_t limit = max_bytes(kind);
  if (static_cast<std::uint64_t>(st.st_size) > limit) return too_large(path, kind, error);
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-vararg): open(2) is variadic
  const Fd f(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (f.fd < 0) {
    error = path + ": cannot open: " + std::strerror(errno);
    return FileReadStatus::kCannotOpen;
  }
  if (::fstat(f.fd, &st) != 0) {
    error = path + ": cannot open: " + std::strerror(errno);
    return FileReadStatus::kCannotOpen;
  }
  if (!S_ISREG(st.st_mode)) return not_regular(path, kind, st.st_mode, error);
  out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = path + ": read error: " + std::strerror(errno);
      out.clear();
      return FileReadStatus::kReadError;
    }
    if (n == 0) break;
    const auto got = static_cast<std::size_t>(n);
    if (got > limit - out.size()) {
      out.clear();
      return too_large(path, kind, error);
    }
    out.append(buf, got);
  }
  return FileReadStatus::kOk;
}

}  // namespace usv::fw
