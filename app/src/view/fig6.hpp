#pragma once
// The paper's Figure 6: the interactive prediction. In one intersection and one merge scene, two
// ego plans (pass / yield, merge / wait) and every agent's predicted future under each, from the
// interaction-aware model and (when given) the model without interaction: only agents in conflict
// with the ego should change.

#include <filesystem>
#include <string>
#include <vector>

namespace interplay::app {

/// Writes fig6_<scenario>_<plan>[_no_interaction].png and fig6.md (each agent's largest predicted
/// difference between the two plans, per model) into `out`; returns the files. `scenarios`: the
/// experiment's scenario files (those named intersection and merge are used). The model files
/// are .ipred checkpoints or reference weights ("" = none).
std::vector<std::filesystem::path> write_fig6(const std::vector<std::string>& scenarios, const std::string& model,
                                              const std::string& no_interaction_model, const std::filesystem::path& out);

}  // namespace interplay::app
