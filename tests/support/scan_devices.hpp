#pragma once
// The devices the bus-scan tests put on a bus, so that every test names them alike.
#include <cstdint>

#include "usv/n2k/messages.hpp"

namespace usv::fw::test {

// The address claim of a device numbered `unique`: manufacturer 1857, the marine industry
// group, able to take another address when it loses a contention.
inline n2k::AddressClaim device(std::uint32_t unique, std::uint8_t function, std::uint8_t cls) {
  n2k::AddressClaim c;
  c.unique_number = unique;
  c.manufacturer_code = 1857;
  c.device_function = function;
  c.device_class = cls;
  c.industry_group = 4;
  c.arbitrary_address_capable = true;
  return c;
}

// The 64-bit NAME of such a device with a compass's function and class (140, 60).
inline std::uint64_t name_of(std::uint32_t unique) { return n2k::name_of(device(unique, 140, 60)); }

}  // namespace usv::fw::test
