#include "sweep/sweep_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace granrheo::sweep {

namespace {

[[noreturn]] void fail(const std::string& message) { throw io::ConfigError(message); }

// A TOML value as the literal that `--set key=value` reads back to the same value.
std::string literal(const toml::node& node) {
  if (const auto* value = node.as_floating_point()) return io::toml_literal(value->get());
  if (const auto* value = node.as_integer()) return fmt::format("{}", value->get());
  if (const auto* value = node.as_boolean()) return value->get() ? "true" : "false";
  if (const auto* value = node.as_string()) return io::toml_literal(std::string_view(value->get()));
  if (const auto* array = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < array->size(); ++i) {
      if (i > 0) out += ", ";
      out += literal((*array)[i]);
    }
    return out + "]";
  }
  if (const auto* table = node.as_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [name, value] : *table) {
      out +=
          fmt::format("{}{} = {}", first ? "" : ", ", io::toml_literal(name.str()), literal(value));
      first = false;
    }
    return out + "}";
  }
  // Dates and times: no config key takes one, so apply_override names the key and the type.
  std::ostringstream text;
  if (const auto* value = node.as_date()) text << *value;
  if (const auto* value = node.as_time()) text << *value;
  if (const auto* value = node.as_date_time()) text << *value;
  return text.str();
}

std::optional<double> number(const toml::node& node) {
  if (const auto* value = node.as_floating_point()) return value->get();
  if (const auto* value = node.as_integer()) return static_cast<double>(value->get());
  return std::nullopt;
}

// A range value: integral ones as integers, so that an integer key (system.n) takes them.
std::string range_literal(double value) {
  if (std::abs(value) < 1e15 && value == std::round(value)) {
    return fmt::format("{}", static_cast<std::int64_t>(value));
  }
  return io::toml_literal(value);
}

// What a file name may hold: letters, digits and . + -; anything else becomes '-'.
std::string file_safe(std::string text) {
  for (char& c : text) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '+' || c == '-';
    if (!safe) c = '-';
  }
  return text;
}

// Labels for directory names: numbers with the fewest significant digits (4 at least) that keep
// the axis's distinct values apart, other values as their text. A product's axis must not repeat
// a value (two points would be one); zipped axes may, the combinations keep the points apart.
std::vector<std::string> labels_of(const Axis& axis, const std::string& where,
                                   bool distinct_values) {
  // Values that are one value: the same literal, or the same number (1 and 1.0, 0.1 and 1e-1).
  auto same = [&](std::size_t i, std::size_t j) {
    return axis.numbers[i] && axis.numbers[j] ? *axis.numbers[i] == *axis.numbers[j]
                                              : axis.values[i] == axis.values[j];
  };
  std::size_t distinct_count = 0;
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    bool first = true;
    for (std::size_t j = 0; j < i; ++j) first = first && !same(i, j);
    distinct_count += first;
  }
  if (distinct_values && distinct_count != axis.values.size()) {
    for (std::size_t i = 0; i < axis.values.size(); ++i) {
      for (std::size_t j = i + 1; j < axis.values.size(); ++j) {
        if (same(i, j)) {
          fail(
              fmt::format("{}: the value {} twice would give two points the same directory "
                          "name; give each value once",
                          where, axis.values[i]));
        }
      }
    }
  }
  std::vector<std::string> labels;
  for (int digits = 4; digits <= 17; ++digits) {
    labels.clear();
    for (std::size_t i = 0; i < axis.values.size(); ++i) {
      labels.push_back(file_safe(axis.numbers[i] ? fmt::format("{:.{}g}", *axis.numbers[i], digits)
                                                 : axis.texts[i]));
    }
    if (std::set<std::string>(labels.begin(), labels.end()).size() == distinct_count) {
      return labels;
    }
  }
  fail(
      fmt::format("{}: two of its values give the same directory name (they differ only in "
                  "characters a file name cannot hold); give values that differ otherwise",
                  where));
}

// lin = [0.6, 0.7, 3] computes 0.6499999999999999 and log = [1e-3, 1, 4] 0.009999999999999998:
// the decimal of 15 significant digits (0.65, 0.01), what a run given the value by hand takes,
// when it lies within a few rounding steps; the computed value otherwise.
double decimal_meant(double value) {
  char text[32];
  const auto written =
      std::to_chars(text, text + sizeof text, value, std::chars_format::general, 15);
  double decimal = value;
  if (written.ec != std::errc() || std::from_chars(text, written.ptr, decimal).ec != std::errc() ||
      !std::isfinite(decimal)) {
    return value;
  }
  const double steps = 4.0 * std::numeric_limits<double>::epsilon() * std::abs(value);
  return std::abs(decimal - value) <= steps ? decimal : value;
}

// { lin = [a, b, n] } or { log = [a, b, n] }.
void read_range(const toml::table& table, Axis& axis, const std::string& where) {
  if (table.size() != 1 || !(table.contains("lin") || table.contains("log"))) {
    fail(
        fmt::format("{}: expected a list of values, {{ lin = [a, b, n] }} or "
                    "{{ log = [a, b, n] }}",
                    where));
  }
  const bool log = table.contains("log");
  const char* kind = log ? "log" : "lin";
  const auto* range = table.get(kind)->as_array();
  const auto bad = [&] {
    fail(
        fmt::format("{}: expected {} = [first, last, points] with numbers first and last and "
                    "an integer points >= 1",
                    where, kind));
  };
  if (range == nullptr || range->size() != 3) bad();
  const std::optional<double> first = number((*range)[0]);
  const std::optional<double> last = number((*range)[1]);
  const auto* points = (*range)[2].as_integer();
  if (!first || !last || points == nullptr || points->get() < 1 || !std::isfinite(*first) ||
      !std::isfinite(*last)) {
    bad();
  }
  const std::int64_t n = points->get();
  if (n > 100000) fail(fmt::format("{}: {} points; at most 100000", where, n));
  if (log && !(*first > 0.0 && *last > 0.0)) {
    fail(fmt::format("{}: log = [first, last, points] needs first > 0 and last > 0, got {} and {}",
                     where, *first, *last));
  }
  std::vector<double> values;
  if (log) {
    values = io::log_spaced(*first, *last, n);
  } else {
    for (std::int64_t i = 0; i < n; ++i) {
      // The last point is `last` exactly, not first + (last - first) in round-off.
      values.push_back(i == n - 1 && n > 1
                           ? *last
                           : *first + (*last - *first) * static_cast<double>(i) /
                                          static_cast<double>(std::max<std::int64_t>(1, n - 1)));
    }
  }
  axis.spacing = log ? Spacing::log : Spacing::lin;
  // The ends are the values given; the points between them are the decimals meant.
  for (std::size_t i = 1; i + 1 < values.size(); ++i) values[i] = decimal_meant(values[i]);
  for (double value : values) {
    axis.values.push_back(range_literal(value));
    axis.numbers.push_back(value);
    axis.texts.push_back(fmt::format("{}", value));
  }
}

// `key=literal` applied to `config`; the override's own message is kept, with the sweep file's
// place in front of it.
void apply(io::Config& config, const std::string& key, const std::string& value,
           const std::string& where) {
  try {
    io::apply_override(config, key + "=" + value);
  } catch (const io::ConfigError& error) {
    fail(fmt::format("{}: {}", where, error.what()));
  }
}

// The keys a sweep decides itself.
void check_sweepable(const std::string& key, const std::string& where) {
  if (key == "output.dir") {
    fail(fmt::format("{}: output.dir is the sweep's (DIR/points/NAME); use --out DIR", where));
  }
}

}  // namespace

const char* spacing_name(Spacing spacing) {
  switch (spacing) {
    case Spacing::lin:
      return "lin";
    case Spacing::log:
      return "log";
    case Spacing::list:
      break;
  }
  return "list";
}

Sweep parse_sweep(const std::string& text, const std::string& source, const std::string& out_dir) {
  toml::table document;
  try {
    document = toml::parse(text, source);
  } catch (const toml::parse_error& error) {
    const auto& where = error.source().begin;
    fail(fmt::format("{}:{}:{}: {}", source, where.line, where.column, error.description()));
  }
  Sweep sweep;
  sweep.source = source;
  for (const auto& [name, node] : document) {
    const std::string key(name.str());
    if (key != "base" && key != "set" && key != "sweep") {
      fail(fmt::format("{}: unknown key '{}'; a sweep file has base, [set] and [sweep]", source,
                       key));
    }
  }
  if (const toml::node* base = document.get("base")) {
    if (!base->is_string() || base->as_string()->get().empty()) {
      fail(fmt::format("{}: base: expected the path of a config file", source));
    }
    sweep.base = base->as_string()->get();
  }
  sweep.base_config = sweep.base.empty() ? io::Config{} : io::load_config_file(sweep.base);
  if (const toml::node* set = document.get("set")) {
    const auto* table = set->as_table();
    if (table == nullptr) fail(fmt::format("{}: [set]: expected a table of key = value", source));
    for (const auto& [name, value] : *table) {
      const std::string key(name.str());
      const std::string where = fmt::format("{}: [set] {}", source, key);
      check_sweepable(key, where);
      apply(sweep.base_config, key, literal(value), where);
      sweep.fixed.push_back(key + "=" + literal(value));
    }
  }

  const toml::table* axes = nullptr;
  if (const toml::node* node = document.get("sweep")) {
    axes = node->as_table();
    if (axes == nullptr) fail(fmt::format("{}: [sweep]: expected a table of axes", source));
  }
  if (axes != nullptr) {
    for (const auto& [name, node] : *axes) {
      const std::string key(name.str());
      const std::string where = fmt::format("{}: [sweep] {}", source, key);
      if (key == "samples") {
        const auto* samples = node.as_integer();
        if (samples == nullptr || samples->get() < 1 || samples->get() > 1000000) {
          fail(fmt::format("{}: expected an integer from 1 to 1000000", where));
        }
        sweep.samples = static_cast<int>(samples->get());
        continue;
      }
      if (key == "combine") {
        const auto* combine = node.as_string();
        if (combine == nullptr || (combine->get() != "product" && combine->get() != "zip")) {
          fail(fmt::format("{}: expected \"product\" or \"zip\"", where));
        }
        sweep.zip = combine->get() == "zip";
        continue;
      }
      check_sweepable(key, where);
      if (std::any_of(sweep.fixed.begin(), sweep.fixed.end(), [&](const std::string& fixed) {
            return fixed.substr(0, fixed.find('=')) == key;
          })) {
        fail(fmt::format("{}: the key is also in [set]; give it in one place", where));
      }
      Axis axis;
      axis.key = key;
      if (const auto* list = node.as_array()) {
        for (const toml::node& value : *list) {
          axis.values.push_back(literal(value));
          axis.numbers.push_back(number(value));
          axis.texts.push_back(axis.numbers.back() ? fmt::format("{}", *axis.numbers.back())
                               : value.is_string() ? value.as_string()->get()
                                                   : literal(value));
        }
      } else if (const auto* table = node.as_table()) {
        read_range(*table, axis, where);
      } else {
        fail(
            fmt::format("{}: expected a list of values, {{ lin = [a, b, n] }} or "
                        "{{ log = [a, b, n] }}",
                        where));
      }
      if (axis.values.empty()) fail(fmt::format("{}: the axis has no values", where));
      // Every value must be one the key takes (its name and type; ranges are the runs' to check).
      for (const std::string& value : axis.values) {
        io::Config probe = sweep.base_config;
        apply(probe, key, value, where);
      }
      sweep.axes.push_back(std::move(axis));
    }
  }
  for (Axis& axis : sweep.axes) {
    const std::string leaf = axis.key.substr(axis.key.find('.') + 1);
    const bool unique =
        leaf != "seed" && std::count_if(sweep.axes.begin(), sweep.axes.end(), [&](const Axis& a) {
                            return a.key.substr(a.key.find('.') + 1) == leaf;
                          }) == 1;
    axis.name = unique ? leaf : file_safe(axis.key);
    axis.labels = labels_of(axis, fmt::format("{}: [sweep] {}", source, axis.key), !sweep.zip);
  }
  if (sweep.zip) {
    for (const Axis& axis : sweep.axes) {
      if (axis.values.size() != sweep.axes.front().values.size()) {
        fail(
            fmt::format("{}: combine = \"zip\" needs axes of one length, but {} has {} values "
                        "and {} has {}",
                        source, sweep.axes.front().key, sweep.axes.front().values.size(), axis.key,
                        axis.values.size()));
      }
    }
  }
  if (sweep.samples > 1 && std::any_of(sweep.axes.begin(), sweep.axes.end(),
                                       [](const Axis& a) { return a.key == "system.seed"; })) {
    fail(
        fmt::format("{}: system.seed is an axis and samples = {}: the seeds seed ... seed + {} of "
                    "neighbouring values would overlap; give the seeds on the axis, or use "
                    "samples alone",
                    source, sweep.samples, sweep.samples - 1));
  }
  if (sweep.samples > 1 && sweep.base_config.ensemble.samples != 1) {
    fail(
        fmt::format("{}: ensemble.samples = {} with samples = {}: the seeds of the points would "
                    "overlap; let the sweep's samples make the ensemble",
                    source, sweep.base_config.ensemble.samples, sweep.samples));
  }

  // The combinations: zipped (value i of every axis), or the product with the last axis fastest.
  std::vector<std::vector<int>> combinations;
  if (sweep.axes.empty()) {
    combinations.emplace_back();
  } else if (sweep.zip) {
    for (std::size_t i = 0; i < sweep.axes.front().values.size(); ++i) {
      combinations.emplace_back(sweep.axes.size(), static_cast<int>(i));
    }
  } else {
    std::size_t total = 1;
    for (const Axis& axis : sweep.axes) {
      total *= axis.values.size();
      if (total * static_cast<std::size_t>(sweep.samples) > 1000000) {
        fail(fmt::format("{}: more than 1000000 points", source));
      }
    }
    for (std::size_t c = 0; c < total; ++c) {
      std::vector<int> which(sweep.axes.size());
      std::size_t rest = c;
      for (std::size_t a = sweep.axes.size(); a-- > 0;) {
        which[a] = static_cast<int>(rest % sweep.axes[a].values.size());
        rest /= sweep.axes[a].values.size();
      }
      combinations.push_back(std::move(which));
    }
  }
  if (combinations.size() * static_cast<std::size_t>(sweep.samples) > 1000000) {
    fail(fmt::format("{}: more than 1000000 points", source));
  }

  for (std::size_t c = 0; c < combinations.size(); ++c) {
    io::Config config = sweep.base_config;
    std::string name;
    for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
      const Axis& axis = sweep.axes[a];
      const auto v = static_cast<std::size_t>(combinations[c][a]);
      apply(config, axis.key, axis.values[v], source);
      name += fmt::format("{}={}_", axis.name, axis.labels[v]);
    }
    const std::uint64_t first_seed = config.system.seed;
    for (int k = 0; k < sweep.samples; ++k) {
      Point point;
      point.index = static_cast<int>(sweep.points.size());
      point.combination = static_cast<int>(c);
      point.sample = k;
      point.seed = first_seed + static_cast<std::uint64_t>(k);
      point.value_of_axis = combinations[c];
      point.name = fmt::format("{}seed={}", name, point.seed);
      point.config = config;
      point.config.system.seed = point.seed;
      point.config.output.dir = point_dir(out_dir, point);
      try {
        io::validate(point.config);
      } catch (const io::ConfigError& error) {
        point.invalid = error.what();
      }
      sweep.points.push_back(std::move(point));
    }
  }
  std::set<std::string> names;
  for (const Point& point : sweep.points) {
    if (!names.insert(point.name).second) {
      fail(
          fmt::format("{}: two points would share the directory name '{}'; give each "
                      "combination once",
                      source, point.name));
    }
  }
  return sweep;
}

Sweep load_sweep(const std::string& path, const std::string& out_dir) {
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored)) {
    fail(fmt::format("{}: is a directory, expected a sweep file", path));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(fmt::format("{}: cannot open the sweep file for reading", path));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_sweep(text.str(), path, out_dir);
}

std::string point_dir(const std::string& out_dir, const Point& point) {
  return (std::filesystem::path(out_dir) / "points" / point.name).string();
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string points_table(const Sweep& sweep) {
  std::string out = "index,name,sample,seed";
  for (const Axis& axis : sweep.axes) {
    out += ',';
    out += csv_field(axis.key);
  }
  out += ",dir\n";
  for (const Point& point : sweep.points) {
    out += fmt::format("{},{},{},{}", point.index, csv_field(point.name), point.sample, point.seed);
    for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
      const Axis& axis = sweep.axes[a];
      const auto v = static_cast<std::size_t>(point.value_of_axis[a]);
      out += ',';
      out += csv_field(axis.texts[v]);
    }
    out += fmt::format(",{}\n", csv_field("points/" + point.name));
  }
  return out;
}

nlohmann::json describe(const Sweep& sweep) {
  nlohmann::json out;
  out["format"] = 1;
  out["base"] = sweep.base;
  out["set"] = sweep.fixed;
  out["samples"] = sweep.samples;
  out["combine"] = sweep.zip ? "zip" : "product";
  out["axes"] = nlohmann::json::array();
  for (const Axis& axis : sweep.axes) {
    nlohmann::json numbers = nlohmann::json::array();
    for (const auto& value : axis.numbers) {
      numbers.push_back(value ? nlohmann::json(*value) : nlohmann::json());
    }
    out["axes"].push_back({{"key", axis.key},
                           {"name", axis.name},
                           {"spacing", spacing_name(axis.spacing)},
                           {"values", axis.values},
                           {"texts", axis.texts},
                           {"numbers", numbers}});
  }
  out["points"] = nlohmann::json::array();
  for (const Point& point : sweep.points) {
    out["points"].push_back({{"index", point.index},
                             {"name", point.name},
                             {"combination", point.combination},
                             {"sample", point.sample},
                             {"seed", point.seed},
                             {"values", point.value_of_axis}});
  }
  // The config every point starts from: a changed base file or [set] is another sweep. The
  // base's own output.dir plays no part (the points have theirs).
  io::Config base = sweep.base_config;
  base.output.dir = "";
  out["base_config"] = io::to_toml(base);
  return out;
}

}  // namespace granrheo::sweep
