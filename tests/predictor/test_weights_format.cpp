// The weight-file readers on hostile input (no LibTorch: this suite also runs in the sanitizer build).
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "interplay/predictor/json_read.hpp"
#include "interplay/predictor/weights_format.hpp"
#include "interplay/sim/hash.hpp"

using namespace interplay::predictor;

namespace {

// Two same-shape tensors and one other: enough to swap, truncate and overflow.
std::string data_of(const std::vector<float>& v) { return std::string(reinterpret_cast<const char*>(v.data()), 4 * v.size()); }

const std::vector<float> kValues = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};

std::vector<TensorSpan> spans() { return {{"a", {2, 2}, 0, 4}, {"b", {2, 2}, 16, 4}, {"c", {2}, 32, 2}}; }

// A version-1 file (no header checksum) with the given header JSON text.
std::string v1_file(const std::string& header, const std::string& data) {
  std::string out = "IPLYPRED";
  const std::uint32_t version = 1;
  const std::uint64_t hlen = header.size();
  out.append(reinterpret_cast<const char*>(&version), 4);
  out.append(reinterpret_cast<const char*>(&hlen), 8);
  return out + header + data;
}

std::string header_text(const std::string& tensors, const std::string& data, const std::string& config = "") {
  return std::string(R"({"config":{"use_interaction":true,"dim":128,"heads":8,"ffn_dim":512,"hidden":384,"history":11,"waypoints":51,"future":30)") +
         config + R"(},"data_bytes":)" + std::to_string(data.size()) + R"(,"data_fnv64":)" +
         std::to_string(interplay::sim::fnv1a64(data.data(), data.size())) + R"(,"tensors":)" + tensors + "}";
}

const std::string kTensors = R"([{"name":"a","offset":0,"shape":[2,2]},{"name":"b","offset":16,"shape":[2,2]},{"name":"c","offset":32,"shape":[2]}])";

}  // namespace

TEST_CASE(".ipred: round trip, and the header is covered by a checksum") {
  const std::string data = data_of(kValues);
  const std::string file = encode_ipred(WeightsConfig{}, spans(), data);
  const WeightsLayout w = parse_ipred(file, "m.ipred");
  REQUIRE(w.tensors.size() == 3);
  CHECK(w.tensors[1].name == "b");
  CHECK(w.tensors[1].offset == 16);
  CHECK(w.data_size == data.size());
  CHECK(tensor_values(std::string_view(file).substr(w.data_begin), w.tensors[2], "m.ipred") == std::vector<float>{9, 10});
  // Any edited header byte: the offsets of "a" and "b" swapped keep the header valid JSON.
  std::string edited = file;
  const auto at = edited.find("\"offset\":16");
  REQUIRE(at != std::string::npos);
  edited[at + 9] = '0';
  CHECK_THROWS_WITH(parse_ipred(edited, "m.ipred"), doctest::Contains("m.ipred: header checksum mismatch at byte"));
  CHECK_THROWS_WITH(parse_ipred(file.substr(0, file.size() - 3), "m.ipred"), doctest::Contains("holds 37 data bytes, the header says 40"));
  CHECK_THROWS_WITH(parse_ipred(file.substr(0, 30), "m.ipred"), doctest::Contains("truncated header"));
}

TEST_CASE(".ipred version 1: swapped, overlapping, wrapping and enormous tensors are refused before any read") {
  const std::string data = data_of(kValues);
  CHECK(parse_ipred(v1_file(header_text(kTensors, data), data), "v1.ipred").tensors.size() == 3);
  // Same-shape tensors swapped in the header (what a version-1 checksum cannot see).
  const std::string swapped = R"([{"name":"a","offset":16,"shape":[2,2]},{"name":"b","offset":0,"shape":[2,2]},{"name":"c","offset":32,"shape":[2]}])";
  CHECK_THROWS_WITH(parse_ipred(v1_file(header_text(swapped, data), data), "v1.ipred"),
                    doctest::Contains("tensor \"a\" starts at data byte 16: expected 0"));
  const std::string renamed = R"([{"name":"b","offset":0,"shape":[2,2]},{"name":"a","offset":16,"shape":[2,2]},{"name":"c","offset":32,"shape":[2]}])";
  CHECK_THROWS_WITH(parse_ipred(v1_file(header_text(renamed, data), data), "v1.ipred"), doctest::Contains("not in the order interplay writes them"));
  // An offset that wraps around and a shape whose product overflows 64 bits.
  const std::string wrap = R"([{"name":"a","offset":18446744073709551600,"shape":[2,2]}])";
  CHECK_THROWS_WITH(parse_ipred(v1_file(header_text(wrap, data), data), "v1.ipred"), doctest::Contains("tensors[0].offset: expected an integer"));
  const std::string huge = R"([{"name":"a","offset":0,"shape":[2147483648,2147483648,2147483648]}])";
  CHECK_THROWS_WITH(parse_ipred(v1_file(header_text(huge, data), data), "v1.ipred"), doctest::Contains("holds more values than the file's data"));
  const std::string negative = R"([{"name":"a","offset":0,"shape":[-4]}])";
  CHECK_THROWS_WITH(parse_ipred(v1_file(header_text(negative, data), data), "v1.ipred"), doctest::Contains("expected sizes >= 1"));
  const std::string twice = R"([{"name":"a","offset":0,"shape":[5]},{"name":"a","offset":20,"shape":[5]}])";
  CHECK_THROWS_WITH(parse_ipred(v1_file(header_text(twice, data), data), "v1.ipred"), doctest::Contains("not in the order"));
  const std::string short_cover = R"([{"name":"a","offset":0,"shape":[2,2]}])";
  CHECK_THROWS_WITH(parse_ipred(v1_file(header_text(short_cover, data), data), "v1.ipred"), doctest::Contains("cover 16 of the 40 data bytes"));
  // A model size that would allocate gigabytes, and observation sizes this build does not have.
  const std::string big = header_text(kTensors, data);
  std::string bad_dim = big;
  bad_dim.replace(bad_dim.find("\"dim\":128"), 9, "\"dim\":1000000000");
  CHECK_THROWS_WITH(parse_ipred(v1_file(bad_dim, data), "v1.ipred"), doctest::Contains("config.dim: expected an integer in [8, 1024], got 1000000000"));
  std::string bad_heads = big;
  bad_heads.replace(bad_heads.find("\"heads\":8"), 9, "\"heads\":7");
  CHECK_THROWS_WITH(parse_ipred(v1_file(bad_heads, data), "v1.ipred"), doctest::Contains("7 does not divide dim 128"));
  std::string bad_future = big;
  bad_future.replace(bad_future.find("\"future\":30"), 11, "\"future\":31");
  CHECK_THROWS_WITH(parse_ipred(v1_file(bad_future, data), "v1.ipred"), doctest::Contains("config.future: expected an integer in [30, 30]"));
  // Duplicate keys: the later one no longer wins silently.
  std::string dup = big;
  dup.insert(1, "\"data_bytes\":0,");
  CHECK_THROWS_WITH(parse_ipred(v1_file(dup, data), "v1.ipred"), doctest::Contains("duplicate key \"data_bytes\""));
  CHECK_THROWS_WITH(parse_ipred(v1_file("[1, 2", data), "v1.ipred"), doctest::Contains("v1.ipred: header: not valid JSON"));
}

TEST_CASE("reference index: offsets, sizes, sums and values checked against the data") {
  const std::string bin = data_of(kValues);
  auto index = [&](const std::string& tensors, std::int64_t total = 40) {
    return R"({"file":"w.bin","dtype":"float32","byte_order":"little","total_bytes":)" + std::to_string(total) + R"(,"tensors":)" + tensors + "}";
  };
  const std::string good = R"([{"name":"x","shape":[4],"offset":0,"nbytes":16,"sum":10},{"name":"y","shape":[6],"offset":16,"nbytes":24,"sum":45}])";
  CHECK(parse_reference_index(index(good), "w.json", bin, "w.bin").tensors.size() == 2);
  CHECK_THROWS_WITH(parse_reference_index(index(good, 44), "w.json", bin, "w.bin"), doctest::Contains("w.bin: holds 40 bytes, the index says 44"));
  const std::string wrap = R"([{"name":"x","shape":[4],"offset":18446744073709551615,"nbytes":16,"sum":10}])";
  CHECK_THROWS_WITH(parse_reference_index(index(wrap), "w.json", bin, "w.bin"), doctest::Contains("w.json: tensors[0].offset: expected an integer"));
  const std::string past = R"([{"name":"x","shape":[4],"offset":0,"nbytes":16,"sum":10},{"name":"y","shape":[600],"offset":16,"nbytes":2400,"sum":45}])";
  CHECK_THROWS_WITH(parse_reference_index(index(past), "w.json", bin, "w.bin"), doctest::Contains("holds more values than the file's data"));
  const std::string nbytes = R"([{"name":"x","shape":[4],"offset":0,"nbytes":12,"sum":10}])";
  CHECK_THROWS_WITH(parse_reference_index(index(nbytes), "w.json", bin, "w.bin"), doctest::Contains("nbytes: 12 for shape [4], expected 16"));
  const std::string sum = R"([{"name":"x","shape":[4],"offset":0,"nbytes":16,"sum":11},{"name":"y","shape":[6],"offset":16,"nbytes":24,"sum":45}])";
  CHECK_THROWS_WITH(parse_reference_index(index(sum), "w.json", bin, "w.bin"), doctest::Contains("w.bin: tensor \"x\" (bytes 0..) does not match its checksum"));
  std::vector<float> nan = kValues;
  nan[5] = std::numeric_limits<float>::quiet_NaN();
  const std::string nan_index = R"([{"name":"x","shape":[4],"offset":0,"nbytes":16,"sum":10},{"name":"y","shape":[6],"offset":16,"nbytes":24,"sum":0}])";
  CHECK_THROWS_WITH(parse_reference_index(index(nan_index), "w.json", data_of(nan), "w.bin"), doctest::Contains("not finite"));
  CHECK_THROWS_WITH(parse_reference_index("{\"dtype\":\"float32\",\"dtype\":\"float64\"}", "w.json", bin, "w.bin"),
                    doctest::Contains("w.json: duplicate key \"dtype\""));
  CHECK_THROWS_WITH(parse_reference_index("[]", "w.json", bin, "w.bin"), doctest::Contains("w.json: expected a JSON object"));
}

TEST_CASE("strict JSON: duplicate keys at any depth, syntax errors and folders name the file") {
  CHECK(parse_json_strict(R"({"a":{"b":1},"c":{"b":2}})", "x.json")["c"]["b"] == 2);  // same key in different objects
  CHECK_THROWS_WITH(parse_json_strict(R"({"a":[{"b":1,"b":2}]})", "x.json"), doctest::Contains("x.json: duplicate key \"b\""));
  CHECK_THROWS_WITH(parse_json_strict("{\"a\":", "x.json"), doctest::Contains("x.json: not valid JSON: parse error"));
  CHECK_THROWS_WITH(read_json_file(INTERPLAY_SOURCE_DIR), doctest::Contains("is a folder: expected a file"));
  CHECK_THROWS_WITH(read_json_file("/nonexistent/x.json"), doctest::Contains("/nonexistent/x.json: cannot open"));
}
