// Run configuration: TOML in, TOML out, and the range checks in between.
//
// Every key lives in one table, `kKeys`, that pairs its dotted name with a reader and a writer.
// Parsing, `--set` overrides, the unknown-key check (and its suggestions) and `to_toml` all walk
// that table, so a key cannot be readable but unwritten, or written under another name.

#include "io/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>

#include "contact/laws.hpp"
#include "core/particles.hpp"

namespace granrheo::io {
namespace {

// --- Error messages -----------------------------------------------------------------------------

// Messages must stay on one line (they end up in logs and in the CLI's single error line), but
// file names, quoted TOML keys and override text can all carry control characters; escape them.
std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\x{:02X}", u);
    } else {
      out += c;
    }
  }
  return out;
}

[[noreturn]] void fail(std::string_view message) { throw ConfigError(one_line(message)); }

// Where a value came from: the file (or `--set ...`) and the full dotted key, for messages.
struct Where {
  std::string_view source;
  std::string key;
};

[[noreturn]] void fail_at(const Where& where, std::string_view what) {
  fail(fmt::format("{}: {}: {}", where.source, where.key, what));
}

std::string_view type_name(toml::node_type type) {
  switch (type) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

[[noreturn]] void fail_type(const Where& where, std::string_view expected, const toml::node& node) {
  fail_at(where, fmt::format("expected {}, got {}", expected, type_name(node.type())));
}

// --- Reading one value --------------------------------------------------------------------------
// One overload per field type; the key table picks the right one from the member's type.

std::int64_t read_integer(const toml::node& node, const Where& where) {
  const auto* value = node.as_integer();
  if (value == nullptr) fail_type(where, "an integer", node);
  return value->get();
}

void read_value(const toml::node& node, std::int64_t& out, const Where& where) {
  out = read_integer(node, where);
}

void read_value(const toml::node& node, int& out, const Where& where) {
  const std::int64_t value = read_integer(node, where);
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    fail_at(where, fmt::format("integer {} is out of range", value));
  }
  out = static_cast<int>(value);
}

void read_value(const toml::node& node, std::uint64_t& out, const Where& where) {
  const std::int64_t value = read_integer(node, where);
  // An unsigned field cannot hold a negative number, so this is a read error, not a range check.
  if (value < 0) fail_at(where, fmt::format("expected a non-negative integer, got {}", value));
  out = static_cast<std::uint64_t>(value);
}

// Floats accept integers too, so that `gamma0 = 1` means 1.0 as a user would expect.
void read_value(const toml::node& node, double& out, const Where& where) {
  if (const auto* f = node.as_floating_point()) {
    out = f->get();
  } else if (const auto* i = node.as_integer()) {
    out = static_cast<double>(i->get());
  } else {
    fail_type(where, "a number", node);
  }
}

void read_value(const toml::node& node, std::string& out, const Where& where) {
  const auto* value = node.as_string();
  if (value == nullptr) fail_type(where, "a string", node);
  out = value->get();
}

void read_value(const toml::node& node, std::vector<double>& out, const Where& where) {
  const auto* array = node.as_array();
  if (array == nullptr) fail_type(where, "an array of numbers", node);
  std::vector<double> values;
  values.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    read_value((*array)[i], values.emplace_back(),
               Where{where.source, fmt::format("{}[{}]", where.key, i)});
  }
  out = std::move(values);
}

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// A candidate is close enough to suggest when at most two edits away, and fewer edits than the
// typed name is long (otherwise "x" would "mean" "n").
bool close_enough(std::string_view typed, std::string_view candidate) {
  const std::size_t d = edit_distance(typed, candidate);
  return d <= 2 && d < typed.size();
}

std::string did_you_mean(std::string_view suggestion) {
  return suggestion.empty() ? std::string() : fmt::format(", did you mean '{}'?", suggestion);
}

// Grain species are small inline tables; their two keys are checked like the top-level ones.
void read_value(const toml::node& node, std::vector<Species>& out, const Where& where) {
  const auto* array = node.as_array();
  if (array == nullptr) fail_type(where, "an array of tables {diameter, count}", node);
  std::vector<Species> species;
  species.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const Where item{where.source, fmt::format("{}[{}]", where.key, i)};
    const auto* table = (*array)[i].as_table();
    if (table == nullptr) fail_type(item, "a table {diameter, count}", (*array)[i]);
    Species& s = species.emplace_back();
    bool has_diameter = false;
    bool has_count = false;
    for (const auto& [name, value] : *table) {
      const Where field{where.source, fmt::format("{}.{}", item.key, name.str())};
      if (name.str() == "diameter") {
        read_value(value, s.diameter, field);
        has_diameter = true;
      } else if (name.str() == "count") {
        read_value(value, s.count, field);
        has_count = true;
      } else {
        std::string suggestion;
        for (std::string_view known : {"diameter", "count"}) {
          if (close_enough(name.str(), known)) suggestion = fmt::format("{}.{}", item.key, known);
        }
        fail(fmt::format("{}: unknown key '{}'{}", where.source, field.key,
                         did_you_mean(suggestion)));
      }
    }
    // A species without either number is almost certainly a typo, not a wish for the default.
    if (!has_diameter) fail_at(item, "missing key 'diameter'");
    if (!has_count) fail_at(item, "missing key 'count'");
  }
  out = std::move(species);
}

// --- Writing one value --------------------------------------------------------------------------
// Writers return the TOML text of the value, or nothing when the key is to be left out.

// fmt's "{}" is the shortest text that reads back to the same double, but it writes integral
// values without a point ("1"), which TOML would read back as an integer; add ".0" then.
std::string format_double(double value) {
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // 'n': inf and nan
  return text;
}

// A TOML basic string: quotes, backslashes and control characters escaped, UTF-8 passed through.
std::string quote(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          out += fmt::format("\\u{:04X}", u);
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

std::optional<std::string> write_value(int value) { return fmt::format("{}", value); }
std::optional<std::string> write_value(std::int64_t value) { return fmt::format("{}", value); }
std::optional<std::string> write_value(std::uint64_t value) { return fmt::format("{}", value); }
std::optional<std::string> write_value(double value) { return format_double(value); }
std::optional<std::string> write_value(const std::string& value) { return quote(value); }

std::optional<std::string> write_value(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += format_double(values[i]);
  }
  return out + "]";
}

// Empty species means "split `diameters` evenly"; writing `species = []` would say the same, but
// leaving the key out keeps the common file short.
std::optional<std::string> write_value(const std::vector<Species>& species) {
  if (species.empty()) return std::nullopt;
  std::string out = "[";
  for (std::size_t i = 0; i < species.size(); ++i) {
    if (i > 0) out += ", ";
    out += fmt::format("{{diameter = {}, count = {}}}", format_double(species[i].diameter),
                       species[i].count);
  }
  return out + "]";
}

// --- The key table ------------------------------------------------------------------------------

struct KeySpec {
  std::string_view name;  // "section.key"
  void (*read)(const toml::node&, Config&, const Where&);
  std::optional<std::string> (*write)(const Config&);

  std::string_view section() const { return name.substr(0, name.find('.')); }
  std::string_view leaf() const { return name.substr(name.find('.') + 1); }
};

// The member pointers pick the field; overload resolution on its type picks reader and writer.
template <auto Section, auto Field>
constexpr KeySpec key(std::string_view name) {
  return KeySpec{name,
                 [](const toml::node& node, Config& config, const Where& where) {
                   read_value(node, (config.*Section).*Field, where);
                 },
                 [](const Config& config) { return write_value((config.*Section).*Field); }};
}

// A key left out of `to_toml` while it holds its default, so that the config.toml of a
// run that does not use it (and the config hash of its checkpoints, and the name of a sweep's
// shared packing) stays as it was before the key existed.
template <auto Section, auto Field>
constexpr KeySpec omitted_when_default(std::string_view name) {
  return KeySpec{name,
                 [](const toml::node& node, Config& config, const Where& where) {
                   read_value(node, (config.*Section).*Field, where);
                 },
                 [](const Config& config) -> std::optional<std::string> {
                   const auto& value = (config.*Section).*Field;
                   if (value == (Config{}.*Section).*Field) return std::nullopt;
                   return write_value(value);
                 }};
}

// A key of the frictional laws: written whenever the law is frictional, so that such a run's
// config.toml states its friction, and otherwise only when it differs from its default (which
// the validation refuses), so that a frictionless config.toml stays as it was before friction.
template <auto Field>
constexpr KeySpec friction_key(std::string_view name) {
  return KeySpec{
      name,
      [](const toml::node& node, Config& config, const Where& where) {
        read_value(node, config.contact.*Field, where);
      },
      [](const Config& config) -> std::optional<std::string> {
        const auto& value = config.contact.*Field;
        if (!contact::law_has_friction(config.contact.law) && value == ContactConfig{}.*Field) {
          return std::nullopt;
        }
        return write_value(value);
      }};
}

// Order here is the order of `to_toml`'s output: sections, then keys, as in config.hpp.
constexpr std::array kKeys{
    key<&Config::system, &SystemConfig::dimension>("system.dimension"),
    key<&Config::system, &SystemConfig::n>("system.n"),
    key<&Config::system, &SystemConfig::phi>("system.phi"),
    key<&Config::system, &SystemConfig::diameters>("system.diameters"),
    key<&Config::system, &SystemConfig::species>("system.species"),
    key<&Config::system, &SystemConfig::seed>("system.seed"),
    omitted_when_default<&Config::system, &SystemConfig::packing>("system.packing"),
    omitted_when_default<&Config::contact, &ContactConfig::law>("contact.law"),
    key<&Config::contact, &ContactConfig::k>("contact.k"),
    key<&Config::contact, &ContactConfig::eta>("contact.eta"),
    friction_key<&ContactConfig::kt>("contact.kt"),
    friction_key<&ContactConfig::eta_t>("contact.eta_t"),
    friction_key<&ContactConfig::mu>("contact.mu"),
    key<&Config::integrator, &IntegratorConfig::dt>("integrator.dt"),
    // Written resolved: a run's config.toml names the corrections it made.
    KeySpec{"integrator.velocity_corrections",
            [](const toml::node& node, Config& config, const Where& where) {
              std::int64_t value = 0;
              read_value(node, value, where);
              config.integrator.velocity_corrections = value;
            },
            [](const Config& config) { return write_value(velocity_corrections(config)); }},
    key<&Config::neighbor, &NeighborConfig::skin>("neighbor.skin"),
    key<&Config::preparation, &PreparationConfig::force_tolerance>("preparation.force_tolerance"),
    key<&Config::preparation, &PreparationConfig::max_iterations>("preparation.max_iterations"),
    key<&Config::shear, &ShearConfig::protocol>("shear.protocol"),
    key<&Config::shear, &ShearConfig::gamma0>("shear.gamma0"),
    key<&Config::shear, &ShearConfig::omega>("shear.omega"),
    key<&Config::shear, &ShearConfig::cycles>("shear.cycles"),
    key<&Config::shear, &ShearConfig::transient_cycles>("shear.transient_cycles"),
    key<&Config::shear, &ShearConfig::rate>("shear.rate"),
    key<&Config::shear, &ShearConfig::strain>("shear.strain"),
    key<&Config::shear, &ShearConfig::transient_strain>("shear.transient_strain"),
    key<&Config::shear, &ShearConfig::ramp_time>("shear.ramp_time"),
    key<&Config::shear, &ShearConfig::duration>("shear.duration"),
    key<&Config::shear, &ShearConfig::gamma0_min>("shear.gamma0_min"),
    key<&Config::shear, &ShearConfig::gamma0_max>("shear.gamma0_max"),
    key<&Config::shear, &ShearConfig::omega_min>("shear.omega_min"),
    key<&Config::shear, &ShearConfig::omega_max>("shear.omega_max"),
    key<&Config::shear, &ShearConfig::points>("shear.points"),
    key<&Config::output, &OutputConfig::dir>("output.dir"),
    key<&Config::output, &OutputConfig::every>("output.every"),
    key<&Config::output, &OutputConfig::trajectory_every>("output.trajectory_every"),
    key<&Config::output, &OutputConfig::checkpoint_every>("output.checkpoint_every"),
    key<&Config::output, &OutputConfig::checkpoint_interval_s>("output.checkpoint_interval_s"),
    key<&Config::ensemble, &EnsembleConfig::samples>("ensemble.samples"),
    key<&Config::analysis, &AnalysisConfig::phase_bins>("analysis.phase_bins"),
};

const KeySpec* find_key(std::string_view section, std::string_view leaf) {
  for (const KeySpec& k : kKeys) {
    if (k.section() == section && k.leaf() == leaf) return &k;
  }
  return nullptr;
}

bool is_section(std::string_view name) {
  return std::any_of(kKeys.begin(), kKeys.end(),
                     [&](const KeySpec& k) { return k.section() == name; });
}

// The best guess for a mistyped key: a near spelling in the same section, or else the same name
// in another section (a key put under the wrong header, e.g. `dt` in [system]).
std::string suggest_key(std::string_view section, std::string_view leaf) {
  const KeySpec* best = nullptr;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const KeySpec& k : kKeys) {
    if (k.section() != section || !close_enough(leaf, k.leaf())) continue;
    const std::size_t d = edit_distance(leaf, k.leaf());
    if (d < best_distance) {
      best = &k;
      best_distance = d;
    }
  }
  if (best == nullptr) {
    for (const KeySpec& k : kKeys) {
      if (k.leaf() == leaf) return std::string(k.name);
    }
    return {};
  }
  return std::string(best->name);
}

std::string suggest_section(std::string_view name) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const KeySpec& k : kKeys) {
    if (!close_enough(name, k.section())) continue;
    const std::size_t d = edit_distance(name, k.section());
    if (d < best_distance) {
      best = std::string(k.section());
      best_distance = d;
    }
  }
  return best;
}

[[noreturn]] void fail_unknown_key(std::string_view source, std::string_view section,
                                   std::string_view leaf) {
  fail(fmt::format("{}: unknown key '{}.{}'{}", source, section, leaf,
                   did_you_mean(suggest_key(section, leaf))));
}

// Reads one `[section]` table into `config`, key by key through the table.
void read_section(std::string_view source, std::string_view section, const toml::node& node,
                  Config& config) {
  const auto* table = node.as_table();
  if (table == nullptr) fail_type(Where{source, std::string(section)}, "a table", node);
  for (const auto& [name, value] : *table) {
    const KeySpec* k = find_key(section, name.str());
    if (k == nullptr) fail_unknown_key(source, section, name.str());
    k->read(value, config, Where{source, std::string(k->name)});
  }
}

// Reads a whole parsed document over `config` (no validation).
void read_document(std::string_view source, const toml::table& document, Config& config) {
  for (const auto& [name, value] : document) {
    if (is_section(name.str())) {
      read_section(source, name.str(), value, config);
    } else if (value.is_table()) {
      fail(fmt::format("{}: unknown section '{}'{}", source, name.str(),
                       did_you_mean(suggest_section(name.str()))));
    } else {
      // A bare key above the first header; most likely the header was forgotten.
      fail(fmt::format("{}: unknown key '{}' outside any section{}", source, name.str(),
                       did_you_mean(suggest_key({}, name.str()))));
    }
  }
}

// toml++ 3.3 (Debian 12) recurses once per part of a dotted key or table header, with no limit
// (nested arrays and inline tables stop at TOML_MAX_NESTED_VALUES = 256): a key of some 30000
// parts, 60 KB of text, overflows the stack. The same limit of 256 parts in a row is enforced
// here before the text reaches the parser; the key table nests two deep. The scan skips
// strings and comments and counts any dot-joined run of bare words or strings, so a float
// (`0.7`) or a time (`07:32:00.5`) is two parts.
constexpr std::size_t kMaxDottedParts = 256;

// Returns the 1-based line of the first run of more than kMaxDottedParts parts, or 0.
std::size_t line_of_deep_dotted_run(std::string_view text) {
  const auto is_bare = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  };
  enum class Last { other, part, dot };
  Last last = Last::other;
  std::size_t parts = 0;
  std::size_t line = 1;
  std::size_t i = 0;
  const auto count_part = [&] {
    parts = last == Last::dot ? parts + 1 : 1;
    last = Last::part;
    return parts > kMaxDottedParts;
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      last = Last::other;
      ++i;
    } else if (c == '#') {
      i = std::min(text.find('\n', i), text.size());
    } else if (c == '"' || c == '\'') {
      const std::string_view quote_mark =
          text.substr(i, 3) == std::string(3, c) ? text.substr(i, 3) : text.substr(i, 1);
      std::size_t j = i + quote_mark.size();
      while (j < text.size() && text.substr(j, quote_mark.size()) != quote_mark) {
        if (text[j] == '\n') ++line;
        j += (c == '"' && text[j] == '\\') ? 2 : 1;  // a basic string's escape
      }
      i = std::min(j + quote_mark.size(), text.size());
      if (count_part()) return line;
    } else if (is_bare(c)) {
      while (i < text.size() && is_bare(text[i])) ++i;
      if (count_part()) return line;
    } else if (c == '.') {
      last = last == Last::part ? Last::dot : Last::other;
      ++i;
    } else {
      if (c != ' ' && c != '\t') last = Last::other;
      ++i;
    }
  }
  return 0;
}

void check_dotted_depth(std::string_view text, std::string_view source) {
  if (const std::size_t line = line_of_deep_dotted_run(text)) {
    fail(fmt::format("{}:{}: a dotted key or table header of more than {} parts", source, line,
                     kMaxDottedParts));
  }
}

toml::table parse_toml(std::string_view text, std::string_view source) {
  check_dotted_depth(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    fail(fmt::format("{}:{}:{}: {}", source, begin.line, begin.column, error.description()));
  }
}

// --- Validation helpers -------------------------------------------------------------------------
// Conditions are written as "fails unless in range" so that NaN, which compares false with
// everything, is rejected rather than slipping through.

[[noreturn]] void fail_range(std::string_view key, std::string_view expected,
                             std::string_view got) {
  fail(fmt::format("{}: expected {}, got {}", key, expected, got));
}

void check_positive(std::string_view key, double value) {
  if (!(value > 0.0 && std::isfinite(value))) {
    fail_range(key, fmt::format("a finite {} > 0", key.substr(key.find('.') + 1)),
               format_double(value));
  }
}

void check_non_negative(std::string_view key, double value) {
  if (!(value >= 0.0 && std::isfinite(value))) {
    fail_range(key, fmt::format("a finite {} >= 0", key.substr(key.find('.') + 1)),
               format_double(value));
  }
}

void validate_species(const SystemConfig& system) {
  if (system.species.empty()) return;
  // Sum with an overflow guard: counts are non-negative here, so exceeding n is already a mismatch.
  std::int64_t sum = 0;
  bool exceeds = false;
  for (std::size_t i = 0; i < system.species.size(); ++i) {
    const Species& s = system.species[i];
    const std::string key = fmt::format("system.species[{}]", i);
    if (!(s.diameter > 0.0 && std::isfinite(s.diameter))) {
      fail_range(key + ".diameter", "a finite diameter > 0", format_double(s.diameter));
    }
    if (s.count < 0) fail_range(key + ".count", "count >= 0", fmt::format("{}", s.count));
    if (s.count > std::numeric_limits<std::int64_t>::max() - sum) {
      exceeds = true;
    } else {
      sum += s.count;
    }
  }
  if (exceeds || sum != system.n) {
    fail(fmt::format("system.species: counts must sum to system.n = {}, got {}", system.n,
                     exceeds ? std::string("more") : fmt::format("{}", sum)));
  }
}

// Every protocol checks the keys it reads, and only those (a key of another protocol keeps its
// default and is written back unused).
void check_cycles(const ShearConfig& shear, bool whole) {
  check_positive("shear.cycles", shear.cycles);
  if (whole && !(shear.cycles == std::floor(shear.cycles))) {
    // A point of a sweep ends at rest (gamma and gamma_dot back where it began) only after
    // whole periods, so that the next point starts continuously.
    fail_range("shear.cycles", "a whole number of cycles per sweep point",
               format_double(shear.cycles));
  }
  if (whole && !(shear.transient_cycles <= shear.cycles - 1.0)) {
    // Every point needs one whole measured cycle after its transient.
    fail_range("shear.transient_cycles",
               fmt::format("transient_cycles <= shear.cycles - 1 = {} (a measured cycle per point)",
                           format_double(shear.cycles - 1.0)),
               format_double(shear.transient_cycles));
  }
  if (!(shear.transient_cycles >= 0.0 && shear.transient_cycles < shear.cycles)) {
    fail_range(
        "shear.transient_cycles",
        fmt::format("0 <= transient_cycles < shear.cycles = {}", format_double(shear.cycles)),
        format_double(shear.transient_cycles));
  }
}

void check_range(std::string_view low_key, double low, std::string_view high_key, double high) {
  check_positive(low_key, low);
  check_positive(high_key, high);
  if (!(high >= low)) {
    fail_range(high_key,
               fmt::format("{} >= {} = {}", high_key.substr(high_key.find('.') + 1), low_key,
                           format_double(low)),
               format_double(high));
  }
}

void check_points(const ShearConfig& shear, double low, double high) {
  if (shear.points < 1 || shear.points > 1000) {
    fail_range("shear.points", "1 <= points <= 1000", fmt::format("{}", shear.points));
  }
  if (shear.points == 1 && high != low) {
    fail_range("shear.points", "points >= 2 for a range of more than one value", "1");
  }
}

// The log-spaced points of a sweep must be finite and positive (a range of 1e-300 to 1e300
// overflows their ratio).
void check_sweep_points(std::string_view key, double first, double last, std::int64_t points) {
  for (const double value : log_spaced(first, last, points)) {
    if (!(value > 0.0 && std::isfinite(value))) {
      fail_range(key, "a range whose log-spaced points are finite and positive",
                 format_double(value));
    }
  }
}

void validate_shear(const ShearConfig& shear, double dt) {
  const std::string_view protocol = shear.protocol;
  if (protocol == "oscillatory") {
    check_non_negative("shear.gamma0", shear.gamma0);
    check_positive("shear.omega", shear.omega);
    check_cycles(shear, false);
  } else if (protocol == "steady") {
    check_positive("shear.rate", shear.rate);
    check_positive("shear.strain", shear.strain);
    if (!(shear.transient_strain >= 0.0 && shear.transient_strain < shear.strain)) {
      fail_range(
          "shear.transient_strain",
          fmt::format("0 <= transient_strain < shear.strain = {}", format_double(shear.strain)),
          format_double(shear.transient_strain));
    }
  } else if (protocol == "relaxation") {
    check_positive("shear.gamma0", shear.gamma0);
    // A ramp shorter than a step would be a jump of the boundary that the grains do not
    // follow affinely; one of whole steps puts its kink on a step, where the rate is the mean
    // of its two sides (core/strain_protocol.hpp).
    const double ramp_steps = shear.ramp_time / dt;
    if (!(shear.ramp_time >= dt && std::isfinite(shear.ramp_time) &&
          std::abs(ramp_steps - std::round(ramp_steps)) <= 1e-9 * ramp_steps)) {
      fail_range("shear.ramp_time",
                 fmt::format("a whole number of steps of integrator.dt = {}, at least one",
                             format_double(dt)),
                 format_double(shear.ramp_time));
    }
    check_positive("shear.duration", shear.duration);
  } else if (protocol == "amplitude-sweep") {
    check_range("shear.gamma0_min", shear.gamma0_min, "shear.gamma0_max", shear.gamma0_max);
    check_points(shear, shear.gamma0_min, shear.gamma0_max);
    check_positive("shear.omega", shear.omega);
    check_cycles(shear, true);
    check_sweep_points("shear.gamma0_max", shear.gamma0_min, shear.gamma0_max, shear.points);
  } else if (protocol == "frequency-sweep") {
    check_range("shear.omega_min", shear.omega_min, "shear.omega_max", shear.omega_max);
    check_points(shear, shear.omega_min, shear.omega_max);
    check_positive("shear.gamma0", shear.gamma0);
    check_cycles(shear, true);
    check_sweep_points("shear.omega_min", shear.omega_max, shear.omega_min, shear.points);
  } else {
    std::string names;
    for (const char* name : kProtocolNames) {
      names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", name);
    }
    fail_range("shear.protocol", fmt::format("one of {}", names), quote(shear.protocol));
  }
  // The run takes ceil(duration / dt) steps (protocol::total_steps), counted in a 64-bit Step
  // and turned into time as step * dt. Beyond 2^53 steps neither is exact, and further on the
  // count would overflow its integer; no such run could finish anyway. The same bound holds for
  // the shortest period, which output.every = 0 divides into rows.
  StrainProtocol strain;
  try {
    strain = strain_protocol(shear);
  } catch (const std::invalid_argument& error) {  // a case the checks above should have named
    fail(fmt::format("shear.protocol: {}", error.what()));
  }
  const char* frequency_key = protocol == "frequency-sweep" ? "shear.omega_max" : "shear.omega";
  for (const StrainSegment& segment : strain.segments()) {
    if (segment.shape != StrainShape::cosine) continue;
    const double steps_per_cycle = segment.period() / dt;
    if (!(steps_per_cycle >= 2.0)) {
      // Below two steps per period the strain is aliased: the steps would not resolve it.
      fail_range(
          frequency_key, "omega dt <= pi (at least 2 steps per cycle)",
          fmt::format("{:.3g} steps per cycle (dt = {})", steps_per_cycle, format_double(dt)));
    }
    if (!(steps_per_cycle <= 0x1p53)) {
      fail_range(
          protocol == "frequency-sweep" ? "shear.omega_min" : "shear.omega",
          "2 pi / (omega dt) <= 2^53 steps per cycle",
          fmt::format("{:.3g} steps per cycle (dt = {})", steps_per_cycle, format_double(dt)));
    }
  }
  const double steps = strain.duration() / dt;
  if (!(steps >= 1.0)) {
    const char* key = protocol == "steady"       ? "shear.strain"
                      : protocol == "relaxation" ? "shear.duration"
                                                 : "shear.cycles";
    fail_range(key, "a protocol of at least one step",
               fmt::format("{:.3g} steps (dt = {})", steps, format_double(dt)));
  }
  if (!(steps <= 0x1p53)) {
    const char* key = protocol == "steady"       ? "shear.strain"
                      : protocol == "relaxation" ? "shear.duration"
                                                 : "shear.cycles";
    fail_range(key, "a protocol of at most 2^53 steps",
               fmt::format("{:.3g} steps (dt = {})", steps, format_double(dt)));
  }
}

}  // namespace

std::vector<double> log_spaced(double first, double last, std::int64_t points) {
  std::vector<double> values;
  if (points < 1) return values;
  for (std::int64_t i = 0; i < points; ++i) {
    const double fraction = points == 1 ? 0.0 : static_cast<double>(i) / (points - 1);
    values.push_back(first * std::pow(last / first, fraction));
  }
  values.back() = points == 1 ? first : last;
  return values;
}

StrainProtocol strain_protocol(const ShearConfig& shear) {
  const std::string_view protocol = shear.protocol;
  if (protocol == "steady") {
    return StrainProtocol::steady(shear.rate, shear.strain, shear.transient_strain);
  }
  if (protocol == "relaxation") {
    return StrainProtocol::relaxation(shear.gamma0, shear.ramp_time, shear.duration);
  }
  if (protocol == "amplitude-sweep") {
    const std::vector<double> gamma0 = log_spaced(shear.gamma0_min, shear.gamma0_max, shear.points);
    return StrainProtocol::sweep(shear.protocol, gamma0,
                                 std::vector<double>(gamma0.size(), shear.omega), shear.cycles,
                                 shear.transient_cycles);
  }
  if (protocol == "frequency-sweep") {
    // From the highest frequency down, as a rheometer's frequency sweep runs.
    const std::vector<double> omega = log_spaced(shear.omega_max, shear.omega_min, shear.points);
    return StrainProtocol::sweep(shear.protocol, std::vector<double>(omega.size(), shear.gamma0),
                                 omega, shear.cycles, shear.transient_cycles);
  }
  return StrainProtocol::oscillatory(shear.gamma0, shear.omega, shear.cycles,
                                     shear.transient_cycles);
}

std::int64_t velocity_corrections(const Config& config) {
  if (config.integrator.velocity_corrections) return *config.integrator.velocity_corrections;
  return contact::law_has_friction(config.contact.law) ? 2 : 1;
}

Config parse_config(const std::string& toml_text, const std::string& source_name) {
  const toml::table document = parse_toml(toml_text, source_name);
  Config config;
  read_document(source_name, document, config);
  try {
    validate(config);
  } catch (const ConfigError& error) {
    // Range errors come from the file's values (or its defaults); say which file.
    fail(fmt::format("{}: {}", source_name, error.what()));
  }
  return config;
}

Config load_config_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found)
    fail(fmt::format("{}: no such file", path));
  if (status.type() == std::filesystem::file_type::directory) {
    fail(fmt::format("{}: is a directory, expected a TOML file", path));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    fail(fmt::format(
        "{}: cannot open for reading: {}", path,
        err != 0 ? std::generic_category().message(err) : std::string("unknown error")));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(fmt::format("{}: read error", path));
  return parse_config(text.str(), path);
}

void apply_override(Config& config, const std::string& assignment) {
  const std::string source = fmt::format("--set {}", assignment);
  const auto trim = [](std::string_view s) {
    const auto first = s.find_first_not_of(" \t");
    if (first == std::string_view::npos) return std::string_view();
    return s.substr(first, s.find_last_not_of(" \t") - first + 1);
  };
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) fail(fmt::format("{}: expected section.key=value", source));
  const std::string_view dotted = trim(std::string_view(assignment).substr(0, eq));
  const std::string_view value = trim(std::string_view(assignment).substr(eq + 1));

  const std::size_t dot = dotted.find('.');
  if (dot == std::string_view::npos) {
    fail(fmt::format("{}: unknown key '{}', expected section.key{}", source, dotted,
                     did_you_mean(suggest_key({}, dotted))));
  }
  const std::string_view section = dotted.substr(0, dot);
  const std::string_view leaf = dotted.substr(dot + 1);
  const KeySpec* k = find_key(section, leaf);
  if (k == nullptr) {
    if (!is_section(section)) {
      fail(fmt::format("{}: unknown key '{}', no section '{}'{}", source, dotted, section,
                       did_you_mean(suggest_section(section))));
    }
    fail_unknown_key(source, section, leaf);
  }

  // The value goes through the same TOML reader as a file, as `key = value` in its section.
  // A bare word (`output.dir=runs/x`) is not valid TOML; it is taken as a string, unless it
  // looks like an attempt at a quoted string, array or table, whose parse error is more useful.
  const auto document_for = [&](std::string_view v) {
    return fmt::format("[{}]\n{} = {}\n", section, leaf, v);
  };
  check_dotted_depth(value, source);
  toml::table document;
  try {
    document = toml::parse(document_for(value), source);
  } catch (const toml::parse_error& error) {
    const bool structured =
        !value.empty() && std::string_view("\"'[{").find(value.front()) != std::string_view::npos;
    if (structured || value.find_first_of("\r\n") != std::string_view::npos) {
      fail(fmt::format("{}: {}: invalid TOML value: {}", source, k->name, error.description()));
    }
    try {
      document = toml::parse(document_for(quote(value)), source);
    } catch (const toml::parse_error& again) {  // e.g. invalid UTF-8
      fail(fmt::format("{}: {}: invalid value: {}", source, k->name, again.description()));
    }
  }
  // Guard against a value that smuggles in more TOML (`1\n[system]\nn = 2`).
  const auto* table = document[section].as_table();
  if (document.size() != 1 || table == nullptr || table->size() != 1) {
    fail(fmt::format("{}: {}: expected a single value after '='", source, k->name));
  }
  read_section(source, section, *table, config);
}

void validate(const Config& config) {
  const SystemConfig& system = config.system;
  if (system.dimension != 2 && system.dimension != 3) {
    fail_range("system.dimension", "2 or 3", fmt::format("{}", system.dimension));
  }
  // Grain indices are 32-bit (Particles::id, the neighbor lists).
  constexpr auto max_n = static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max());
  if (system.n < 2 || system.n > max_n) {
    fail_range("system.n", fmt::format("2 <= n <= {}", max_n), fmt::format("{}", system.n));
  }
  if (!(system.phi > 0.0 && system.phi < 1.0)) {
    fail_range("system.phi", "0 < phi < 1", format_double(system.phi));
  }
  if (system.diameters.empty()) fail_range("system.diameters", "at least one diameter", "[]");
  for (std::size_t i = 0; i < system.diameters.size(); ++i) {
    const double d = system.diameters[i];
    if (!(d > 0.0 && std::isfinite(d))) {
      fail_range(fmt::format("system.diameters[{}]", i), "a finite diameter > 0", format_double(d));
    }
  }
  validate_species(system);
  // TOML integers are signed 64-bit, so a larger seed could not be written back by to_toml.
  if (system.seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    fail_range("system.seed", fmt::format("seed <= {}", std::numeric_limits<std::int64_t>::max()),
               fmt::format("{}", system.seed));
  }

  if (std::ranges::find(contact::kContactLawNames, std::string_view(config.contact.law)) ==
      std::end(contact::kContactLawNames)) {
    std::string names;
    for (const char* name : contact::kContactLawNames) {
      names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", name);
    }
    fail_range("contact.law", fmt::format("one of {}", names), quote(config.contact.law));
  }
  check_positive("contact.k", config.contact.k);
  check_non_negative("contact.eta", config.contact.eta);
  if (contact::law_has_friction(config.contact.law)) {
    check_positive("contact.kt", config.contact.kt);
    check_non_negative("contact.eta_t", config.contact.eta_t);
    // mu = inf: no slider (the conservation tests' sticking contacts).
    if (!(config.contact.mu >= 0.0)) {
      fail_range("contact.mu", "mu >= 0 (inf: no sliding)", format_double(config.contact.mu));
    }
  } else {
    const ContactConfig defaults;
    for (const auto& [key, value, preset] :
         {std::tuple{"contact.kt", config.contact.kt, defaults.kt},
          std::tuple{"contact.eta_t", config.contact.eta_t, defaults.eta_t},
          std::tuple{"contact.mu", config.contact.mu, defaults.mu}}) {
      if (!(value == preset)) {
        fail(
            fmt::format("{}: read by the frictional laws only (\"linear-friction\", "
                        "\"hertz-mindlin\"); contact.law is {}",
                        key, quote(config.contact.law)));
      }
    }
  }

  // Leapfrog stability of one contact. Two grains of mass m joined by a linear spring k are an
  // oscillator of reduced mass m m / (m + m) = m / 2, so omega0 = sqrt(2 k / m). Leapfrog turns
  // x'' = -omega0^2 x into x_{n+1} - (2 - (omega0 dt)^2) x_n + x_{n-1} = 0, whose roots stay on
  // the unit circle only for omega0 dt < 2 (Hairer, Lubich & Wanner, "Geometric numerical
  // integration illustrated by the Stormer-Verlet method", Acta Numerica 12 (2003) 399):
  // dt < 2 / omega0 = sqrt(2 m / k). Every grain has the one mass Particles::mass (m = 1 whatever
  // its diameter, the paper's identical masses), so the smallest pair has the same limit as any
  // other. The bound is necessary, not sufficient: a grain pressed by Z neighbours rings at up to
  // about sqrt(2 Z k / m), and a run that blows up there stops with its own message; only a dt
  // that cannot be stable even for a single contact is refused here.
  // A contact's stiffness is k for the linear law alone; the Hertzian one's grows with the
  // overlap (contact/hertz_spring.hpp), so its runs are judged by the stability check.
  // With linear-friction a contact also has its tangential mode: the contact points' relative
  // tangential motion has the inverse mass 2/m + 2 R^2/I = (2 + 2/f)/m (translation and rotation
  // of both grains, I = f m R^2, lever arms R at the contact's onset), so omega_t^2 =
  // kt (2 + 2/f) / m and dt < 2 / omega_t (tests/unit/integrate/frictional_stability_test.cpp).
  const double dt = config.integrator.dt;
  const double mass = Particles<3>().mass;
  const double dt_normal = std::sqrt(2.0 * mass / config.contact.k);
  const bool disks = config.system.dimension == 2;
  const double inertia_factor = disks ? Particles<2>::kInertiaFactor : Particles<3>::kInertiaFactor;
  const double dt_tangential =
      2.0 / std::sqrt(config.contact.kt * (2.0 + 2.0 / inertia_factor) / mass);
  if (config.contact.law == "linear" ||
      (config.contact.law == "linear-friction" && dt_normal <= dt_tangential)) {
    if (!(dt > 0.0 && dt < dt_normal)) {
      fail_range("integrator.dt",
                 fmt::format("0 < dt < sqrt(2m/k) = {:.6g} (leapfrog stability limit of one "
                             "contact, m = {}, k = {})",
                             dt_normal, format_double(mass), format_double(config.contact.k)),
                 format_double(dt));
    }
  } else if (config.contact.law == "linear-friction") {
    if (!(dt > 0.0 && dt < dt_tangential)) {
      fail_range("integrator.dt",
                 fmt::format("0 < dt < 2 / sqrt(kt (2 + 2/f) / m) = {:.6g} (leapfrog stability "
                             "limit of one contact's tangential mode, m = {}, kt = {}, I = f m "
                             "R^2 with f = {})",
                             dt_tangential, format_double(mass), format_double(config.contact.kt),
                             format_double(inertia_factor)),
                 format_double(dt));
    }
  } else if (!(dt > 0.0)) {
    fail_range("integrator.dt", "0 < dt", format_double(dt));
  }

  if (const std::int64_t corrections = velocity_corrections(config);
      corrections < 0 || corrections > 8) {
    fail_range("integrator.velocity_corrections", "0 <= velocity_corrections <= 8",
               std::to_string(corrections));
  }

  check_positive("neighbor.skin", config.neighbor.skin);
  check_positive("preparation.force_tolerance", config.preparation.force_tolerance);
  if (config.preparation.max_iterations < 1) {
    fail_range("preparation.max_iterations", "max_iterations >= 1",
               fmt::format("{}", config.preparation.max_iterations));
  }

  validate_shear(config.shear, dt);

  if (config.output.dir.empty()) fail_range("output.dir", "a non-empty path", "\"\"");
  // A NUL ends the path for the operating system, which would write somewhere else than asked.
  if (config.output.dir.find('\0') != std::string::npos) {
    fail_range("output.dir", "a path without NUL characters", quote(config.output.dir));
  }
  if (config.system.packing.find('\0') != std::string::npos) {
    fail_range("system.packing", "a path without NUL characters", quote(config.system.packing));
  }
  if (!config.system.packing.empty() && config.ensemble.samples > 1) {
    fail(fmt::format(
        "system.packing: one packing file is one sample, but ensemble.samples = {}; shear the "
        "file with ensemble.samples = 1, or prepare the samples with system.packing = \"\"",
        config.ensemble.samples));
  }
  if (config.output.every < 0) {
    fail_range("output.every", "every >= 0 (0: the protocol's own cadence)",
               fmt::format("{}", config.output.every));
  }
  if (config.output.trajectory_every < 0) {
    fail_range("output.trajectory_every", "trajectory_every >= 0 (0: no trajectory)",
               fmt::format("{}", config.output.trajectory_every));
  }
  if (config.ensemble.samples < 1 || config.ensemble.samples > 4096) {
    fail_range("ensemble.samples", "1 <= samples <= 4096",
               fmt::format("{}", config.ensemble.samples));
  }
  if (config.analysis.phase_bins < 2 || config.analysis.phase_bins > 100000) {
    fail_range("analysis.phase_bins", "2 <= phase_bins <= 100000",
               fmt::format("{}", config.analysis.phase_bins));
  }
}

std::string to_toml(const Config& config) {
  std::string out;
  std::string_view section;
  for (const KeySpec& k : kKeys) {
    if (k.section() != section) {
      section = k.section();
      out += fmt::format("{}[{}]\n", out.empty() ? "" : "\n", section);
    }
    if (const auto value = k.write(config)) out += fmt::format("{} = {}\n", k.leaf(), *value);
  }
  return out;
}

std::vector<Species> resolved_species(const SystemConfig& system) {
  if (!system.species.empty()) return system.species;
  std::vector<Species> species;
  if (system.diameters.empty()) return species;
  const auto count = static_cast<std::int64_t>(system.diameters.size());
  const std::int64_t n = std::max<std::int64_t>(system.n, 0);
  for (std::int64_t i = 0; i < count; ++i) {
    species.push_back(Species{system.diameters[static_cast<std::size_t>(i)],
                              n / count + (i < n % count ? 1 : 0)});
  }
  return species;
}

std::string toml_literal(double value) { return format_double(value); }

std::string toml_literal(std::string_view text) { return quote(text); }

}  // namespace granrheo::io
