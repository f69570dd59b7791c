// Reading results files (JSON) with errors that name the file, the key and, for syntax
// errors, the parse position (nlohmann/json). Every error is a FileError.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace fasp::results {

/// The whole file as text; throws FileError "<file>: missing" / "cannot read".
std::string ReadTextFile(const std::filesystem::path& file);

/// Parses `text` (the contents of `file`); throws FileError
/// "<file>: invalid JSON at byte N: <parser message>".
nlohmann::json ParseJson(const std::string& text, const std::filesystem::path& file);

/// ReadTextFile + ParseJson, and the top level must be `kind` (object or array).
nlohmann::json ReadJsonFile(const std::filesystem::path& file,
                            nlohmann::json::value_t kind = nlohmann::json::value_t::object);

/// As ReadJsonFile (an object at the top level), keeping the file's key order.
nlohmann::ordered_json ReadOrderedJsonFile(const std::filesystem::path& file);

/// Typed field access: throws FileError "<file>: key '<prefix><key>': expected ..., found ...".
/// `prefix` locates `obj` inside the file (e.g. "rows[2]."), for the message.
class Fields {
 public:
  Fields(const nlohmann::json& obj, std::filesystem::path file, std::string prefix = "");

  const nlohmann::json& Get(const char* key) const;  // must exist
  bool Has(const char* key) const;
  std::string String(const char* key) const;
  std::string StringOr(const char* key, const std::string& fallback) const;
  double Number(const char* key) const;
  std::optional<double> NumberOrNull(const char* key) const;  // null or absent -> nullopt
  std::int64_t Integer(const char* key) const;
  std::uint64_t Unsigned(const char* key) const;
  const nlohmann::json& Object(const char* key) const;
  const nlohmann::json& Array(const char* key) const;
  /// Fields of a nested object obj[key].
  Fields Nested(const char* key) const;
  /// Fields of obj[key][index] (an object inside an array).
  Fields Element(const char* key, std::size_t index) const;

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  const std::filesystem::path& file() const { return file_; }
  const nlohmann::json& value() const { return obj_; }

 private:
  const nlohmann::json& obj_;
  std::filesystem::path file_;
  std::string prefix_;
};

/// obj[key] as a path that stays inside its folder (relative, no "..", not empty); throws
/// FileError naming the key otherwise.
std::string CheckedRelativePath(const Fields& f, const char* key);

}  // namespace fasp::results
