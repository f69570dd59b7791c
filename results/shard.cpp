// Shard manifests and record files (see shard.h).
#include "results/shard.h"

#include <fstream>
#include <iterator>

#include "results/error.h"
#include "results/json_file.h"

namespace fasp::results {
namespace {

using OJson = nlohmann::ordered_json;

std::string RecordsHeader(const BatchInfo& b, std::uint64_t seed, int runs, int index, int count) {
  return "records v1,scenario_hash=" + b.scenario_hash + ",seed=" + std::to_string(seed) +
         ",runs=" + std::to_string(runs) + ",shard=" + std::to_string(index) + "/" + std::to_string(count);
}

}  // namespace

ShardSlice SliceOf(int runs, int index, int count) {
  const auto at = [&](int k) { return static_cast<int>(static_cast<long long>(runs) * k / count); };
  return {at(index), at(index + 1)};
}

OJson ToJson(const ShardManifest& m) {
  OJson j;
  j["shard"] = m.index;
  j["shards"] = m.count;
  j["seed"] = m.seed;
  j["runs"] = m.runs;
  j["sweep"] = m.sweep;
  if (m.sweep) j["table"] = ToJson(m.table, false);
  j["batches"] = OJson::array();
  for (const ShardBatch& b : m.batches) j["batches"].push_back({{"dir", b.dir}, {"batch", ToJson(b.batch)}});
  return j;
}

ShardManifest ShardManifestFromJson(const OJson& ordered, const std::filesystem::path& file) {
  const nlohmann::json j(ordered);
  const Fields f(j, file);
  ShardManifest m;
  m.index = static_cast<int>(f.Integer("shard"));
  m.count = static_cast<int>(f.Integer("shards"));
  if (m.count < 1 || m.count > 1000000) f.Fail("shards", std::to_string(m.count) + " is not in [1, 1000000]");
  if (m.index < 0 || m.index >= m.count) {
    f.Fail("shard", std::to_string(m.index) + " is not in [0, shards = " + std::to_string(m.count) + ")");
  }
  m.seed = f.Unsigned("seed");
  m.runs = static_cast<int>(f.Integer("runs"));
  if (m.runs < 1) f.Fail("runs", std::to_string(m.runs) + " is not >= 1");
  const nlohmann::json& sweep = f.Get("sweep");
  if (!sweep.is_boolean()) f.Fail("sweep", "expected true or false");
  m.sweep = sweep.get<bool>();
  if (m.sweep) {
    f.Object("table");
    m.table = SweepTableFromJson(ordered.at("table"), file);
  }
  const nlohmann::json& batches = f.Array("batches");
  if (batches.empty()) f.Fail("batches", "empty");
  for (std::size_t i = 0; i < batches.size(); ++i) {
    const Fields b = f.Element("batches", i);
    ShardBatch sb;
    sb.dir = b.String("dir");
    if (!sb.dir.empty()) CheckedRelativePath(b, "dir");
    b.Object("batch");
    sb.batch = BatchInfoFromJson(ordered.at("batches")[i].at("batch"), file,
                                 "batches[" + std::to_string(i) + "].batch.");
    m.batches.push_back(std::move(sb));
  }
  return m;
}

ShardManifest ReadShardManifest(const std::filesystem::path& file) {
  return ShardManifestFromJson(ReadOrderedJsonFile(file), file);
}

std::string RecordsText(const BatchInfo& batch, std::uint64_t seed, int runs, int index, int count,
                        const std::vector<RunRecord>& records) {
  std::string out = RecordsHeader(batch, seed, runs, index, count) + "\n";
  for (const RunRecord& r : records) out += RecordLine(r) + "\n";
  return out;
}

std::vector<RunRecord> ReadRecords(const std::filesystem::path& file, const BatchInfo& batch,
                                   std::uint64_t seed, int runs, int index, int count) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw FileError(file.string() + ": " + (std::filesystem::exists(file) ? "cannot be read" : "missing"));
  std::string line;
  if (!std::getline(in, line)) throw FileError(file.string() + ":1: empty file (no header)");
  const std::string header = RecordsHeader(batch, seed, runs, index, count);
  if (line != header) {
    throw FileError(file.string() + ":1: records of another batch or slice: '" + line.substr(0, 200) +
                    "', expected '" + header + "'");
  }
  std::vector<RunRecord> out;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    auto r = ParseRecordLine(line);
    if (!r) throw FileError(file.string() + ":" + std::to_string(line_no) + ": not a record line");
    out.push_back(std::move(*r));
  }
  return out;
}

}  // namespace fasp::results
