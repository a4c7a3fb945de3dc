// dvf-rt-replay: a daemon's LCM log fed back through the real-time cycle (daemon/replay.hpp),
// its outputs compared with the recorded ones; one JSON object on stdout. `dvf-rt replay` is
// its front end.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "default_urdf.hpp"
#include "dvf_rt/daemon/daemon.hpp"
#include "dvf_rt/daemon/replay.hpp"

namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "dvf-rt-replay: replays a dvf-rtd log through the real-time cycle and prints, as one "
      "JSON object, how many control cycles of the run the log holds and how many it "
      "replayed and compared, the largest difference per field from what the daemon published, "
      "and where the log is damaged, if it is; with --keys, how many of the run's tags were "
      "checked and refused.\n"
      "Exit codes: 0 replayed (compare max_diff and tags yourself), 1 the log cannot be read "
      "or replayed, 2 bad flags, configuration or keys."};
  std::string log_path, file, keys_folder;
  std::vector<std::string> sets;
  bool start_from_log = false;
  app.add_option("log", log_path, "the LCM log")->required();
  app.add_option("-c,--config", file, "the daemon's TOML configuration of that run");
  app.add_option("--set", sets, "override one key, KEY=VALUE in TOML syntax (repeatable)");
  app.add_option("--keys", keys_folder,
                 "the deployment's key folder (ROLE.key): check every tag of the run");
  app.add_flag("--start-from-log", start_from_log,
               "start the proxy at the first recorded pose, not at the configuration's");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : dvf_rt::kExitBadConfig;
  }
  dvf_rt::DaemonConfig config;
  try {
    config = dvf_rt::load_daemon_config(file, sets);
  } catch (const dvf_rt::ConfigError& e) {
    std::fprintf(stderr, "dvf-rt-replay: %s\n", e.what());
    return dvf_rt::kExitBadConfig;
  }
  dvf_rt::RoleKeys keys;
  if (!keys_folder.empty()) {
    try {
      keys = dvf_rt::read_role_keys(keys_folder);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "dvf-rt-replay: --keys: %s\n", e.what());
      return dvf_rt::kExitBadConfig;
    }
    for (int r = 0; r < dvf_rt::kRoles; ++r) {
      if (keys.has[r]) continue;
      std::fprintf(stderr, "dvf-rt-replay: --keys: %s has no %s.key; expected all four roles'\n",
                   keys_folder.c_str(), dvf_rt::role_name(static_cast<dvf_rt::Role>(r)));
      return dvf_rt::kExitBadConfig;
    }
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    const dvf_rt::LogReader log(log_path);
    const dvf_rt::DeviceModel device = dvf_rt::DeviceModel::from_urdf_file(
        config.urdf.empty() ? dvf_rt::default_urdf() : config.urdf, config.base, config.tip);
    const dvf_rt::ReplayResult r = dvf_rt::replay_log(log, config, device, start_from_log,
                                                      keys_folder.empty() ? nullptr : &keys);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string out = "{\"recorded_cycles\": " + std::to_string(r.recorded_cycles) +
                      ", \"cycles\": " + std::to_string(r.cycles) +
                      ", \"ticks\": " + std::to_string(r.ticks) + ", \"max_diff\": {";
    for (size_t i = 0; i < r.max_diff.size(); ++i) {
      out += (i ? ", " : "") + json_string(r.max_diff[i].first) + ": " +
             json_number(r.max_diff[i].second);
    }
    out += "}, \"stopped\": " + (r.stopped.empty() ? "null" : json_string(r.stopped));
    out += ", \"signed\": " + std::string(r.signed_run ? "true" : "false");
    out += ", \"tags\": ";
    if (r.tags_checked) {
      out += "{\"checked\": " + std::to_string(r.tags.checked) +
             ", \"refused\": " + std::to_string(r.tags.refused) + ", \"first_refused\": " +
             (r.tags.first_refused.empty() ? "null" : json_string(r.tags.first_refused)) + "}";
    } else {
      out += "null";
    }
    out += ", \"events\": " + std::to_string(log.events().size());
    out += ", \"damage\": " + (log.damage().empty() ? "null" : json_string(log.damage()));
    out += ", \"damage_offset\": " + std::to_string(log.damage_offset());
    out += ", \"damage_event\": " + std::to_string(log.damage_event());
    out += ", \"run_seconds\": " + json_number(r.ticks / config.cycle.haptic_rate);
    out += ", \"seconds\": " + json_number(seconds) + "}\n";
    std::fputs(out.c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dvf-rt-replay: %s: %s\n", log_path.c_str(), e.what());
    return dvf_rt::kExitFailure;
  }
}
