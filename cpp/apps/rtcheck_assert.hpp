// Force-included into the allocation check's build of the core, ahead of Eigen: its
// assertions (EIGEN_RUNTIME_NO_MALLOC's allocation guard among them) are counted, not fatal.
#pragma once

void dvf_rtcheck_eigen_assert(bool ok);
#define eigen_assert(x) dvf_rtcheck_eigen_assert(static_cast<bool>(x))
