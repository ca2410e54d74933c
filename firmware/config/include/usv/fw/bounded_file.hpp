#pragma once
// Reading an input file whole, bounded: the board, mission, scenario and replay files all
// come through here, so none of them can make a start-up read grow without limit (a
// device such as /dev/zero), block (a FIFO with no writer) or be taken for an empty file
// (a directory). Start-up only: allocates the text, does file I/O.
#include <cstddef>
#include <cstdint>
#include <string>

namespace usv::fw {

// The most each kind of input may hold. A board, mission or scenario file is a few
// kilobytes. A replay log is read into memory whole: 1 GiB is about 13 hours of a busy bus
// (500 frames/s, 45 bytes a line); longer trials are split (candump -L lines are
// independent).
enum class InputKind : std::uint8_t { kBoard, kMission, kScenario, kReplayLog };
inline constexpr std::size_t kMaxBoardFileBytes = std::size_t{1} << 20;     // 1 MiB
inline constexpr std::size_t kMaxMissionFileBytes = std::size_t{1} << 20;   // 1 MiB
inline constexpr std::size_t kMaxScenarioFileBytes = std::size_t{1} << 20;  // 1 MiB
inline constexpr std::size_t kMaxReplayLogBytes = std::size_t{1} << 30;     // 1 GiB

// "board file", "mission file", "scenario file", "replay log". O(1), cannot fail.
[[nodiscard]] const char* to_string(InputKind kind) noexcept;
// The limit above for `kind`. O(1), cannot fail.
[[nodiscard]] std::size_t max_bytes(InputKind kind) noexcept;

enum class FileReadStatus : std::uint8_t {
  kOk = 0,
  kCannotOpen,  // does not exist, no permission, ... (the message carries strerror)
  kNotRegular,  // a directory, FIFO, socket or device: "is a directory", "is a FIFO", ...
  kTooLarge,    // more than the kind's limit (checked before reading and while reading)
  kReadError,   // read(2) failed part way
};

// Reads `path` into `out` when it is a regular file of at most max_bytes(kind) bytes.
// The type is checked with stat() before the file is opened and again with fstat() on
// the open descriptor, which is opened O_NONBLOCK so that a FIFO put in place between the
// two cannot block; the read stops one byte past the limit, so a file that grows while it
// is read is refused too. On failure `out` is empty and `error` is a complete message
// naming the file, e.g. "board.toml: is a directory (a board file must be a regular
// file)" or "log.candump: larger than the 1073741824-byte limit for a replay log".
// Cost: O(file size) time and memory.
[[nodiscard]] FileReadStatus read_bounded_file(const std::string& path, InputKind kind,
                                               std::string& out, std::string& error);

}  // namespace usv::fw
