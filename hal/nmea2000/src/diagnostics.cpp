#include "detail_codec.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k {
DecodeStatus DecodeDiagnostics::count(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::kOk:
      detail::bump(ok);
      break;
    case DecodeStatus::kNotExtended:
      detail::bump(not_extended);
      break;
    case DecodeStatus::kWrongPgn:
      detail::bump(wrong_pgn);
      break;
    case DecodeStatus::kWrongLength:
      detail::bump(wrong_length);
      break;
    case DecodeStatus::kOutOfRange:
      detail::bump(out_of_range);
      break;
    case DecodeStatus::kErrorIndicated:
      detail::bump(error_indicated);
      break;
    case DecodeStatus::kReservedValue:
      detail::bump(reserved_value);
      break;
    case DecodeStatus::kMissingField:
      detail::bump(missing_field);
      break;
    case DecodeStatus::kNotOurs:
      detail::bump(not_ours);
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
