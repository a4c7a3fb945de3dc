// Side-by-side timing: a row times our call and its baseline in alternating batches, so both
// see the same machine state; each repetition gives a per-call mean of each, and the row
// reports their medians, minima and maxima and the median of the per-repetition ratios.
// Output: one JSON object per row on stdout (dvf-rt bench reads them).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace dvf_rt::bench {

struct Spread {
  double median = 0.0, min = 0.0, max = 0.0;
};

inline Spread spread(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return {x[x.size() / 2], x.front(), x.back()};
}

// Nanoseconds per call of f(i), i = 0 .. calls - 1, over one batch.
template <typename F>
double batch_ns(F& f, int calls) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < calls; ++i) f(i);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / calls;
}

struct Options {
  int reps = 25;
  int calls = 2000;
};

inline std::string json_spread(const Spread& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.2f, %.2f, %.2f]", s.median, s.min, s.max);
  return buf;
}

// Prints one row; `extra` is appended to the JSON object (", \"key\": value" pairs).
inline void print_row(const char* group, const char* name, const char* baseline, const Options& o,
                      int calls, const Spread& ours, const Spread* base, const Spread* ratio,
                      const std::string& extra = "") {
  std::printf(
      "{\"group\": \"%s\", \"name\": \"%s\", \"baseline\": \"%s\", \"reps\": %d, "
      "\"calls\": %d, \"ours_ns\": %s",
      group, name, baseline, o.reps, calls, json_spread(ours).c_str());
  if (base != nullptr) {
    std::printf(", \"base_ns\": %s, \"ratio\": %s", json_spread(*base).c_str(),
                json_spread(*ratio).c_str());
  }
  std::printf("%s}\n", extra.c_str());
  std::fflush(stdout);
}

// Ours against a baseline in the same process: R repetitions, alternating which goes first.
template <typename A, typename B>
void compare(const char* group, const char* name, const char* baseline, const Options& o, A&& ours,
             B&& base, const std::string& extra = "", int calls = 0) {
  calls = calls > 0 ? calls : o.calls;
  std::vector<double> a, b, r;
  batch_ns(ours, calls / 10 + 1);  // warm caches and branch predictors
  batch_ns(base, calls / 10 + 1);
  for (int rep = 0; rep < o.reps; ++rep) {
    double ta, tb;
    if (rep % 2 == 0) {
      ta = batch_ns(ours, calls);
      tb = batch_ns(base, calls);
    } else {
      tb = batch_ns(base, calls);
      ta = batch_ns(ours, calls);
    }
    a.push_back(ta);
    b.push_back(tb);
    r.push_back(ta / tb);
  }
  const Spread sa = spread(a), sb = spread(b), sr = spread(r);
  print_row(group, name, baseline, o, calls, sa, &sb, &sr, extra);
}

// Ours alone (its baseline runs elsewhere: another binary or Python, matched by name); `what`
// says how a baseline binary computes the row when that needs saying.
template <typename A>
void alone(const char* group, const char* name, const Options& o, A&& ours, int calls = 0,
           const char* what = "", const std::string& extra = "") {
  calls = calls > 0 ? calls : o.calls;
  std::vector<double> a;
  batch_ns(ours, calls / 10 + 1);
  for (int rep = 0; rep < o.reps; ++rep) a.push_back(batch_ns(ours, calls));
  print_row(group, name, what, o, calls, spread(a), nullptr, nullptr, extra);
}

}  // namespace dvf_rt::bench
