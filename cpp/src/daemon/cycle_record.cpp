#include "dvf_rt/daemon/cycle_record.hpp"

#include <algorithm>
#include <cmath>

namespace dvf_rt {

RecordDiff::RecordDiff() {
  const CycleRecord none;
  for_each_field(none, none, [&](const char* name, FieldRole role, const auto*, const auto*, int) {
    if (role == FieldRole::kResult) fields_.emplace_back(name, 0.0);
  });
}

void RecordDiff::add(const CycleRecord& recorded, const CycleRecord& replayed) {
  size_t k = 0;
  for_each_field(
      recorded, replayed, [&](const char*, FieldRole role, const auto* a, const auto* b, int n) {
        if (role != FieldRole::kResult) return;
        double& worst = fields_[k++].second;
        for (int i = 0; i < n; ++i) {
          const double d = std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
          // A NaN on one side only is a difference; the same NaN on both is not.
          const bool same = a[i] == b[i] || (std::isnan(static_cast<double>(a[i])) &&
                                             std::isnan(static_cast<double>(b[i])));
          worst = std::max(worst, same ? 0.0 : (std::isnan(d) ? INFINITY : d));
        }
      });
}

double RecordDiff::worst() const {
  double w = 0.0;
  for (const auto& f : fields_) w = std::max(w, f.second);
  return w;
}

}  // namespace dvf_rt
