#pragma once
// The decompressed real-bus recordings and canboat fixtures: CMake decompresses them into
// the build tree and names that directory USV_REAL_N2K_DIR. One definition for every
// real-data test, so that they all read the same files.
#include <string>

#ifndef USV_REAL_N2K_DIR
#error "USV_REAL_N2K_DIR must name the directory of the decompressed recordings"
#endif

namespace usv::test {

// The path of `file` in the recordings' directory.
inline std::string real_n2k_path(const std::string& file) {
  return std::string(USV_REAL_N2K_DIR) + "/" + file;
}

}  // namespace usv::test
