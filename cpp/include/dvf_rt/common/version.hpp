// Versions the core was built with, for reports and reproducibility.
#pragma once

namespace dvf_rt {

const char* version();        // dvf_rt itself
const char* eigen_version();  // Eigen headers the core was compiled against
const char* kdl_version();    // Orocos KDL found at build time

}  // namespace dvf_rt
