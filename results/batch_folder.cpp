// Batch-folder and sweep-table files (see batch_folder.h).
#include "results/batch_folder.h"

#include "results/atomic_file.h"

namespace fasp::results {

void WriteBatchFolder(const std::filesystem::path& dir, const std::vector<RunRecord>& rows,
                      const McSummary& summary, const McTiming& timing) {
  WriteFileAtomic(dir / "runs.csv", RunsCsv(rows));
  WriteFileAtomic(dir / "summary.json", ToJson(summary).dump(2) + "\n");
  WriteFileAtomic(dir / "timing.json", ToJson(timing).dump(2) + "\n");
}

void WriteShardBatchFolder(const std::filesystem::path& dir, const std::string& records,
                           const McTiming& timing) {
  WriteFileAtomic(dir / "records.csv", records);
  WriteFileAtomic(dir / "timing.json", ToJson(timing).dump(2) + "\n");
}

void WriteSweepTableFiles(const std::filesystem::path& dir, const SweepTable& table,
                          const SweepTiming& timing) {
  WriteFileAtomic(dir / "table.csv", TableCsv(table));
  WriteFileAtomic(dir / "table.json", ToJson(table).dump(2) + "\n");
  WriteFileAtomic(dir / "table_timing.json", ToJson(timing).dump(2) + "\n");
}

}  // namespace fasp::results
