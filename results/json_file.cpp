// Reading JSON results files with file/key/position in every error (see json_file.h).
#include "results/json_file.h"

#include <cmath>
#include <fstream>
#include <iterator>

#include "results/error.h"

namespace fasp::results {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadTextFile(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw FileError(file.string() + ": missing");
  if (!fs::is_regular_file(file, ec)) throw FileError(file.string() + ": not a regular file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file.string() + ": cannot open for reading");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(file.string() + ": read error");
  return text;
}

json ParseJson(const std::string& text, const fs::path& file) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw FileError(file.string() + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  }
}

json ReadJsonFile(const fs::path& file, json::value_t kind) {
  json j = ParseJson(ReadTextFile(file), file);
  if (j.type() != kind) {
    throw FileError(file.string() + ": expected a JSON " +
                    (kind == json::value_t::array ? "array" : "object") + " at the top level, found " +
                    j.type_name());
  }
  return j;
}

nlohmann::ordered_json ReadOrderedJsonFile(const fs::path& file) {
  const std::string text = ReadTextFile(file);
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::ordered_json::parse_error& e) {
    throw FileError(file.string() + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  }
  if (!j.is_object()) {
    throw FileError(file.string() + ": expected a JSON object at the top level, found " + j.type_name());
  }
  return j;
}

Fields::Fields(const json& obj, fs::path file, std::string prefix)
    : obj_(obj), file_(std::move(file)), prefix_(std::move(prefix)) {
  if (!obj_.is_object()) {
    throw FileError(
        file_.string() + ": " +
        (prefix_.empty() ? std::string("top level") : "'" + prefix_.substr(0, prefix_.size() - 1) + "'") +
        ": expected an object, found " + obj_.type_name());
  }
}

void Fields::Fail(const std::string& key, const std::string& what) const {
  throw FileError(file_.string() + ": key '" + prefix_ + key + "': " + what);
}

bool Fields::Has(const char* key) const {
  return obj_.contains(key);
}

const json& Fields::Get(const char* key) const {
  const auto it = obj_.find(key);
  if (it == obj_.end()) Fail(key, "missing");
  return *it;
}

std::string Fields::String(const char* key) const {
  const json& v = Get(key);
  if (!v.is_string()) Fail(key, std::string("expected a string, found ") + v.type_name());
  return v.get<std::string>();
}

std::string Fields::StringOr(const char* key, const std::string& fallback) const {
  return Has(key) ? String(key) : fallback;
}

double Fields::Number(const char* key) const {
  const json& v = Get(key);
  if (!v.is_number()) Fail(key, std::string("expected a number, found ") + v.type_name());
  const double d = v.get<double>();
  if (!std::isfinite(d)) Fail(key, "not finite");
  return d;
}

std::optional<double> Fields::NumberOrNull(const char* key) const {
  if (!Has(key) || Get(key).is_null()) return std::nullopt;
  return Number(key);
}

std::int64_t Fields::Integer(const char* key) const {
  const json& v = Get(key);
  if (!v.is_number_integer()) Fail(key, std::string("expected an integer, found ") + v.type_name());
  return v.get<std::int64_t>();
}

std::uint64_t Fields::Unsigned(const char* key) const {
  const json& v = Get(key);
  if (!v.is_number_unsigned()) {
    Fail(key, std::string("expected a non-negative integer, found ") +
                  (v.is_number_integer() ? "a negative integer" : v.type_name()));
  }
  return v.get<std::uint64_t>();
}

const json& Fields::Object(const char* key) const {
  const json& v = Get(key);
  if (!v.is_object()) Fail(key, std::string("expected an object, found ") + v.type_name());
  return v;
}

const json& Fields::Array(const char* key) const {
  const json& v = Get(key);
  if (!v.is_array()) Fail(key, std::string("expected an array, found ") + v.type_name());
  return v;
}

Fields Fields::Nested(const char* key) const {
  return Fields(Object(key), file_, prefix_ + key + ".");
}

Fields Fields::Element(const char* key, std::size_t index) const {
  const json& arr = Array(key);
  const std::string where = prefix_ + key + "[" + std::to_string(index) + "]";
  if (index >= arr.size()) Fail(key, "index out of range");
  if (!arr[index].is_object()) {
    throw FileError(file_.string() + ": key '" + where + "': expected an object, found " +
                    arr[index].type_name());
  }
  return Fields(arr[index], file_, where + ".");
}

std::string CheckedRelativePath(const Fields& f, const char* key) {
  const std::string s = f.String(key);
  const fs::path p(s);
  bool ok = !s.empty() && p.is_relative() && s.find('\\') == std::string::npos;
  for (const auto& part : p) {
    if (part == "..") ok = false;
  }
  if (!ok) f.Fail(key, "'" + s + "' is not a relative path inside the folder");
  return s;
}

}  // namespace fasp::results
