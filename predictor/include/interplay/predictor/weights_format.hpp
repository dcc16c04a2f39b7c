#pragma once
// The layout of predictor weight files, read and checked without LibTorch: interplay's `.ipred`
// checkpoints and the reference weights index (`weights.json` beside `weights.bin`). Everything a
// file declares (sizes, offsets, counts, model sizes) is validated before anything is allocated
// or indexed, so a hostile file is one error line, never a crash; the fuzzers run these readers.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace interplay::predictor {

/// The model sizes a file declares (checked against the limits in weights_format.cpp).
struct WeightsConfig {
  bool use_interaction = true;
  std::int64_t dim = 128, heads = 8, ffn_dim = 512, hidden = 384, history = 11, waypoints = 51, future = 30;
};

/// One float32 tensor: `count` values from byte `offset` of the data section.
struct TensorSpan {
  std::string name;
  std::vector<std::int64_t> shape;
  std::size_t offset = 0;
  std::size_t count = 0;
};

/// A checked file: the tensors lie inside the data section, do not overlap and cover it exactly.
struct WeightsLayout {
  WeightsConfig config;
  std::vector<TensorSpan> tensors;
  std::size_t data_begin = 0;  ///< byte offset of the data section in the file
  std::size_t data_size = 0;
};

/// The `.ipred` format written today. Version 2 adds a checksum of everything before the data
/// (magic, version, header); version 1 files are still read, their tensors then required in the
/// exact layout `save` writes (sorted by name, back to back), so a reordered header is refused.
inline constexpr std::uint32_t kIpredVersion = 2;

/// Checks an `.ipred` file's bytes; throws std::runtime_error("file: what, expected ...").
WeightsLayout parse_ipred(std::string_view bytes, const std::string& file);

/// An `.ipred` file: tensors (name-sorted, offsets ignored: they are assigned back to back) with
/// their float32 data in the same order.
std::string encode_ipred(const WeightsConfig& config, const std::vector<TensorSpan>& tensors, std::string_view data);

/// Checks a reference index (`json_text`, from `index_file`) against its data file's bytes: dtype,
/// size, offsets back to back in the index's order, each tensor's float64 sum. The data section is
/// all of `bin`.
WeightsLayout parse_reference_index(const std::string& json_text, const std::string& index_file, std::string_view bin,
                                    const std::string& bin_file);

/// `count` float32 values of a tensor, copied (the data section need not be aligned); a value that
/// is not finite is an error naming `file`.
std::vector<float> tensor_values(std::string_view data, const TensorSpan& t, const std::string& file);

}  // namespace interplay::predictor
