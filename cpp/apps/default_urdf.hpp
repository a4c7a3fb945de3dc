// Where the shipped device model is, for the executables that load it.
#pragma once

#include <filesystem>
#include <string>

namespace dvf_rt {

// The shipped device model: beside the executable in the installed package (dvf_rt/bin), or,
// for the copy on the virtual environment's PATH, in the package of that environment.
inline std::string default_urdf() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path beside = exe.parent_path().parent_path() / "data" / "phantom_omni.urdf";
  if (fs::exists(beside, ec)) return beside.string();
  const fs::path lib = exe.parent_path().parent_path() / "lib";
  for (const auto& entry : fs::directory_iterator(lib, ec)) {
    const fs::path p = entry.path() / "site-packages" / "dvf_rt" / "data" / "phantom_omni.urdf";
    if (fs::exists(p, ec)) return p.string();
  }
  return beside.string();
}

}  // namespace dvf_rt
