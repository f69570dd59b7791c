// Field lists of options structs (after Drake's `Serialize(Archive*)`): each
// key of a scenario file is described once — its name in the file, the member it fills, its
// unit, default, allowed range, meaning and paper reference — and that one description
// drives the TOML reader (sim/scenario/scenario.cpp), the effective parameters of reports
// (EffectiveParameters), the key tables of docs/scenarios.md (`fasp keys --markdown`) and
// the defaults test. No TOML here: the reader is the only part that knows the format.
//
// The lists live in sim (sim/scenario/scenario_schema.h) and not next to gp's and controller's
// structs because the key names and file units (`_kph`) are the file's business, which gp and
// controller must not know about (ARCHITECTURE.md); the defaults test ties each list to its
// struct's defaults, so the two cannot drift apart.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace fasp::sim::schema {

/// A value in the file's units: a number, an integer, a boolean or a string (also the name
/// of a choice).
using Value = std::variant<double, long long, bool, std::string>;

enum class Type { kNumber, kInteger, kBoolean, kString, kChoice };

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// An interval in file units; "(a, b)" open, "[a, b]" closed, inf unbounded.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  bool Contains(double v) const {
    if (!std::isfinite(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  /// "(0, inf)", "[1e-12, 1)" (numbers as the shortest text that reads back).
  std::string Text() const;
};
inline Range Open(double lo, double hi) {
  return {lo, hi, true, true};
}
inline Range Closed(double lo, double hi) {
  return {lo, hi, false, false};
}
inline Range OpenClosed(double lo, double hi) {
  return {lo, hi, true, false};
}
inline Range ClosedOpen(double lo, double hi) {
  return {lo, hi, false, true};
}
inline Range Positive() {
  return {0.0, kInf, true, true};
}
inline Range NonNegative() {
  return {0.0, kInf, false, true};
}
/// Road positions [m]. Assumption: within ±1000 km, where double precision still resolves
/// 1e-10 m and the GP integrals stay bounded; far larger positions make them unbounded and
/// the run hangs.
inline Range Position() {
  return Closed(-1e6, 1e6);
}

/// Shortest decimal text of v that reads back to v ("0.1", "2.46e-4", "1000").
std::string FormatNumber(double v);
/// Shortest decimal text d such that d * scale == stored (the value as written in the
/// file, for keys stored in other units: km/h keys are stored as kph * (1 / 3.6)).
std::string FormatScaled(double stored, double scale);
/// A value as TOML/JSON text: numbers as FormatNumber, strings quoted, true/false.
std::string ValueText(const Value& v);
/// "[1, 100000000]": an integer key's closed range, every digit written.
std::string IntegerRangeText(const Range& r);

/// One choice of a kChoice field: its name in the file and the enum value it stands for.
struct Choice {
  std::string name;
  int value;
};

/// One key of a table, bound to a member of Owner (the struct the table fills).
template <class Owner>
struct Field {
  std::string key;
  Type type = Type::kNumber;
  /// The unit in the file ("m", "km/h", "–").
  std::string unit = "–";
  /// stored value = file value * scale (km/h keys: 1 / 3.6). Numbers only.
  double scale = 1.0;
  /// Allowed values in file units (numbers and integers).
  Range range;
  /// Allowed values that depend on other keys of the same scenario (replaces range when
  /// set; range then is what the documentation shows). Numbers only.
  std::function<Range(const Owner&)> range_of;
  std::vector<Choice> choices;
  /// The default in file units; nullopt with default_of unset: required.
  std::optional<Value> default_value;
  /// A default computed from other keys (in file units), e.g. W_j = 10 δs².
  std::function<Value(const Owner&)> default_of;
  /// The documentation's default column when it is not just the value.
  std::string default_note;
  /// Text appended to the documentation's range column (", and `lower <= upper`").
  std::string range_note;
  /// The documentation's range text when not range.Text() (e.g. "[`plant_step_s`, 10]").
  std::string range_text;
  /// Why the struct's own default differs from the file's (empty: they agree, and the
  /// defaults test checks that).
  std::string struct_default_differs;
  std::string meaning;
  std::string paper;
  /// The member, in stored units (km/h keys in m/s; choices as their names).
  std::function<Value(const Owner&)> get;
  std::function<void(Owner&, const Value&)> set;
  /// When set: the effective parameters (reports, summaries) list the key only where this
  /// is true, so a key added later leaves the summaries of files without it byte for byte.
  std::function<bool(const Owner&)> listed;

  bool required() const { return !default_value && !default_of; }

  Field&& Scale(double s) && {
    scale = s;
    return std::move(*this);
  }
  Field&& Default(Value v) && {
    default_value = std::move(v);
    return std::move(*this);
  }
  Field&& DefaultOf(std::function<Value(const Owner&)> f, std::string note) && {
    default_of = std::move(f);
    default_note = std::move(note);
    return std::move(*this);
  }
  Field&& DefaultNote(std::string note) && {
    default_note = std::move(note);
    return std::move(*this);
  }
  Field&& RangeNote(std::string note) && {
    range_note = std::move(note);
    return std::move(*this);
  }
  Field&& RangeOf(std::function<Range(const Owner&)> f) && {
    range_of = std::move(f);
    return std::move(*this);
  }
  Field&& RangeText(std::string t) && {
    range_text = std::move(t);
    return std::move(*this);
  }
  Field&& ListedWhen(std::function<bool(const Owner&)> f) && {
    listed = std::move(f);
    return std::move(*this);
  }
  Field&& StructDefaultDiffers(std::string why) && {
    struct_default_differs = std::move(why);
    return std::move(*this);
  }
  Field&& Doc(std::string m, std::string p) && {
    meaning = std::move(m);
    paper = std::move(p);
    return std::move(*this);
  }
};

namespace internal {
// Follows a chain of member pointers: Member(o, &A::b, &B::c) is o.b.c.
template <class Owner, class... P>
decltype(auto) Member(Owner& o, P... path) {
  return (o.*....*path);
}
}  // namespace internal

/// A number key bound to owner.*path...; `unit` is the file's unit.
template <class Owner, class... P>
Field<Owner> Number(std::string key, std::string unit, Range range, P... path) {
  Field<Owner> f;
  f.key = std::move(key);
  f.type = Type::kNumber;
  f.unit = std::move(unit);
  f.range = range;
  f.get = [=](const Owner& o) { return Value(static_cast<double>(internal::Member(o, path...))); };
  f.set = [=](Owner& o, const Value& v) { internal::Member(o, path...) = std::get<double>(v); };
  return f;
}

/// An integer key (any integer member type).
template <class Owner, class... P>
Field<Owner> Integer(std::string key, long long lo, long long hi, P... path) {
  Field<Owner> f;
  f.key = std::move(key);
  f.type = Type::kInteger;
  f.unit = "– (integer)";
  f.range = Closed(static_cast<double>(lo), static_cast<double>(hi));
  f.get = [=](const Owner& o) { return Value(static_cast<long long>(internal::Member(o, path...))); };
  f.set = [=](Owner& o, const Value& v) {
    auto& m = internal::Member(o, path...);
    m = static_cast<std::remove_cvref_t<decltype(m)>>(std::get<long long>(v));
  };
  return f;
}

template <class Owner, class... P>
Field<Owner> Boolean(std::string key, P... path) {
  Field<Owner> f;
  f.key = std::move(key);
  f.type = Type::kBoolean;
  f.get = [=](const Owner& o) { return Value(static_cast<bool>(internal::Member(o, path...))); };
  f.set = [=](Owner& o, const Value& v) { internal::Member(o, path...) = std::get<bool>(v); };
  return f;
}

/// A free string key.
template <class Owner, class... P>
Field<Owner> String(std::string key, P... path) {
  Field<Owner> f;
  f.key = std::move(key);
  f.type = Type::kString;
  f.get = [=](const Owner& o) { return Value(std::string(internal::Member(o, path...))); };
  f.set = [=](Owner& o, const Value& v) { internal::Member(o, path...) = std::get<std::string>(v); };
  return f;
}

/// A string key with a fixed set of names, stored as an enum.
template <class Owner, class... P>
Field<Owner> Choices(std::string key, std::vector<Choice> choices, P... path) {
  Field<Owner> f;
  f.key = std::move(key);
  f.type = Type::kChoice;
  f.choices = choices;
  f.get = [=](const Owner& o) {
    const int v = static_cast<int>(internal::Member(o, path...));
    for (const Choice& c : choices) {
      if (c.value == v) return Value(c.name);
    }
    return Value(std::string("?"));
  };
  f.set = [=](Owner& o, const Value& v) {
    auto& m = internal::Member(o, path...);
    for (const Choice& c : choices) {
      if (c.name == std::get<std::string>(v)) m = static_cast<std::remove_cvref_t<decltype(m)>>(c.value);
    }
  };
  return f;
}

/// The documentation's range column of a field ("(0, inf)", "`"aeb"`, `"acc"`", ...).
template <class Owner>
std::string RangeDoc(const Field<Owner>& f) {
  std::string t;
  switch (f.type) {
    case Type::kNumber:
      t = f.range.Text();
      break;
    case Type::kInteger:
      t = IntegerRangeText(f.range);
      break;
    case Type::kBoolean:
      t = "`true`, `false`";
      break;
    case Type::kString:
      t = f.range_note.empty() ? "any string" : "";
      break;
    case Type::kChoice:
      for (size_t i = 0; i < f.choices.size(); ++i) t += (i ? ", `\"" : "`\"") + f.choices[i].name + "\"`";
      break;
  }
  if (!f.range_text.empty()) t = f.range_text;
  if (!f.range_note.empty()) {
    const char c = f.range_note[0];
    t += t.empty() || c == ',' || c == ';' ? f.range_note : " " + f.range_note;
  }
  return t;
}

/// The documentation's default column.
template <class Owner>
std::string DefaultDoc(const Field<Owner>& f) {
  if (!f.default_note.empty()) return f.default_note;
  if (f.required()) return "*required*";
  const Value& v = *f.default_value;
  if (std::holds_alternative<std::string>(v) || std::holds_alternative<bool>(v))
    return "`" + ValueText(v) + "`";
  return ValueText(v);
}

/// One Markdown table row per field: | `key` | meaning | unit | default | range | paper |.
template <class Owner>
std::string MarkdownTable(const std::vector<Field<Owner>>& fields) {
  std::string o =
      "| key | meaning | unit | default | allowed range | paper reference |\n|---|---|---|---|---|---|\n";
  for (const Field<Owner>& f : fields) {
    o += "| `" + f.key + "` | " + f.meaning + " | " + f.unit + " | " + DefaultDoc(f) + " | " + RangeDoc(f) +
         " | " + f.paper + " |\n";
  }
  return o;
}

/// The value of a field of o in file units (km/h keys back in km/h).
template <class Owner>
std::string FileValueText(const Field<Owner>& f, const Owner& o) {
  const Value v = f.get(o);
  if (f.type == Type::kNumber) return FormatScaled(std::get<double>(v), f.scale);
  return ValueText(v);
}

}  // namespace fasp::sim::schema
