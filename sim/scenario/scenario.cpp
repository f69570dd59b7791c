// Scenario TOML loading: a strict typed reader driven by the field lists of
// sim/scenario/scenario_schema.h (every key known, typed and range-checked, errors at the
// file:line:column the value came from), `extends` chains, vehicle files, and [[sweep]]
// expansion.
//
// Files are parsed with toml++ and kept alive for the whole load; what the reader walks is a
// merged tree (SourceTable) whose leaves point at the parsed nodes of whichever file gave
// them, so a value inherited from a base file, a vehicle file or a sweep still carries its
// own file and position (toml++ records the file in every node's source region).
#include "sim/scenario/scenario.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#define TOML_ENABLE_FORMATTERS 1
#include <toml++/toml.h>

#include "sim/scenario/numeric_csv.h"
#include "sim/scenario/opendrive.h"
#include "sim/scenario/scenario_schema.h"

namespace fasp::sim {
namespace {

namespace fs = std::filesystem;
using schema::Field;
using schema::FormatNumber;
using schema::Range;
using schema::TableSchema;
using schema::Type;
using schema::Value;

/// Longest extends chain accepted (a guard; cycles are caught by name before).
constexpr int kMaxExtendsDepth = 32;

std::string Repr(const toml::node& n) {
  std::ostringstream o;
  if (auto s = n.as_string()) {
    o << '"' << s->get() << '"';
  } else if (n.is_table()) {
    o << "a table";
  } else if (n.is_array()) {
    o << "an array";
  } else {
    n.visit([&](auto&& v) { o << v; });
  }
  return o.str();
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    default:
      return "a date/time";
  }
}

// ---------------------------------------------------------------------------------------
// The merged tree.

struct SourceTable;

/// A key's value: a parsed non-table node (scalar, array, array of tables) or a table.
struct SourceNode {
  const toml::node* value = nullptr;
  std::shared_ptr<SourceTable> table;
  toml::source_region key_region;
  const toml::source_region& region() const;
};

struct SourceTable {
  toml::source_region region;
  std::vector<std::pair<std::string, SourceNode>> entries;
  const SourceNode* Find(const std::string& k) const {
    for (const auto& [key, n] : entries) {
      if (key == k) return &n;
    }
    return nullptr;
  }
  SourceNode* Find(const std::string& k) {
    for (auto& [key, n] : entries) {
      if (key == k) return &n;
    }
    return nullptr;
  }
  void Set(const std::string& k, SourceNode n) {
    if (SourceNode* e = Find(k)) {
      *e = std::move(n);
    } else {
      entries.emplace_back(k, std::move(n));
    }
  }
  void Erase(const std::string& k) {
    entries.erase(std::remove_if(entries.begin(), entries.end(), [&](const auto& e) { return e.first == k; }),
                  entries.end());
  }
};

const toml::source_region& SourceNode::region() const {
  return table ? table->region : value->source();
}

std::shared_ptr<SourceTable> Build(const toml::table& t) {
  auto out = std::make_shared<SourceTable>();
  out->region = t.source();
  for (auto&& [k, v] : t) {
    SourceNode n;
    n.key_region = k.source();
    if (const toml::table* sub = v.as_table()) {
      n.table = Build(*sub);
    } else {
      n.value = &v;
    }
    out->entries.emplace_back(std::string(k.str()), std::move(n));
  }
  return out;
}

std::shared_ptr<SourceTable> Clone(const SourceTable& t) {
  auto out = std::make_shared<SourceTable>(t);
  for (auto& [k, n] : out->entries) {
    if (n.table) n.table = Clone(*n.table);
  }
  return out;
}

/// `over` on top of `base`: tables merge key by key, every other value (numbers, strings,
/// arrays, arrays of tables such as [[sweep]]) replaces the base's.
std::shared_ptr<SourceTable> Merge(const SourceTable& base, const SourceTable& over) {
  auto out = Clone(base);
  if (over.region.begin.line > 0) out->region = over.region;
  for (const auto& [k, n] : over.entries) {
    SourceNode* mine = out->Find(k);
    if (mine && mine->table && n.table) {
      mine->table = Merge(*mine->table, *n.table);
      mine->key_region = n.key_region;
    } else {
      SourceNode copy = n;
      if (copy.table) copy.table = Clone(*copy.table);
      out->Set(k, std::move(copy));
    }
  }
  return out;
}

/// file:line:column of a region (the file it came from; `fallback` when it has none).
std::string Where(const toml::source_region& r, const std::string& fallback) {
  std::ostringstream o;
  o << (r.path && !r.path->empty() ? *r.path : fallback);
  if (r.begin.line > 0) o << ':' << r.begin.line << ':' << r.begin.column;
  return o.str();
}

// ---------------------------------------------------------------------------------------
// Files: parsing, the extends chain, vehicle files.

/// Everything one load reads, kept alive while scenarios are read from it.
struct LoadState {
  ReadOptions options;
  std::deque<toml::table> documents;
  /// Files in the order first read, and their texts (for the resolved text's header).
  std::vector<std::pair<std::string, std::string>> files;
  /// Resolved chains by normalised path (vehicle files are read once for all combinations).
  std::map<std::string, std::shared_ptr<SourceTable>> chains;
  /// Data files (CSV, OpenDRIVE) by normalised path, read once for all combinations.
  std::map<std::string, std::string> data_files;
};

std::string Normal(const fs::path& p) {
  std::error_code ec;
  fs::path w = fs::weakly_canonical(p, ec);
  return (ec ? p.lexically_normal() : w).string();
}

const toml::table& ParseText(LoadState& st, const std::string& text, const std::string& name,
                             const std::string& what) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw ScenarioError(name + ": the file is empty (expected " + what + ")");
  }
  try {
    st.documents.push_back(toml::parse(text, name));
  } catch (const toml::parse_error& e) {
    std::ostringstream o;
    o << name << ':' << e.source().begin.line << ':' << e.source().begin.column
      << ": not a valid TOML file: " << e.description();
    throw ScenarioError(o.str());
  }
  st.files.emplace_back(name, text);
  return st.documents.back();
}

/// Reads a file another file refers to; errors point at the referring value.
// Assumption: scenario and vehicle files are a few kB; a 1 MB limit keeps a mistaken
// reference (a log, a binary) from being read whole. Data files (observations, profiles,
// OpenDRIVE maps) may hold a long road at a fine step or many thousands of rows: 256 MB.
constexpr std::uintmax_t kTomlFileLimit = 1u << 20;
constexpr std::uintmax_t kDataFileLimit = 256u << 20;

std::string ReadReferencedFile(const fs::path& path, const std::string& at, const std::string& key,
                               const std::string& written, std::uintmax_t limit = kTomlFileLimit) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw ScenarioError(at + ": key '" + key + "': no such file \"" + written + "\" (looked for " +
                        path.string() + ")");
  }
  if (!fs::is_regular_file(path, ec)) {
    throw ScenarioError(at + ": key '" + key + "': \"" + written + "\" (" + path.string() +
                        ") is not a regular file");
  }
  if (const auto size = fs::file_size(path, ec); !ec && size > limit) {
    throw ScenarioError(at + ": key '" + key + "': \"" + written + "\" is " + std::to_string(size) +
                        (limit == kTomlFileLimit
                             ? " bytes, larger than the 1 MB a scenario or vehicle file may have"
                             : " bytes, larger than the 256 MB a data file may have"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(at + ": key '" + key + "': " + path.string() + " cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The tree of `root` (the file `name`) with its extends chain resolved beneath it.
/// `chain` holds the files that extend this one (for the cycle check).
std::shared_ptr<SourceTable> ResolveExtends(LoadState& st, const toml::table& root, const std::string& name,
                                            std::vector<std::string> chain, const std::string& what) {
  auto own = Build(root);
  const SourceNode* ext = own->Find("extends");
  if (!ext) return own;
  const std::string at = Where(ext->region(), name);
  const toml::node* v = ext->value;
  if (!v || !v->as_string()) {
    throw ScenarioError(
        at + ": key 'extends': expected a string naming the base file (relative to this file), got " +
        (v ? TypeName(*v) : std::string("a table")));
  }
  const std::string written = v->as_string()->get();
  const fs::path base_path = (fs::path(name).parent_path() / written).lexically_normal();
  const std::string base_name = base_path.string();
  const std::string key = Normal(base_path);
  chain.push_back(Normal(name));
  if (std::find(chain.begin(), chain.end(), key) != chain.end()) {
    std::string text;
    for (const std::string& c : chain) text += c + " → ";
    throw ScenarioError(at + ": key 'extends': extends cycle: " + text + key);
  }
  if (static_cast<int>(chain.size()) > kMaxExtendsDepth) {
    throw ScenarioError(at + ": key 'extends': the chain is longer than " + std::to_string(kMaxExtendsDepth) +
                        " files");
  }
  const std::string text = ReadReferencedFile(base_path, at, "extends", written);
  const toml::table& base_root = ParseText(st, text, base_name, what);
  auto base = ResolveExtends(st, base_root, base_name, chain, what);
  own->Erase("extends");
  base->Erase("extends");
  return Merge(*base, *own);
}

// ---------------------------------------------------------------------------------------
// The reader.

/// Context shared by the readers of one scenario (one combination).
struct Context {
  std::string file;
  /// dotted key -> where a sweep set it (rules between keys point there).
  std::map<std::string, toml::source_region> overridden;
  std::string At(const toml::source_region& r) const { return Where(r, file); }
  [[noreturn]] void Fail(const std::string& key, const toml::source_region& r,
                         const std::string& what) const {
    throw ScenarioError(At(r) + ": key '" + key + "': " + what);
  }
};

std::string QuotedList(const std::vector<schema::Choice>& choices) {
  std::string t;
  for (size_t i = 0; i < choices.size(); ++i) t += (i ? ", \"" : "\"") + choices[i].name + "\"";
  return t;
}

/// Reads one table of the tree: typed fields with defaults and ranges; Finish() rejects
/// unknown keys.
class TableReader {
 public:
  TableReader(const Context& ctx, const SourceTable* table, std::string prefix)
      : ctx_(ctx), table_(table), prefix_(std::move(prefix)) {}

  bool present() const { return table_ != nullptr; }
  const SourceTable* table() const { return table_; }
  const toml::source_region& region() const {
    static const toml::source_region kNone{};
    return table_ ? table_->region : kNone;
  }
  std::string Key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }

  const SourceNode* Get(const std::string& k) {
    seen_.insert(k);
    return table_ ? table_->Find(k) : nullptr;
  }

  /// A sub-table (nullptr when absent; error when not a table).
  const SourceTable* SubTable(const std::string& k) {
    const SourceNode* n = Get(k);
    if (!n) return nullptr;
    if (!n->table)
      ctx_.Fail(Key(k), n->region(), "expected a table [" + Key(k) + "], got " + TypeName(*n->value));
    return n->table.get();
  }

  /// An array of tables (e.g. [[friction.transitions]]); empty when absent.
  std::vector<const toml::table*> TableArray(const std::string& k) {
    const SourceNode* n = Get(k);
    std::vector<const toml::table*> out;
    if (!n) return out;
    if (n->table)
      ctx_.Fail(Key(k), n->region(), "expected an array of tables ([[" + Key(k) + "]]), got a table");
    auto arr = n->value->as_array();
    if (!arr)
      ctx_.Fail(Key(k), n->region(),
                "expected an array of tables ([[" + Key(k) + "]]), got " + TypeName(*n->value));
    for (const toml::node& e : *arr) {
      auto t = e.as_table();
      if (!t) ctx_.Fail(Key(k), e.source(), "expected a table in [[" + Key(k) + "]], got " + TypeName(e));
      out.push_back(t);
    }
    return out;
  }

  /// Reads field f into owner (file units → stored units).
  template <class Owner>
  void Read(const Field<Owner>& f, Owner& owner) {
    const SourceNode* sn = Get(f.key);
    const std::string key = Key(f.key);
    if (sn && sn->table) ctx_.Fail(key, sn->region(), "expected " + Expected(f, owner) + ", got a table");
    const toml::node* n = sn ? sn->value : nullptr;
    const toml::source_region& where = n ? n->source() : region();
    Value v;
    if (!n) {
      if (f.default_value) {
        v = *f.default_value;
      } else if (f.default_of) {
        v = f.default_of(owner);
      } else {
        ctx_.Fail(key, region(), "missing required key (" + Expected(f, owner) + ")");
      }
    } else {
      v = FromNode(f, owner, *n, key);
    }
    if (f.type == Type::kNumber) {
      const double d = std::get<double>(v);
      const Range r = f.range_of ? f.range_of(owner) : f.range;
      if (!r.Contains(d)) {
        // A range that depends on other keys says so ("(0, 2.702), and `< wheelbase_m`").
        ctx_.Fail(key, where,
                  "value " + FormatNumber(d) + " is out of range; allowed " + r.Text() +
                      (f.range_of && f.range_text.empty() ? f.range_note : std::string()));
      }
      v = d * f.scale;
    } else if (f.type == Type::kInteger) {
      const long long i = std::get<long long>(v);
      if (!(static_cast<double>(i) >= f.range.lo && static_cast<double>(i) <= f.range.hi)) {
        ctx_.Fail(
            key, where,
            "value " + std::to_string(i) + " is out of range; allowed " + schema::IntegerRangeText(f.range));
      }
    } else if (f.type == Type::kChoice) {
      const std::string& s = std::get<std::string>(v);
      bool ok = false;
      for (const auto& c : f.choices) ok = ok || c.name == s;
      if (!ok) ctx_.Fail(key, where, "value \"" + s + "\" is not allowed; one of " + QuotedList(f.choices));
    }
    f.set(owner, v);
  }

  void Finish() const {
    if (!table_) return;
    for (const auto& [k, node] : table_->entries) {
      if (!seen_.count(k)) {
        std::string known;
        for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
        ctx_.Fail(Key(k), node.key_region.begin.line > 0 ? node.key_region : node.region(),
                  "unknown key (known keys here: " + known + ")");
      }
    }
  }

 private:
  template <class Owner>
  std::string Expected(const Field<Owner>& f, const Owner& owner) const {
    switch (f.type) {
      case Type::kNumber:
        return "a number in " + (f.range_of ? f.range_of(owner) : f.range).Text();
      case Type::kInteger:
        return "an integer in " + schema::IntegerRangeText(f.range);
      case Type::kBoolean:
        return "true or false";
      case Type::kString:
        return "a string";
      case Type::kChoice:
        return "a string: one of " + QuotedList(f.choices);
    }
    return "";
  }

  template <class Owner>
  Value FromNode(const Field<Owner>& f, const Owner& owner, const toml::node& n,
                 const std::string& key) const {
    const std::string got = TypeName(n) + " (" + Repr(n) + ")";
    switch (f.type) {
      case Type::kNumber:
        if (auto d = n.as_floating_point()) return d->get();
        if (auto i = n.as_integer()) return static_cast<double>(i->get());
        ctx_.Fail(key, n.source(), "expected " + Expected(f, owner) + ", got " + got);
      case Type::kInteger:
        if (auto i = n.as_integer()) return static_cast<long long>(i->get());
        ctx_.Fail(key, n.source(), "expected " + Expected(f, owner) + ", got " + got);
      case Type::kBoolean:
        if (auto b = n.as_boolean()) return b->get();
        ctx_.Fail(key, n.source(), "expected true or false, got " + got);
      case Type::kString:
        if (auto s = n.as_string()) return s->get();
        ctx_.Fail(key, n.source(), "expected a string, got " + got);
      case Type::kChoice:
        if (auto s = n.as_string()) return s->get();
        ctx_.Fail(key, n.source(), "expected a string (one of " + QuotedList(f.choices) + "), got " + got);
    }
    ctx_.Fail(key, n.source(), "unreadable value");
  }

  const Context& ctx_;
  const SourceTable* table_;
  std::string prefix_;
  std::set<std::string> seen_;
};

/// Rules between keys report at the value (or the table) the tree has for the key.
class TreeRules : public schema::RuleContext {
 public:
  TreeRules(const Context& ctx, const SourceTable& root) : ctx_(ctx), root_(root) {}

  [[noreturn]] void AtKey(const std::string& key, const std::string& message) const override {
    ctx_.Fail(key, Locate(key, true), message);
  }
  [[noreturn]] void AtTable(const std::string& key, const std::string& message) const override {
    ctx_.Fail(key, Locate(key, false), message);
  }

 private:
  // "friction.transitions[1].at_m": the value if present (at_key), else the innermost
  // table on the path that exists; a swept key: its sweep value.
  toml::source_region Locate(const std::string& key, bool at_key) const {
    if (auto it = ctx_.overridden.find(key); it != ctx_.overridden.end()) return it->second;
    toml::source_region best = root_.region;
    const SourceTable* t = &root_;
    const toml::table* elem = nullptr;
    std::stringstream ss(key);
    std::string part;
    std::vector<std::string> parts;
    while (std::getline(ss, part, '.')) parts.push_back(part);
    for (size_t i = 0; i < parts.size(); ++i) {
      std::string name = parts[i];
      int index = -1;
      if (const size_t b = name.find('['); b != std::string::npos) {
        index = std::atoi(name.c_str() + b + 1);
        name = name.substr(0, b);
      }
      const bool last = i + 1 == parts.size();
      if (elem) {
        const toml::node* n = elem->get(name);
        if (n && (at_key || !last)) best = n->source();
        return best;
      }
      const SourceNode* n = t ? t->Find(name) : nullptr;
      if (!n) return best;
      if (n->table) {
        best = n->table->region;
        t = n->table.get();
        continue;
      }
      if (index >= 0 && n->value->as_array()) {
        const toml::array& arr = *n->value->as_array();
        if (index < static_cast<int>(arr.size()) && arr[index].as_table()) {
          elem = arr[index].as_table();
          best = elem->source();
          t = nullptr;
          continue;
        }
        return n->region();
      }
      if (at_key || !last) best = n->region();
      return best;
    }
    return best;
  }

  const Context& ctx_;
  const SourceTable& root_;
};

/// Reads `table`'s fields from the tree into s; Finish() unless arrays follow.
void ReadTable(const Context& ctx, const TableSchema& t, const SourceTable* tree, Scenario& s) {
  TableReader r(ctx, tree, t.name);
  for (const Field<Scenario>& f : t.fields) r.Read(f, s);
  if (t.name == "friction") {
    int i = 0;
    for (const toml::table* e : r.TableArray("transitions")) {
      auto et = Build(*e);
      TableReader er(ctx, et.get(), "friction.transitions[" + std::to_string(i++) + "]");
      gp::EnvelopeStep step;
      for (const auto& f : schema::TransitionFields()) er.Read(f, step);
      er.Finish();
      s.friction.envelope.steps.push_back(step);
    }
    i = 0;
    for (const toml::table* e : r.TableArray("observations")) {
      auto et = Build(*e);
      TableReader er(ctx, et.get(), "friction.observations[" + std::to_string(i++) + "]");
      gp::FrictionObservation ob;
      for (const auto& f : schema::ObservationFields()) er.Read(f, ob);
      er.Finish();
      s.friction.observations.push_back(ob);
    }
    i = 0;
    for (const toml::table* e : r.TableArray("reports")) {
      auto et = Build(*e);
      TableReader er(ctx, et.get(), "friction.reports[" + std::to_string(i++) + "]");
      FrictionReport rep;
      for (const auto& f : schema::ReportFields()) {
        if (f.key != "mu" || et->Find("mu")) er.Read(f, rep);  // no mu: simulated from the truth
      }
      er.Finish();
      s.reports.push_back(rep);
    }
    i = 0;
    for (const toml::table* e : r.TableArray("alternatives")) {
      auto et = Build(*e);
      TableReader er(ctx, et.get(), "friction.alternatives[" + std::to_string(i++) + "]");
      FrictionAlternative alt;
      for (const auto& f : schema::AlternativeFields()) er.Read(f, alt);
      er.Finish();
      s.alternatives.push_back(alt);
    }
  }
  r.Finish();
}

bool IsVehicleName(const std::string& v) {
  if (v.empty()) return false;
  for (unsigned char c : v) {
    if (!(std::isalnum(c) || c == '_' || c == '-')) return false;
  }
  return true;
}

/// The [vehicle] table of the vehicle file `written` (a name or a path), resolved.
std::shared_ptr<SourceTable> VehicleFileTable(LoadState& st, const Context& ctx, const SourceNode& ref,
                                              const std::string& written) {
  const toml::source_region& r = ref.region();
  const std::string at = ctx.At(r);
  const fs::path dir = fs::path(r.path && !r.path->empty() ? *r.path : ctx.file).parent_path();
  fs::path path;
  if (IsVehicleName(written)) {
    std::vector<fs::path> candidates = {dir / "vehicles", dir / ".." / "vehicles"};
    for (const fs::path& d : st.options.vehicle_dirs) candidates.push_back(d);
    std::string looked;
    std::error_code ec;
    for (const fs::path& d : candidates) {
      const fs::path p = (d / (written + ".toml")).lexically_normal();
      looked += (looked.empty() ? "" : ", ") + p.string();
      if (path.empty() && fs::is_regular_file(p, ec)) path = p;
    }
    if (path.empty()) {
      throw ScenarioError(at + ": key 'scenario.vehicle': no vehicle \"" + written + "\" (looked for " +
                          looked + ")");
    }
  } else if (written.size() > 5 && written.substr(written.size() - 5) == ".toml") {
    path = (dir / written).lexically_normal();
  } else {
    throw ScenarioError(
        at + ": key 'scenario.vehicle': \"" + written +
        "\" is neither a vehicle name (letters, digits, _ and -, e.g. \"suv\") nor a path ending in .toml");
  }
  const std::string key = Normal(path);
  if (auto it = st.chains.find(key); it != st.chains.end()) return it->second;
  const std::string text = ReadReferencedFile(path, at, "scenario.vehicle", written);
  const std::string name = path.string();
  const toml::table& root = ParseText(st, text, name, "a vehicle file with a [vehicle] table");
  auto tree = ResolveExtends(st, root, name, {}, "a vehicle file with a [vehicle] table");
  Context vctx{name, {}};
  TableReader vr(vctx, tree.get(), "");
  const SourceTable* vt = vr.SubTable("vehicle");
  vr.Get("description");
  if (const SourceNode* d = tree->Find("description"); d && (!d->value || !d->value->as_string())) {
    vctx.Fail("description", d->region(), "expected a string");
  }
  vr.Finish();
  if (!vt) throw ScenarioError(name + ":1:1: missing required table [vehicle] (a vehicle file holds one)");
  auto out = Clone(*vt);
  st.chains[key] = out;
  return out;
}

/// The folder a path written at `r` is relative to: that of the file the value came from.
fs::path FolderOf(const toml::source_region& r, const Context& ctx) {
  return fs::path(r.path && !r.path->empty() ? *r.path : ctx.file).parent_path();
}

/// A data file a scenario names: read once per load; its text joins the files whose content
/// hashes make the scenario's identity (a changed CSV is another scenario, as a changed
/// vehicle file is).
const std::string& DataFile(LoadState& st, const fs::path& path, const std::string& at,
                            const std::string& key, const std::string& written) {
  const std::string norm = Normal(path);
  if (auto it = st.data_files.find(norm); it != st.data_files.end()) return it->second;
  std::string text = ReadReferencedFile(path, at, key, written, kDataFileLimit);
  st.files.emplace_back(path.string(), text);
  return st.data_files.emplace(norm, std::move(text)).first->second;
}

template <class Owner>
schema::Range RangeOfKey(const std::vector<Field<Owner>>& fields, const std::string& key) {
  for (const Field<Owner>& f : fields) {
    if (f.key == key) return f.range;
  }
  throw std::logic_error("no field " + key);
}

/// friction.observations_csv: its rows after the TOML file's own observations (3 columns) or
/// reports (with age_s), each value range-checked as the same key in TOML.
void ReadObservationFile(LoadState& st, const Context& ctx, const SourceTable& friction, Scenario& s) {
  if (s.observations_csv.empty()) return;
  const SourceNode& ref = *friction.Find("observations_csv");
  const fs::path path = (FolderOf(ref.region(), ctx) / s.observations_csv).lexically_normal();
  const std::string& text =
      DataFile(st, path, ctx.At(ref.region()), "friction.observations_csv", s.observations_csv);
  const auto& obs = schema::ObservationFields();
  const auto& rep = schema::ReportFields();
  const std::vector<CsvColumn> columns = {{"at_m", true, RangeOfKey(obs, "at_m"), ""},
                                          {"mu", true, RangeOfKey(obs, "mu"), ""},
                                          {"noise_std", true, RangeOfKey(obs, "noise_std"), ""},
                                          {"age_s", false, RangeOfKey(rep, "age_s"), ""}};
  const std::string file = path.string();
  const CsvRows rows = ParseNumericCsv(text, file, columns);
  s.data_hashes["friction.observations_csv"] = ContentHash(text);
  if (!rows.present[3]) {
    s.friction.observations.reserve(s.friction.observations.size() + rows.rows.size());
    for (const std::vector<double>& r : rows.rows) s.friction.observations.push_back({r[0], r[1], r[2]});
    s.observations_from_csv = rows.rows.size();
    return;
  }
  const schema::Range noise = RangeOfKey(rep, "noise_std");
  for (size_t i = 0; i < rows.rows.size(); ++i) {
    const std::vector<double>& r = rows.rows[i];
    if (!noise.Contains(r[2])) {
      throw ScenarioError(rows.Where(file, i, 2, columns) + "value " + FormatNumber(r[2]) +
                          " is out of range; allowed " + noise.Text() +
                          " (a file with an age_s column holds fleet reports, as [[friction.reports]])");
    }
    FrictionReport report;
    report.at_m = r[0];
    report.mu = r[1];
    report.noise_std = r[2];
    report.age_s = r[3];
    s.reports.push_back(report);
  }
  s.reports_from_csv = rows.rows.size();
}

/// One measured profile file (truth.profile_csv, a file of truth.profiles_dir) on the
/// scenario's truth grid: that of TruthGridOf (sim/studies/rare_event.cpp), [initial_position_m − 10,
/// initial_position_m + road_length_m] at friction_grid_step_m.
MeasuredRoad ReadProfile(const std::string& text, const std::string& file, const Scenario& s) {
  const std::vector<CsvColumn> columns = {{"s_m", true, schema::Position(), ""},
                                          {"mu", true, schema::ClosedOpen(0.0, 10.0), ""}};
  const CsvRows rows = ParseNumericCsv(text, file, columns);
  if (rows.rows.empty())
    throw ScenarioError(file + ": no points after the header (expected one `s_m,mu` per line)");
  std::vector<double> at, mu;
  for (size_t i = 0; i < rows.rows.size(); ++i) {
    const double x = rows.rows[i][0];
    if (i > 0 && !(x > at.back())) {
      throw ScenarioError(rows.Where(file, i, 0, columns) + "value " + FormatNumber(x) +
                          " is not greater than the previous point's " + FormatNumber(at.back()) + " (line " +
                          std::to_string(rows.lines[i - 1]) + "); s_m must increase strictly");
    }
    at.push_back(x);
    mu.push_back(rows.rows[i][1]);
  }
  const double from = s.initial_position_m, to = s.initial_position_m + s.sim.road_length_m;
  if (!(at.front() <= from && at.back() >= to)) {
    throw ScenarioError(
        file + ": the profile covers s in [" + FormatNumber(at.front()) + ", " + FormatNumber(at.back()) +
        "] m; the runs need [" + FormatNumber(from) + ", " + FormatNumber(to) +
        "] m (scenario.initial_position_m to + sim.road_length_m): extend the profile or shorten "
        "sim.road_length_m");
  }
  return {file, gp::ProfileOnGrid(at, mu, from - 10.0, to, s.sim.friction_grid_step_m)};
}

/// truth.profile_csv / truth.profiles_dir: the measured roads, in the order the runs drive them.
void ReadTruthProfiles(LoadState& st, const Context& ctx, const SourceTable* truth, Scenario& s) {
  if (s.truth_profile_csv.empty() && s.truth_profiles_dir.empty()) return;
  auto roads = std::make_shared<std::vector<MeasuredRoad>>();
  if (!s.truth_profile_csv.empty()) {
    const SourceNode& ref = *truth->Find("profile_csv");
    const fs::path path = (FolderOf(ref.region(), ctx) / s.truth_profile_csv).lexically_normal();
    const std::string& text =
        DataFile(st, path, ctx.At(ref.region()), "truth.profile_csv", s.truth_profile_csv);
    roads->push_back(ReadProfile(text, path.string(), s));
    s.data_hashes["truth.profile_csv"] = ContentHash(text);
  } else {
    const SourceNode& ref = *truth->Find("profiles_dir");
    const std::string at = ctx.At(ref.region());
    const fs::path dir = (FolderOf(ref.region(), ctx) / s.truth_profiles_dir).lexically_normal();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      ctx.Fail("truth.profiles_dir", ref.region(),
               "no such folder \"" + s.truth_profiles_dir + "\" (looked for " + dir.string() + ")");
    }
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file(ec) && e.path().extension() == ".csv")
        names.push_back(e.path().filename().string());
    }
    if (ec) ctx.Fail("truth.profiles_dir", ref.region(), dir.string() + " cannot be read: " + ec.message());
    std::sort(names.begin(), names.end());
    if (names.empty()) ctx.Fail("truth.profiles_dir", ref.region(), dir.string() + " holds no *.csv file");
    std::string identity;
    for (const std::string& name : names) {
      const fs::path path = dir / name;
      const std::string& text =
          DataFile(st, path, at, "truth.profiles_dir", (fs::path(s.truth_profiles_dir) / name).string());
      roads->push_back(ReadProfile(text, path.string(), s));
      identity += name + " " + ContentHash(text) + "\n";
    }
    s.data_hashes["truth.profiles_dir"] = ContentHash(identity);
  }
  s.measured_truth = std::move(roads);
}

/// The surface class table: one TOML table per surface code with `lower`, `upper` and an
/// optional `description`; errors at file:line:column of the value.
std::vector<SurfaceClass> ReadSurfaceClasses(LoadState& st, const fs::path& path, const std::string& at,
                                             const std::string& written) {
  const std::string norm = Normal(path);
  const std::string text = ReadReferencedFile(path, at, "road.surface_classes", written);
  const std::string name = path.string();
  const toml::table* root = nullptr;
  if (auto it = st.data_files.find(norm); it == st.data_files.end()) {
    root = &ParseText(st, text, name, "a surface class table (one [code] table per surface code)");
    st.data_files.emplace(norm, text);
  } else {
    st.documents.push_back(toml::parse(text, name));
    root = &st.documents.back();
  }
  Context cctx{name, {}};
  std::vector<SurfaceClass> classes;
  for (auto&& [code, node] : *root) {
    const std::string key(code.str());
    const toml::table* t = node.as_table();
    if (!t)
      cctx.Fail(key, node.source(),
                "expected a table [" + key + "] with lower and upper, got " + TypeName(node));
    SurfaceClass c;
    c.code = key;
    for (auto&& [k, v] : *t) {
      const std::string kk(k.str());
      if (kk == "description") {
        if (!v.as_string()) cctx.Fail(key + "." + kk, v.source(), "expected a string");
        continue;
      }
      if (kk != "lower" && kk != "upper") {
        cctx.Fail(key + "." + kk, k.source(), "unknown key (known keys here: description, lower, upper)");
      }
      const std::optional<double> d = v.value<double>();
      if (!d || !v.is_number())
        cctx.Fail(key + "." + kk, v.source(), "expected a number in (0, 10), got " + TypeName(v));
      if (!schema::Open(0.0, 10.0).Contains(*d)) {
        cctx.Fail(key + "." + kk, v.source(),
                  "value " + FormatNumber(*d) + " is out of range; allowed (0, 10)");
      }
      (kk == "lower" ? c.lower : c.upper) = *d;
    }
    if (!t->get("lower") || !t->get("upper")) cctx.Fail(key, t->source(), "missing key lower or upper");
    if (c.lower > c.upper) {
      cctx.Fail(key + ".lower", t->get("lower")->source(),
                "lower " + FormatNumber(c.lower) + " must be <= upper " + FormatNumber(c.upper));
    }
    classes.push_back(c);
  }
  if (classes.empty()) throw ScenarioError(name + ": the class table has no surface code");
  return classes;
}

/// [road] opendrive: the friction envelopes along the driven lane and the road length.
void ReadOpenDrive(LoadState& st, const Context& ctx, const std::map<std::string, const SourceTable*>& trees,
                   Scenario& s) {
  const SourceTable* road = trees.at("road");
  const RoadOptions& o = s.road;
  if (o.opendrive.empty()) {
    if (road && !road->entries.empty()) {
      ctx.Fail("road", road->entries.front().second.region(),
               "the [road] keys have no use without road.opendrive (the OpenDRIVE file to read)");
    }
    return;
  }
  const SourceNode& ref = *road->Find("opendrive");
  if (o.road_id.empty())
    ctx.Fail("road.road_id", road->region, "missing key (with road.opendrive: the <road id> driven)");
  const fs::path path = (FolderOf(ref.region(), ctx) / o.opendrive).lexically_normal();
  const std::string& text = DataFile(st, path, ctx.At(ref.region()), "road.opendrive", o.opendrive);
  const std::string file = path.string();
  const OpenDriveLane lane = ReadOpenDriveLane(text, file, o.road_id, o.lane_id, o.follow_successors);
  s.data_hashes["road.opendrive"] = ContentHash(text);
  s.opendrive_roads = lane.road_ids;

  // The road length is the file's.
  if (const SourceTable* sim = trees.at("sim"); sim && sim->Find("road_length_m")) {
    ctx.Fail("sim.road_length_m", sim->Find("road_length_m")->region(),
             "the road length comes from road.opendrive (" + FormatNumber(lane.length_m) + " m in " +
                 o.opendrive + "); remove this key");
  }
  if (!(s.initial_position_m >= 0.0 && s.initial_position_m < lane.length_m)) {
    const SourceTable* sc = trees.at("scenario");
    const SourceNode* n = sc ? sc->Find("initial_position_m") : nullptr;
    ctx.Fail("scenario.initial_position_m", n ? n->region() : sc->region,
             "initial_position_m " + FormatNumber(s.initial_position_m) +
                 " is not on the OpenDRIVE road [0, " + FormatNumber(lane.length_m) + ") m");
  }
  s.sim.road_length_m = lane.length_m - s.initial_position_m;
  if (!lane.HasMaterials()) return;  // [friction] as written

  if (!s.friction.envelope.steps.empty()) {
    const SourceNode* tr = trees.at("friction")->Find("transitions");
    ctx.Fail("friction.transitions", tr->region(),
             "the envelopes come from the <material> records of " + o.opendrive +
                 "; [[friction.transitions]] would be overwritten (remove them, or drive a lane without "
                 "materials)");
  }
  MaterialMapping mapping;
  mapping.by_surface = o.by_surface;
  mapping.half_width = o.friction_half_width;
  mapping.transition_width_m = o.transition_width_m;
  if (o.by_surface) {
    if (!o.surface_classes.empty()) {
      const SourceNode& cref = *road->Find("surface_classes");
      const fs::path cpath = (FolderOf(cref.region(), ctx) / o.surface_classes).lexically_normal();
      mapping.classes = ReadSurfaceClasses(st, cpath, ctx.At(cref.region()), o.surface_classes);
      s.data_hashes["road.surface_classes"] = ContentHash(st.data_files.at(Normal(cpath)));
    } else {
      const SourceNode* mref = road->Find("mapping");
      if (st.options.surface_classes.empty()) {
        ctx.Fail("road.mapping", mref ? mref->region() : road->region,
                 "\"surface\" needs a class table: give road.surface_classes (the shipped one is "
                 "assets/roads/surface_classes.toml)");
      }
      mapping.classes =
          ReadSurfaceClasses(st, st.options.surface_classes, ctx.At(mref ? mref->region() : road->region),
                             st.options.surface_classes.string());
      s.data_hashes["road.surface_classes"] =
          ContentHash(st.data_files.at(Normal(st.options.surface_classes)));
    }
  }
  s.friction.envelope = LaneEnvelope(lane, mapping, s.friction.envelope, file);
}

Scenario ReadScenario(LoadState& st, const Context& ctx, const SourceTable& root_tree) {
  Scenario s;
  TableReader root(ctx, &root_tree, "");
  std::map<std::string, const SourceTable*> trees;
  for (const TableSchema& t : schema::ScenarioTables()) trees[t.name] = root.SubTable(t.name);
  if (!trees["scenario"]) {
    throw ScenarioError(ctx.file +
                        ":1:1: missing required table [scenario] (keys name, mode, initial_speed_kph)");
  }
  if (!trees["friction"]) {
    throw ScenarioError(ctx.file + ":1:1: missing required table [friction] (keys lower, upper, ...)");
  }
  ReadTable(ctx, *schema::FindTable("scenario"), trees["scenario"], s);
  // The vehicle comes first: controller.lag_s and drag_per_m default to its values.
  std::shared_ptr<SourceTable> vehicle;
  if (!s.vehicle_name.empty()) {
    vehicle = VehicleFileTable(st, ctx, *trees["scenario"]->Find("vehicle"), s.vehicle_name);
    if (trees["vehicle"]) vehicle = Merge(*vehicle, *trees["vehicle"]);
  }
  ReadTable(ctx, *schema::FindTable("vehicle"), vehicle ? vehicle.get() : trees["vehicle"], s);
  for (const TableSchema& t : schema::ScenarioTables()) {
    if (t.name != "scenario" && t.name != "vehicle") ReadTable(ctx, t, trees[t.name], s);
  }
  ReadObservationFile(st, ctx, *trees["friction"], s);
  ReadOpenDrive(st, ctx, trees, s);
  TreeRules rules(ctx, root_tree);
  for (const TableSchema& t : schema::ScenarioTables()) {
    if (t.rules) t.rules(s, rules);
  }
  // After the rules: they bound the truth grid the profiles are read onto.
  ReadTruthProfiles(st, ctx, trees["truth"], s);
  root.Get("sweep");  // handled by the caller
  root.Get("extends");
  root.Finish();
  s.controller.Validate();
  s.vehicle.Validate();
  return s;
}

std::vector<std::string> SplitDots(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

std::string DefaultLabel(const std::string& key, const toml::node& v) {
  std::string last = SplitDots(key).back();
  std::string value;
  if (auto s = v.as_string()) {
    value = s->get();
  } else if (auto b = v.as_boolean()) {
    value = b->get() ? "yes" : "no";
  } else {
    value = Repr(v);
  }
  return last + " " + value;
}

std::string ValueText(const toml::node& v) {
  if (auto s = v.as_string()) return "\"" + s->get() + "\"";
  if (auto f = v.as_floating_point()) return FormatNumber(f->get());
  return Repr(v);
}

/// The tree as one TOML table (values copied; for the resolved text).
toml::table ToToml(const SourceTable& t) {
  toml::table out;
  for (const auto& entry : t.entries) {
    const std::string& k = entry.first;  // (clang 14 cannot capture a structured binding)
    if (entry.second.table) {
      out.insert(k, ToToml(*entry.second.table));
    } else {
      entry.second.value->visit([&](auto&& v) { out.insert(k, v); });
    }
  }
  return out;
}

/// The file as given when it used no other file, else the resolved scenario with a header
/// naming every file read and its content hash.
std::string ResolvedToml(const SourceTable& tree) {
  auto copy = Clone(tree);
  copy->Erase("extends");
  std::ostringstream o;
  o << toml::toml_formatter(ToToml(*copy)) << '\n';
  return o.str();
}

std::string SourceText(const LoadState& st, const SourceTable& tree, const std::string& text) {
  if (st.files.size() <= 1) return text;
  std::ostringstream o;
  o << "# Resolved by fasp from these files (the scenario, its bases, vehicle files), with content hashes:\n";
  // Named relative to the scenario's own folder where they can be (for a reader; the hash
  // does not use the names, see SourceHash).
  std::error_code ec;
  const fs::path home = fs::absolute(fs::path(st.files.front().first), ec).parent_path().lexically_normal();
  for (const auto& [name, body] : st.files) {
    const fs::path abs = fs::absolute(fs::path(name), ec).lexically_normal();
    const fs::path rel = abs.lexically_relative(home);
    o << "#   " << (rel.empty() ? abs : rel).generic_string() << "  " << ContentHash(body) << '\n';
  }
  o << ResolvedToml(tree);
  return o.str();
}

// The identity hashed into scenario_hash: the same as SourceText without the file names.
std::string SourceHash(const LoadState& st, const SourceTable& tree, const std::string& text) {
  if (st.files.size() <= 1) return ContentHash(text);
  std::string identity = "# Resolved by fasp from files with content hashes:\n";
  for (const auto& file : st.files) identity += "#   " + ContentHash(file.second) + '\n';
  return ContentHash(identity + ResolvedToml(tree));
}

}  // namespace

std::string ScenarioHash(const Scenario& scenario) {
  return scenario.source_hash.empty() ? ContentHash(scenario.source_text) : scenario.source_hash;
}

std::string ContentHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string Slug(const std::string& label) {
  std::string out;
  bool dash = false;
  for (unsigned char c : label) {
    if (std::isalnum(c) || c == '.') {
      if (dash && !out.empty()) out += '-';
      out += static_cast<char>(std::tolower(c));
      dash = false;
    } else {
      dash = true;
    }
  }
  return out.empty() ? "default" : out;
}

ScenarioSet ParseScenario(const std::string& text, const std::string& source_name,
                          const ReadOptions& options) {
  LoadState st;
  st.options = options;
  const std::string what = "a TOML scenario with [scenario] and [friction]";
  const toml::table& top = ParseText(st, text, source_name, what);
  const std::shared_ptr<SourceTable> tree = ResolveExtends(st, top, source_name, {}, what);

  ScenarioSet set;
  Context base_ctx{source_name, {}};
  set.base = ReadScenario(st, base_ctx, *tree);

  // [[sweep]]: key, values, optional labels.
  struct Axis {
    std::string key;
    std::vector<const toml::node*> values;
    std::vector<std::string> labels;
  };
  std::vector<Axis> axes;
  if (const SourceNode* sn = tree->Find("sweep")) {
    if (sn->table)
      base_ctx.Fail("sweep", sn->region(), "expected an array of tables ([[sweep]]), got a table");
    auto arr = sn->value->as_array();
    if (!arr)
      base_ctx.Fail("sweep", sn->region(),
                    "expected an array of tables ([[sweep]]), got " + TypeName(*sn->value));
    int i = 0;
    for (const toml::node& e : *arr) {
      std::string prefix = "sweep[" + std::to_string(i++) + "]";
      auto t = e.as_table();
      if (!t) base_ctx.Fail(prefix, e.source(), "expected a table, got " + TypeName(e));
      Axis axis;
      for (auto&& [k, v] : *t) {
        std::string ks(k.str());
        if (ks != "key" && ks != "values" && ks != "labels") {
          base_ctx.Fail(prefix + "." + ks, k.source(), "unknown key (known keys here: key, values, labels)");
        }
      }
      const toml::node* key = t->get("key");
      if (!key || !key->as_string()) {
        base_ctx.Fail(prefix + ".key", key ? key->source() : t->source(),
                      "expected a string naming a scenario key, e.g. \"controller.risk\"");
      }
      axis.key = key->as_string()->get();
      const toml::node* values = t->get("values");
      if (!values || !values->as_array()) {
        base_ctx.Fail(prefix + ".values", values ? values->source() : t->source(),
                      "expected a non-empty array of values for '" + axis.key + "'");
      }
      for (const toml::node& v : *values->as_array()) {
        if (v.is_table() || v.is_array()) {
          base_ctx.Fail(prefix + ".values", v.source(), "sweep values must be scalars, got " + TypeName(v));
        }
        axis.values.push_back(&v);
      }
      if (axis.values.empty()) {
        base_ctx.Fail(prefix + ".values", values->source(), "empty list: a sweep needs at least one value");
      }
      if (const toml::node* labels = t->get("labels")) {
        auto la = labels->as_array();
        if (!la || la->size() != axis.values.size()) {
          base_ctx.Fail(
              prefix + ".labels", labels->source(),
              "expected an array of " + std::to_string(axis.values.size()) + " strings, one per value");
        }
        for (const toml::node& l : *la) {
          if (!l.as_string())
            base_ctx.Fail(prefix + ".labels", l.source(), "expected a string, got " + TypeName(l));
          axis.labels.push_back(l.as_string()->get());
        }
      } else {
        for (const toml::node* v : axis.values) axis.labels.push_back(DefaultLabel(axis.key, *v));
      }
      auto parts = SplitDots(axis.key);
      if (parts.size() != 2 || parts[0] == "sweep" || parts[0].empty() || parts[1].empty()) {
        base_ctx.Fail(
            prefix + ".key", key->source(),
            "'" + axis.key + "' is not a sweepable key; use <table>.<key>, e.g. \"controller.risk\"");
      }
      for (const Axis& other : axes) {
        if (other.key == axis.key)
          base_ctx.Fail(prefix + ".key", key->source(), "'" + axis.key + "' is swept twice");
      }
      axes.push_back(std::move(axis));
    }
  }

  for (const Axis& a : axes) set.axes.push_back({a.key, a.labels});
  if (axes.empty()) {
    set.combinations.push_back(set.base);
  } else {
    // Full factorial, first axis slowest.
    std::vector<size_t> idx(axes.size(), 0);
    bool more = true;
    while (more) {
      auto copy = Clone(*tree);
      copy->Erase("sweep");
      Context ctx{source_name, {}};
      std::string label;
      std::vector<std::pair<std::string, std::string>> overrides;
      for (size_t a = 0; a < axes.size(); ++a) {
        const Axis& axis = axes[a];
        auto parts = SplitDots(axis.key);
        const toml::node& v = *axis.values[idx[a]];
        SourceNode* sub = copy->Find(parts[0]);
        if (sub && !sub->table) ctx.Fail(axis.key, v.source(), "'" + parts[0] + "' is not a table");
        if (!sub) {
          SourceNode fresh;
          fresh.table = std::make_shared<SourceTable>();
          fresh.table->region = v.source();  // a table a sweep creates points at the sweep value
          fresh.key_region = v.source();
          copy->Set(parts[0], std::move(fresh));
          sub = copy->Find(parts[0]);
        }
        SourceNode leaf;
        leaf.value = &v;
        leaf.key_region = v.source();
        sub->table->Set(parts[1], std::move(leaf));
        ctx.overridden[axis.key] = v.source();
        label += (a ? " · " : "") + axis.labels[idx[a]];
        overrides.emplace_back(axis.key, ValueText(v));
      }
      // A swept key that the reader does not know is refused by Finish() like any other.
      Scenario s = ReadScenario(st, ctx, *copy);
      s.label = label;
      s.overrides = overrides;
      set.combinations.push_back(std::move(s));
      for (size_t j = 0; j + 1 < set.combinations.size(); ++j) {
        if (Slug(set.combinations[j].label) == Slug(set.combinations.back().label)) {
          throw ScenarioError(source_name + ": sweep labels \"" + set.combinations[j].label + "\" and \"" +
                              set.combinations.back().label + "\" map to the same output folder \"" +
                              Slug(set.combinations.back().label) + "\"; give the values distinct labels");
        }
      }
      size_t a = axes.size();
      more = false;
      while (a > 0) {
        --a;
        if (++idx[a] < axes[a].values.size()) {
          more = true;
          break;
        }
        idx[a] = 0;
      }
    }
  }

  // Every file read (bases, vehicle files of every combination) is known now.
  const std::string source_text = SourceText(st, *tree, text);
  const std::string source_hash = SourceHash(st, *tree, text);
  std::vector<std::string> files;
  for (const auto& [name, body] : st.files) files.push_back(name);
  for (Scenario* s : [&] {
         std::vector<Scenario*> all{&set.base};
         for (Scenario& c : set.combinations) all.push_back(&c);
         return all;
       }()) {
    s->source_path = source_name;
    s->source_text = source_text;
    s->source_hash = source_hash;
    s->source_files = files;
  }
  return set;
}

ScenarioSet LoadScenarioFile(const std::filesystem::path& path, const ReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw ScenarioError(path.string() + ": no such file (expected a TOML scenario file)");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw ScenarioError(path.string() + ": is a directory, not a scenario file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string() + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), path.string(), options);
}

std::vector<std::pair<std::string, std::string>> EffectiveParameters(const Scenario& s) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const TableSchema& t : schema::ScenarioTables()) {
    if (t.listed && !t.listed(s)) continue;
    for (const Field<Scenario>& f : t.fields) {
      if (f.listed && !f.listed(s)) continue;
      out.emplace_back(t.name + "." + f.key, schema::FileValueText(f, s));
      if (auto h = s.data_hashes.find(t.name + "." + f.key); h != s.data_hashes.end()) {
        out.emplace_back(t.name + "." + f.key + "_content_hash", "\"" + h->second + "\"");
      }
    }
    if (t.name == "friction") {
      for (size_t i = 0; i < s.friction.envelope.steps.size(); ++i) {
        for (const auto& f : schema::TransitionFields()) {
          out.emplace_back("friction.transitions[" + std::to_string(i) + "]." + f.key,
                           schema::FileValueText(f, s.friction.envelope.steps[i]));
        }
      }
      const size_t observations_in_toml =
          s.friction.observations.size() - std::min(s.observations_from_csv, s.friction.observations.size());
      for (size_t i = 0; i < observations_in_toml; ++i) {
        for (const auto& f : schema::ObservationFields()) {
          out.emplace_back("friction.observations[" + std::to_string(i) + "]." + f.key,
                           schema::FileValueText(f, s.friction.observations[i]));
        }
      }
      const size_t reports_in_toml = s.reports.size() - std::min(s.reports_from_csv, s.reports.size());
      for (size_t i = 0; i < reports_in_toml; ++i) {
        for (const auto& f : schema::ReportFields()) {
          if (f.key == "mu" && std::isnan(s.reports[i].mu)) continue;
          out.emplace_back("friction.reports[" + std::to_string(i) + "]." + f.key,
                           schema::FileValueText(f, s.reports[i]));
        }
      }
      for (size_t i = 0; i < s.alternatives.size(); ++i) {
        for (const auto& f : schema::AlternativeFields()) {
          out.emplace_back("friction.alternatives[" + std::to_string(i) + "]." + f.key,
                           schema::FileValueText(f, s.alternatives[i]));
        }
      }
    }
  }
  return out;
}

}  // namespace fasp::sim
