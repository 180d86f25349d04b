// What a render is asked to do: image size, sample budget and sampling strategy. Every setting is
// a row of render/settings_table.h; this file makes the structs and the functions that read
// the rows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "render/settings_table.h"

namespace swell {

// The settings of a render: one field per row, with the row's default.
struct RenderSettings {
#define SWELL_SETTING_FIELD(member, Type, flag, key, default_value, ...) \
  Type member = default_value;
  SWELL_SETTINGS(SWELL_SETTING_FIELD)
#undef SWELL_SETTING_FIELD
};

// Settings given by a scene file or the command line: one optional per row; those not given keep
// the value beneath (the defaults, then the scene file's, then the command line's).
struct SettingsOverrides {
#define SWELL_SETTING_OPTIONAL(member, Type, ...) std::optional<Type> member;
  SWELL_SETTINGS(SWELL_SETTING_OPTIONAL)
#undef SWELL_SETTING_OPTIONAL
  void apply_to(RenderSettings& s) const;
};

// --- Enums: one generic parse and name over EnumNames<E> (settings_table.h) -------------------

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::names;
};

template <NamedEnum E>
const char* to_string(E e) {
  for (const NamedValue<E>& n : EnumNames<E>::names) {
    if (n.value == e) return n.name;
  }
  return "?";
}

// Throws swell::Error: "<what>: unknown <kind> '<value>' (expected a, b or c)".
[[noreturn]] void throw_unknown_name(const std::string& what, const char* kind,
                                     const std::string& value,
                                     const std::vector<const char*>& names);

// The value named `value`; throws swell::Error naming `what` (an option, or a file and its key)
// and the accepted names, e.g. "--sampling: unknown sampling 'x' (expected uniform, cosine or
// bsdf)".
template <NamedEnum E>
E parse_enum(const std::string& value, const std::string& what) {
  std::vector<const char*> names;
  for (const NamedValue<E>& n : EnumNames<E>::names) {
    if (value == n.name) return n.value;
    names.push_back(n.name);
  }
  throw_unknown_name(what, EnumNames<E>::what, value, names);
}

// --- AOV sets: a list of EnumNames<Aov> names -------------------------------------------------

template <class T>
inline constexpr bool kIsAovSet = std::is_same_v<T, AovSet>;

// "albedo,normal,depth" (in that order, whatever order it was given in), or "none".
std::string to_string(AovSet set);
// Each AOV's name, in EnumNames<Aov> order.
std::vector<std::string> aov_names(AovSet set);
// The set named by `text`: names separated by commas, "all" or "none" (or ""). Throws
// swell::Error naming `what`, e.g. "--aov: unknown AOV 'x' (expected albedo, normal or depth)",
// "--aov: 'depth' is named twice".
AovSet parse_aov_set(const std::string& text, const std::string& what);
// The same from a list of names (a scene file's array).
AovSet parse_aov_list(const std::vector<std::string>& names, const std::string& what);

// --- The rows --------------------------------------------------------------------------------

// One row of the table, typed: for_each_setting calls a generic visitor with each in turn.
template <class T>
struct Setting {
  using value_type = T;
  T RenderSettings::*field;
  std::optional<T> SettingsOverrides::*given;
  const char* name;           // the member: its name in the checkpoint identity and the stats JSON
  const char* flag;           // "--spp"
  const char* key;            // the scene file's key, or nullptr
  T default_value, min, max;  // min and max: numbers only
  bool identity;
  void (*to_frame)(FrameConstants& fc, const T& value);  // does nothing for host-only settings
  const char* help;
};

template <class T>
inline constexpr bool kIsNumberSetting = std::is_integral_v<T> && !std::is_same_v<T, bool>;

// The value as the kernels read it: enums as their SWELL_* value, bools as 0 or 1.
template <class T>
auto device_value(const T& v) {
  if constexpr (std::is_enum_v<T>) {
    return static_cast<int>(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? 1 : 0;
  } else {
    return v;
  }
}

template <class T, auto Field>
void write_frame_constant(FrameConstants& fc, const T& value) {
  if constexpr (!std::is_same_v<decltype(Field), std::nullptr_t>) {
    using Target = std::remove_reference_t<decltype(fc.*Field)>;
    fc.*Field = static_cast<Target>(device_value(value));
  }
}

template <class Visit>
void for_each_setting(Visit&& visit) {
#define SWELL_SETTING_VISIT(member, Type, flag, key, default_value, min, max, identity, fc, help) \
  visit(Setting<Type>{&RenderSettings::member, &SettingsOverrides::member, #member, flag, key,    \
                      default_value, min, max, identity, &write_frame_constant<Type, fc>, help});
  SWELL_SETTINGS(SWELL_SETTING_VISIT)
#undef SWELL_SETTING_VISIT
}

// A value as the command line writes it: "64", "bsdf", "false".
template <class T>
std::string setting_text(const T& v) {
  if constexpr (NamedEnum<T> || kIsAovSet<T>) {
    return to_string(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else {
    return std::to_string(v);
  }
}

// A row described in words, for tests and documentation: every value as the command line
// writes it, and as a scene file does.
struct SettingRow {
  std::string name, flag;
  std::string key;       // "" when only the command line gives it
  bool is_flag = false;  // a bool: a flag without a value
  bool identity = false;
  std::string default_text, other_text;  // the default, and another valid value
  std::string bad_text;                  // a value out of range ("" for a flag)
  nlohmann::json other_json, bad_json;   // the same in a scene file
};
const std::vector<SettingRow>& setting_rows();

// --- The one check of a number ------------------------------------------------------------------

// A number row's range, as the checks compare with it: every row's min and max fit in int64_t.
struct NumberRange {
  int64_t min, max;
};
template <class T>
NumberRange range_of(const Setting<T>& row) {
  return {static_cast<int64_t>(row.min), static_cast<int64_t>(row.max)};
}

// "must be positive" (1..the type's largest) or "must be in 0..1024": the range, as every message
// about a value out of it says it.
std::string range_text(NumberRange range);

// An integer option's text, read in base 10 and checked against `range`: the one parse of an
// integer from the command line, so that "-1" is an error rather than 2^64 - 1 in an unsigned
// type, "010" is ten, and a number beyond 64 bits is named as out of range. Throws swell::Error
// naming the option and the text, e.g. "--paths -1: must be in 1..67108864" or "--spp abc: not an
// integer (must be positive)".
int64_t parse_integer_option(const std::string& text, NumberRange range, const std::string& flag);

// A number row's value from the command line (parse_integer_option with the row's range).
template <class T>
T parse_setting_number(const Setting<T>& row, const std::string& text) {
  return static_cast<T>(parse_integer_option(text, range_of(row), row.flag));
}

// --- What reads the rows -----------------------------------------------------------------------

// The settings a scene file gives (scene/scene_file.h), converted and checked: a value of the
// wrong type or out of range, or an unknown name, throws swell::Error naming the scene file and
// the key, e.g. `scene.json: "sampling": unknown sampling 'x' (expected uniform, cosine or bsdf)`
// or `scene.json: "spp" must be in 1..2147483647 (got 0)`.
struct SceneSettings;
SettingsOverrides overrides_from(const SceneSettings& scene);

// The scene-file keys of the rows that have one.
std::vector<std::string> setting_scene_keys();

// Throws swell::Error naming the offending option when a value is out of range, e.g.
// "--max-bounces -1: must be in 0..1024", or when the image has more than 2^31 pixels.
void validate(const RenderSettings& s);

// The rows of the checkpoint identity (render/checkpoint.h, render_identity), by member name.
nlohmann::json identity_settings(const RenderSettings& s);

// Every row by member name: the settings a render was asked for (the stats JSON's "settings").
nlohmann::json settings_to_json(const RenderSettings& s);

// The rows the kernels read, into their FrameConstants fields (make_frame_constants).
void put_frame_settings(FrameConstants& fc, const RenderSettings& s);

// ceil(log2(spp)) for spp >= 1: zsobol numbers a pixel's samples in 2^log2_spp_ceil(spp) slots.
int log2_spp_ceil(int spp);

}  // namespace swell
