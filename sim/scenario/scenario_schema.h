// The field lists of every table of a scenario file: [scenario], [friction]
// (with [[friction.transitions]] and [[friction.observations]]), [camera], [controller],
// [aeb], [acc], [rss], [sim], [monte_carlo], [vehicle], [estimation], [truth] and [road]
// (with [[friction.reports]]). One list per table drives the
// reader (sim/scenario/scenario.cpp), EffectiveParameters, `fasp keys` and the key tables of
// docs/scenarios.md. See sim/scenario/options_schema.h for what a field holds.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "gp/friction_field.h"
#include "sim/scenario/options_schema.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim::schema {

/// Where a rule between keys reports its failure (implemented by the reader).
class RuleContext {
 public:
  virtual ~RuleContext() = default;
  /// At the key's value when the file gives it, else at its table (or the file).
  /// `key` is dotted and may index arrays of tables: "friction.transitions[1].at_m".
  [[noreturn]] virtual void AtKey(const std::string& key, const std::string& message) const = 0;
  /// At the table that holds the key (rules that involve several keys).
  [[noreturn]] virtual void AtTable(const std::string& key, const std::string& message) const = 0;
};

/// One table of the file.
struct TableSchema {
  /// Name in the file: "controller".
  std::string name;
  bool required = false;
  std::vector<Field<Scenario>> fields;
  /// Arrays of tables inside this table ([[friction.transitions]]): their key, for the
  /// unknown-key check and the docs; the reader fills them with the element lists below.
  std::vector<std::pair<std::string, std::string>> arrays;  // key, documentation row
  /// Rules between keys, checked once every table is read; each documented line of the
  /// docs' "Rules between keys" is one check here.
  std::function<void(const Scenario&, const RuleContext&)> rules;
  /// When set: EffectiveParameters lists the table only where this is true (optional
  /// tables such as [estimation] appear only when they change something, so the summaries
  /// of scenarios that do not use them stay byte for byte).
  std::function<bool(const Scenario&)> listed;
};

/// Every table, in the order of the docs and of EffectiveParameters.
const std::vector<TableSchema>& ScenarioTables();
/// The table named `name`, or nullptr.
const TableSchema* FindTable(const std::string& name);

/// [[friction.transitions]] and [[friction.observations]] elements.
const std::vector<Field<gp::EnvelopeStep>>& TransitionFields();
const std::vector<Field<gp::FrictionObservation>>& ObservationFields();
/// [[friction.reports]] elements; `mu` is read only when given.
const std::vector<Field<FrictionReport>>& ReportFields();
/// [[friction.alternatives]] elements (misclassification, paper §XI-f).
const std::vector<Field<FrictionAlternative>>& AlternativeFields();

/// The km/h keys' scale: stored m/s = kph * kKph (exactly as the reader always multiplied).
inline constexpr double kKph = 1.0 / 3.6;

/// The Markdown key table of one table ("controller", "friction.transitions", ...), as
/// docs/scenarios.md holds it between its generated-block markers. Throws
/// std::invalid_argument for an unknown name.
std::string KeysMarkdown(const std::string& table);
/// Names KeysMarkdown knows, in document order.
std::vector<std::string> KeysTableNames();
/// A plain-text listing of every key (`fasp keys`): key, unit, default, range.
std::string KeysText();
/// Rewrites the generated blocks of a Markdown document (between
/// "<!-- fasp keys --markdown TABLE -->" and "<!-- end of generated table -->") with
/// KeysMarkdown(TABLE); the rest of the text is kept. Throws std::invalid_argument for an
/// unknown table or an unterminated block.
std::string UpdateGeneratedBlocks(const std::string& document);

}  // namespace fasp::sim::schema
