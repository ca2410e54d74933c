#pragma once
// Private: the [colreg] table of a board or a mission file, read the same way in both.
#include "toml_reader.hpp"
#include "usv/control/colreg.hpp"
#include "usv/fw/colreg_keys.hpp"

namespace usv::fw::detail {

// Each key of [colreg] in its range (docs/configuration.md); an unknown key is refused.
// `table` is the [colreg] table, nullptr when the file has none (then `out` is empty).
ConfigStatus read_colreg_keys(Reader& rd, const toml::table& root, ColregKeys& out,
                              const toml::table*& table);

// The keys of `table` together: `p` (the keys applied) must pass control::validate; an
// inconsistency names the key of `table` it is found at, or the table.
ConfigStatus check_colreg(Reader& rd, const toml::table& root, const toml::table* table,
                          const control::ColregParams& p);

}  // namespace usv::fw::detail
