// `interplay check-parity`: the LibTorch predictor against the reference's test vectors.

#include <cstdio>

#include "commands.hpp"
#include "core/neural_plugin.hpp"

namespace interplay::app {

void add_check_parity(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string weights;
    std::vector<std::string> cases;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("check-parity", "compare the LibTorch predictor with reference test vectors");
  cmd->add_option("--weights", o->weights, "reference weights.json")->required();
  cmd->add_option("cases", o->cases, "case folders (manifest.json + .bin tensors)")->required();
  c.add(cmd, [o, &out = c.out] {
    bool all_ok = true;
    nlohmann::json arr = nlohmann::json::array();
    std::vector<predictor::ParityReport> reports;
    for (const std::string& dir : o->cases) {
      reports.push_back(neural().check_parity(o->weights, dir));
      const auto& r = reports.back();
      all_ok &= r.ok();
      nlohmann::json jt = nlohmann::json::array();
      for (const auto& t : r.tensors)
        jt.push_back({{"tensor", t.name}, {"max_abs_error", t.max_abs_error}, {"tolerance", t.tolerance}, {"ok", t.ok()}});
      arr.push_back({{"case", dir}, {"batch", r.batch}, {"ok", r.ok()}, {"tensors", jt}});
    }
    out.emit({{"weights", o->weights}, {"ok", all_ok}, {"cases", arr}}, [&] {
      for (std::size_t k = 0; k < reports.size(); ++k) {
        const auto& r = reports[k];
        std::printf("%s (batch %d): %s\n", o->cases[k].c_str(), r.batch, r.ok() ? "OK" : "FAILED");
        for (const auto& t : r.tensors)
          std::printf("  %-28s max |error| %.3g %s\n", t.name.c_str(), t.max_abs_error, t.ok() ? "" : "  ABOVE TOLERANCE");
      }
    });
    return all_ok ? 0 : 3;
  });
}

}  // namespace interplay::app
