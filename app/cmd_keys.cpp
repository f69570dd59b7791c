// `fasp keys`: every key a scenario file knows, with unit, default and allowed range, from the
// field lists (sim/scenario/scenario_schema.h). `--markdown` prints the key tables of
// docs/scenarios.md; `--update-doc FILE` rewrites that file's generated tables in place.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "app/commands.h"
#include "results/atomic_file.h"
#include "sim/scenario/scenario_schema.h"

namespace fasp::app {

Action RegisterKeys(CLI::App& app) {
  struct Args {
    bool markdown = false;
    std::string table;
    std::string update_doc;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("keys", "Every scenario-file key with unit, default and allowed range");
  cmd->add_flag("--markdown", args->markdown, "Print the Markdown key tables of docs/scenarios.md");
  cmd->add_option("--table", args->table, "Only this table (e.g. controller, friction.transitions)");
  cmd->add_option("--update-doc", args->update_doc,
                  "Rewrite the generated key tables of this Markdown file (e.g. docs/scenarios.md) in place");

  return [args]() {
    namespace schema = sim::schema;
    if (!args->update_doc.empty()) {
      std::ifstream in(args->update_doc, std::ios::binary);
      if (!in) throw UsageError(args->update_doc + ": cannot be read");
      std::ostringstream ss;
      ss << in.rdbuf();
      const std::string before = ss.str();
      const std::string after = schema::UpdateGeneratedBlocks(before);
      if (after != before) results::WriteFileAtomic(args->update_doc, after);
      std::printf("%s: %s\n", args->update_doc.c_str(), after == before ? "up to date" : "updated");
      return 0;
    }
    std::vector<std::string> names = schema::KeysTableNames();
    if (!args->table.empty()) {
      if (std::find(names.begin(), names.end(), args->table) == names.end()) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        throw UsageError("--table " + args->table + ": no such table (known: " + known + ")");
      }
      names = {args->table};
    }
    if (args->markdown) {
      for (size_t i = 0; i < names.size(); ++i) {
        std::printf("%s### `[%s]`\n\n%s", i ? "\n" : "", names[i].c_str(),
                    schema::KeysMarkdown(names[i]).c_str());
      }
      return 0;
    }
    std::fputs(schema::KeysText().c_str(), stdout);
    return 0;
  };
}

}  // namespace fasp::app
