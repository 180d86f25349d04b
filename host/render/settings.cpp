#include "render/settings.h"

#include <charconv>
#include <limits>

#include "core/error.h"
#include "scene/scene_file.h"

namespace swell {
namespace {

using nlohmann::json;

json to_json(const auto& v) {
  if constexpr (NamedEnum<std::decay_t<decltype(v)>>) {
    return to_string(v);
  } else if constexpr (kIsAovSet<std::decay_t<decltype(v)>>) {
    return aov_names(v);  // a list, as a scene file gives it
  } else {
    return v;
  }
}

// Reports a problem with one key of the scene file, as the scene parser does.
[[noreturn]] void fail_key(const std::string& file, const char* key, const std::string& message) {
  throw Error(file + ": \"" + key + "\" " + message);
}

// The scene file's value of `row`: of its type, in its range, or a name it knows.
template <class T>
T read_scene_value(const Setting<T>& row, const json& j, const std::string& file) {
  if constexpr (kIsNumberSetting<T>) {
    if (!j.is_number_integer()) fail_key(file, row.key, "must be an integer");
    const NumberRange range = range_of(row);
    // Above int64_t's range only as an unsigned JSON integer, which no row's range reaches.
    const bool above =
        j.is_number_unsigned() && j.get<uint64_t>() > static_cast<uint64_t>(range.max);
    const int64_t v = above ? range.max : j.get<int64_t>();
    if (above || v < range.min || v > range.max) {
      fail_key(file, row.key, range_text(range) + " (got " + j.dump() + ")");
    }
    return static_cast<T>(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) fail_key(file, row.key, "must be true or false");
    return j.get<bool>();
  } else if constexpr (kIsAovSet<T>) {
    const std::string what = file + ": \"" + row.key + "\"";
    if (j.is_string()) return parse_aov_set(j.get<std::string>(), what);
    if (!j.is_array()) fail_key(file, row.key, "must be a list of names or a string");
    std::vector<std::string> names;
    for (const json& name : j) {
      if (!name.is_string())
        fail_key(file, row.key, "must be a list of names (got " + name.dump() + ")");
      names.push_back(name.get<std::string>());
    }
    return parse_aov_list(names, what);
  } else {
    if (!j.is_string()) fail_key(file, row.key, "must be a string");
    return parse_enum<T>(j.get<std::string>(), file + ": \"" + row.key + "\"");
  }
}

// Another value than the default, and one out of range, for SettingRow.
template <class T>
void describe_values(const Setting<T>& row, SettingRow& out) {
  out.default_text = setting_text(row.default_value);
  if constexpr (kIsNumberSetting<T>) {
    const T other = row.default_value != row.min ? row.min : row.max;
    out.other_text = setting_text(other);
    out.other_json = other;
    using Limits = std::numeric_limits<T>;
    const long long bad = row.max < Limits::max()   ? static_cast<long long>(row.max) + 1
                          : row.min > Limits::min() ? static_cast<long long>(row.min) - 1
                                                    : -1;
    out.bad_text = std::to_string(bad);
    out.bad_json = bad;
  } else if constexpr (std::is_same_v<T, bool>) {
    out.is_flag = true;
    out.other_text = setting_text(!row.default_value);
    out.other_json = !row.default_value;
    out.bad_json = "yes";  // not a JSON boolean
  } else if constexpr (kIsAovSet<T>) {
    const AovSet other{static_cast<uint32_t>(Aov::albedo) | static_cast<uint32_t>(Aov::depth)};
    out.other_text = to_string(other);
    out.other_json = aov_names(other);
    out.bad_text = "albedo,no-such-aov";
    out.bad_json = nlohmann::json::array({"albedo", "no-such-aov"});
  } else {
    for (const NamedValue<T>& n : EnumNames<T>::names) {
      if (n.value != row.default_value) {
        out.other_text = n.name;
        break;
      }
    }
    out.other_json = out.other_text;
    out.bad_text = "no-such-" + std::string(row.name);
    out.bad_json = out.bad_text;
  }
}

}  // namespace

std::string range_text(NumberRange range) {
  if (range.min == 1 && (range.max == kIntMax || range.max == static_cast<int64_t>(kUint32Max))) {
    return "must be positive";
  }
  return "must be in " + std::to_string(range.min) + ".." + std::to_string(range.max);
}

int64_t parse_integer_option(const std::string& text, NumberRange range, const std::string& flag) {
  const char* first = text.data();
  const char* last = first + text.size();
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(first + (text.starts_with('+') ? 1 : 0), last, v);
  if (ec == std::errc::result_out_of_range) {
    throw Error(flag + " " + text + ": out of range (" + range_text(range) + ")");
  }
  if (ec != std::errc() || end != last) {
    throw Error(flag + " " + text + ": not an integer (" + range_text(range) + ")");
  }
  if (v < range.min || v > range.max) throw Error(flag + " " + text + ": " + range_text(range));
  return v;
}

void throw_unknown_name(const std::string& what, const char* kind, const std::string& value,
                        const std::vector<const char*>& names) {
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
  }
  throw Error(what + ": unknown " + kind + " '" + value + "' (expected " + list + ")");
}

std::vector<std::string> aov_names(AovSet set) {
  std::vector<std::string> names;
  for (const NamedValue<Aov>& n : EnumNames<Aov>::names) {
    if (set.has(n.value)) names.emplace_back(n.name);
  }
  return names;
}

std::string to_string(AovSet set) {
  std::string text;
  for (const std::string& name : aov_names(set)) text += (text.empty() ? "" : ",") + name;
  return text.empty() ? "none" : text;
}

AovSet parse_aov_list(const std::vector<std::string>& names, const std::string& what) {
  AovSet set;
  for (const std::string& name : names) {
    if (name.empty()) throw Error(what + ": an empty AOV name (expected albedo, normal or depth)");
    const Aov aov = parse_enum<Aov>(name, what);
    if (set.has(aov)) throw Error(what + ": '" + name + "' is named twice");
    set.bits |= static_cast<uint32_t>(aov);
  }
  return set;
}

AovSet parse_aov_set(const std::string& text, const std::string& what) {
  if (text.empty() || text == "none") return {};
  if (text == "all") {
    AovSet all;
    for (const NamedValue<Aov>& n : EnumNames<Aov>::names)
      all.bits |= static_cast<uint32_t>(n.value);
    return all;
  }
  std::vector<std::string> names;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    names.push_back(
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return parse_aov_list(names, what);
}

void SettingsOverrides::apply_to(RenderSettings& s) const {
  for_each_setting([&](const auto& row) {
    if (const auto& v = this->*row.given) s.*row.field = *v;
  });
}

SettingsOverrides overrides_from(const SceneSettings& scene) {
  SettingsOverrides o;
  const std::string file = scene.source.string();
  for_each_setting([&](const auto& row) {
    if (row.key && scene.values.contains(row.key)) {
      o.*row.given = read_scene_value(row, scene.values[row.key], file);
    }
  });
  return o;
}

std::vector<std::string> setting_scene_keys() {
  std::vector<std::string> keys;
  for_each_setting([&](const auto& row) {
    if (row.key) keys.push_back(row.key);
  });
  return keys;
}

void validate(const RenderSettings& s) {
  for_each_setting([&](const auto& row) {
    using T = typename std::decay_t<decltype(row)>::value_type;
    if constexpr (kIsNumberSetting<T>) {
      const T v = s.*row.field;
      if (v < row.min || v > row.max) {
        throw Error(std::string(row.flag) + " " + std::to_string(v) + ": " +
                    range_text(range_of(row)));
      }
    }
  });
  // Pixel indices are 32-bit on the device.
  if (static_cast<uint64_t>(s.width) * static_cast<uint64_t>(s.height) > (uint64_t{1} << 31)) {
    throw Error("image size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                " is too large (at most 2^31 pixels)");
  }
}

nlohmann::json identity_settings(const RenderSettings& s) {
  json j = json::object();
  for_each_setting([&](const auto& row) {
    if (row.identity) j[row.name] = to_json(s.*row.field);
  });
  return j;
}

nlohmann::json settings_to_json(const RenderSettings& s) {
  json j = json::object();
  for_each_setting([&](const auto& row) { j[row.name] = to_json(s.*row.field); });
  return j;
}

void put_frame_settings(FrameConstants& fc, const RenderSettings& s) {
  for_each_setting([&](const auto& row) { row.to_frame(fc, s.*row.field); });
}

const std::vector<SettingRow>& setting_rows() {
  static const std::vector<SettingRow> rows = [] {
    std::vector<SettingRow> out;
    for_each_setting([&](const auto& row) {
      SettingRow r;
      r.name = row.name;
      r.flag = row.flag;
      r.key = row.key ? row.key : "";
      r.identity = row.identity;
      describe_values(row, r);
      out.push_back(r);
    });
    return out;
  }();
  return rows;
}

int log2_spp_ceil(int spp) {
  int l = 0;
  while (l < 31 && (int64_t{1} << l) < spp) ++l;
  return l;
}

}  // namespace swell
