#include <limits>

#include "usv/n2k/status.hpp"

namespace usv::n2k {
namespace {
void bump(std::uint32_t& c) noexcept {
  if (c != std::numeric_limits<std::uint32_t>::max()) ++c;
}
}  // namespace

DecodeStatus DecodeDiagnostics::count(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::kOk:
      bump(ok);
      break;
    case DecodeStatus::kNotExtended:
      bump(not_extended);
      break;
    case DecodeStatus::kWrongPgn:
      bump(wrong_pgn);
      break;
    case DecodeStatus::kWrongLength:
      bump(wrong_length);
      break;
    case DecodeStatus::kOutOfRange:
      bump(out_of_range);
      break;
    case DecodeStatus::kErrorIndicated:
      bump(error_indicated);
      break;
    case DecodeStatus::kReservedValue:
      bump(reserved_value);
      break;
    case DecodeStatus::kMissingField:
      bump(missing_field);
      break;
    case DecodeStatus::kNotOurs:
      bump(not_ours);
      break;
  }
  return s;
}

std::uint64_t DecodeDiagnostics::rejected() const noexcept {
  return std::uint64_t{not_extended} + wrong_pgn + wrong_length + out_of_range + error_indicated +
         reserved_value + missing_field;
}

std::uint64_t DecodeDiagnostics::total() const noexcept { return rejected() + ok + not_ours; }

}  // namespace usv::n2k
